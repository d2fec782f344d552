"""Centrifugal compressor map: parametric (dimensionless head/flow) or a table loaded from a plain CSV.

Parametric map [L: the dimensionless head/flow form of Moraal & Kolmanovsky, SAE 1999-01-0908, reduced here to
one parabola per speed line]: head coefficient Psi = dh_is / U^2 and flow coefficient Phi = mdot / (rho0 U D^2)
with U = omega D / 2 the tip speed, speed lines Psi = Psi0 (1 - (Phi / Phi_max)^2), isentropic efficiency
a paraboloid in (Phi, U) around its optimum. Surge is not modelled (the line is extended to zero flow).
Table map: speed lines of (corrected flow, pressure ratio, efficiency) from a CSV (``load_map_csv``).
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numba import njit

from sim_core.config import CONFIG_DIR
from sim_core.units import RPM_PER_RAD_S

MAP_COLUMNS = ("speed_rpm", "mass_flow_kg_s", "pressure_ratio", "efficiency")


@dataclass(frozen=True)
class CompressorParams:
    """Compressor map data. ``map_kind: parametric`` uses the constants below; ``table`` loads ``map_file``
    (CSV, relative to config/) whose speeds and flows are corrected to ``map_ref_t_k``, ``map_ref_p_pa``."""

    map_kind: str = field(metadata={"choices": ("parametric", "table")})
    impeller_diameter_m: float = field(metadata={"gt": 0.0})
    head_coeff_zero_flow: float = field(metadata={"gt": 0.0})   # Psi0 = dh_is / U^2 at zero flow
    flow_coeff_max: float = field(metadata={"gt": 0.0})        # Phi at dh_is = 0 (Phi = mdot / (rho0 U D^2))
    eta_max: float = field(metadata={"gt": 0.0, "max": 1.0})
    flow_coeff_opt: float = field(metadata={"gt": 0.0})
    tip_speed_opt_m_s: float = field(metadata={"gt": 0.0})
    eta_flow_curvature: float = field(metadata={"min": 0.0})
    eta_speed_curvature: float = field(metadata={"min": 0.0})
    eta_min: float = field(metadata={"gt": 0.0, "max": 1.0})
    map_file: str = ""
    map_ref_t_k: float = field(default=298.15, metadata={"gt": 0.0})
    map_ref_p_pa: float = field(default=1.0e5, metadata={"gt": 0.0})

    def validate(self, where: str) -> None:
        from sim_core.config import ConfigError
        if self.map_kind == "table" and not self.map_file:
            raise ConfigError(f"{where}.map_file: required when map_kind is 'table'")
        if self.map_kind == "table":
            path = map_path(self.map_file)
            if not path.is_file():
                raise ConfigError(f"{where}.map_file = {self.map_file!r}: file not found ({path})")


def map_path(name: str) -> Path:
    p = Path(name)
    return p if p.is_absolute() else CONFIG_DIR / p


# ----------------------------------------------------------------------------------------------- parametric
@njit(cache=True)
def parametric_flow(dh_is, u_tip, rho0, d, psi0, phi_max):
    """Mass flow [kg/s] on the speed line: Psi = Psi0 (1 - (Phi/Phi_max)^2), i.e.
    mdot = rho0 D^2 Phi_max sqrt(U^2 - dh_is / Psi0) (0 when the head exceeds the shut-off head). Monotone in
    the head at every speed; at U -> 0 with dh_is < 0 it degenerates to a throttle (flow ~ sqrt(-dh))."""
    arg = u_tip * u_tip - dh_is / psi0
    if arg <= 0.0:
        return 0.0
    return rho0 * d * d * phi_max * math.sqrt(arg)


@njit(cache=True)
def parametric_efficiency(mdot, u_tip, rho0, d, eta_max, phi_opt, u_opt, c_phi, c_u, eta_min):
    """Isentropic efficiency: eta_max - c_phi (Phi/Phi_opt - 1)^2 - c_u (U/U_opt - 1)^2, floored at eta_min."""
    if u_tip <= 1e-9:
        return eta_min
    phi = mdot / (rho0 * u_tip * d * d)
    eta = eta_max - c_phi * (phi / phi_opt - 1.0) ** 2 - c_u * (u_tip / u_opt - 1.0) ** 2
    return eta if eta > eta_min else eta_min


# ---------------------------------------------------------------------------------------------- tabulated
@dataclass
class CompressorMap:
    """A tabulated map: speed lines (corrected speed, rpm) of (corrected flow, pressure ratio, efficiency).

    Rows are stored padded, one speed line per row, points ordered by falling pressure ratio (surge to choke).
    """

    speed_rpm: np.ndarray         # (L,)
    mass_flow_kg_s: np.ndarray    # (L, P) padded with the last point
    pressure_ratio: np.ndarray    # (L, P)
    efficiency: np.ndarray        # (L, P)
    n_points: np.ndarray          # (L,) int

    @classmethod
    def from_rows(cls, rows) -> "CompressorMap":
        a = np.asarray(rows, dtype=np.float64)
        if a.ndim != 2 or a.shape[1] != 4 or len(a) < 4:
            raise ValueError("compressor map: need rows of (speed_rpm, mass_flow_kg_s, pressure_ratio, efficiency)")
        if not np.all(np.isfinite(a)):
            raise ValueError("compressor map: non-finite value")
        speeds = np.unique(a[:, 0])
        if len(speeds) < 2:
            raise ValueError("compressor map: need at least two speed lines")
        lines = []
        for s in speeds:
            line = a[a[:, 0] == s]
            line = line[np.argsort(line[:, 1])]
            if len(line) < 2:
                raise ValueError(f"compressor map: speed line {s} rpm has fewer than 2 points")
            if np.any(np.diff(line[:, 1]) <= 0) or np.any(np.diff(line[:, 2]) >= 0):
                raise ValueError(f"compressor map: speed line {s} rpm must have rising flow and falling pressure "
                                 "ratio (give the stable branch, surge to choke)")
            if np.any(line[:, 3] <= 0) or np.any(line[:, 3] > 1):
                raise ValueError(f"compressor map: efficiency of speed line {s} rpm outside (0, 1]")
            lines.append(line)
        P = max(len(x) for x in lines)
        L = len(lines)
        m, pr, eta = (np.empty((L, P)) for _ in range(3))
        npts = np.empty(L, dtype=np.int64)
        for i, line in enumerate(lines):
            k = len(line)
            npts[i] = k
            for arr, col in ((m, 1), (pr, 2), (eta, 3)):
                arr[i, :k] = line[:, col]
                arr[i, k:] = line[-1, col]
        return cls(speeds, m, pr, eta, npts)

    def rows(self) -> np.ndarray:
        out = []
        for i, s in enumerate(self.speed_rpm):
            for j in range(self.n_points[i]):
                out.append((s, self.mass_flow_kg_s[i, j], self.pressure_ratio[i, j], self.efficiency[i, j]))
        return np.array(out)


def load_map_csv(path: str | Path) -> CompressorMap:
    """Read a CSV with header ``speed_rpm,mass_flow_kg_s,pressure_ratio,efficiency`` ('#' lines are comments)."""
    path = map_path(str(path))
    with open(path, newline="") as f:
        lines = [ln for ln in f if ln.strip() and not ln.lstrip().startswith("#")]
    reader = csv.reader(lines)
    header = [h.strip() for h in next(reader)]
    if tuple(header) != MAP_COLUMNS:
        raise ValueError(f"{path}: header must be {','.join(MAP_COLUMNS)}, got {','.join(header)}")
    rows = []
    for n, r in enumerate(reader, start=2):
        try:
            rows.append([float(x) for x in r])
        except ValueError:
            raise ValueError(f"{path}: data row {n}: not numbers: {r}") from None
    return CompressorMap.from_rows(rows)


def save_map_csv(cmap: CompressorMap, path: str | Path, comment: str = "") -> None:
    with open(path, "w", newline="") as f:
        for line in comment.splitlines():
            f.write(f"# {line}\n")
        f.write(",".join(MAP_COLUMNS) + "\n")
        for r in cmap.rows():
            f.write(",".join(repr(float(x)) for x in r) + "\n")


@njit(cache=True)
def _line_lookup(i, pr, m_tab, pr_tab, eta_tab, npts):
    """Flow and efficiency at pressure ratio pr on speed line i (linear along the line).
    Above the surge point the flow falls linearly to zero at a shut-off ratio 2 % (of pr - 1) higher; below
    the last (choke) point the flow stays at the choke flow."""
    k = npts[i]
    pr_s = pr_tab[i, 0]
    if pr >= pr_s:
        pr_shut = pr_s + 0.02 * (pr_s - 1.0) + 1e-6
        if pr >= pr_shut:
            return 0.0, eta_tab[i, 0]
        return m_tab[i, 0] * (pr_shut - pr) / (pr_shut - pr_s), eta_tab[i, 0]
    if pr <= pr_tab[i, k - 1]:
        return m_tab[i, k - 1], eta_tab[i, k - 1]
    for j in range(1, k):
        if pr >= pr_tab[i, j]:
            f = (pr_tab[i, j - 1] - pr) / (pr_tab[i, j - 1] - pr_tab[i, j])
            return (m_tab[i, j - 1] + f * (m_tab[i, j] - m_tab[i, j - 1]),
                    eta_tab[i, j - 1] + f * (eta_tab[i, j] - eta_tab[i, j - 1]))
    return m_tab[i, k - 1], eta_tab[i, k - 1]


@njit(cache=True)
def _similar(i, pr, n, kappa, speeds, m_tab, pr_tab, eta_tab, npts):
    """Lookup on line i for a speed n off the line, by fan-law similarity (dh_is ~ N^2, mdot ~ N)."""
    s = speeds[i]
    r = n / s
    dh = pr ** kappa - 1.0                 # dh_is / (cp T): scale to the line speed
    arg = 1.0 + dh / (r * r)
    if arg <= 1e-12:
        m, eta = _line_lookup(i, pr_tab[i, npts[i] - 1], m_tab, pr_tab, eta_tab, npts)
        return m * r, eta
    m, eta = _line_lookup(i, arg ** (1.0 / kappa), m_tab, pr_tab, eta_tab, npts)
    return m * r, eta


@njit(cache=True)
def table_flow(pr, n_corr_rpm, kappa, speeds, m_tab, pr_tab, eta_tab, npts):
    """Corrected flow and efficiency at (pressure ratio, corrected speed): each bracketing speed line is moved
    to the wanted speed by fan-law similarity and the two results are blended linearly in speed (exact on the
    lines; outside the tabulated speeds the nearest line is scaled)."""
    L = speeds.shape[0]
    if n_corr_rpm <= 1e-6:
        return 0.0, eta_tab[0, 0]
    if n_corr_rpm <= speeds[0]:
        return _similar(0, pr, n_corr_rpm, kappa, speeds, m_tab, pr_tab, eta_tab, npts)
    if n_corr_rpm >= speeds[L - 1]:
        return _similar(L - 1, pr, n_corr_rpm, kappa, speeds, m_tab, pr_tab, eta_tab, npts)
    i = 1
    while speeds[i] < n_corr_rpm:
        i += 1
    m0, e0 = _similar(i - 1, pr, n_corr_rpm, kappa, speeds, m_tab, pr_tab, eta_tab, npts)
    m1, e1 = _similar(i, pr, n_corr_rpm, kappa, speeds, m_tab, pr_tab, eta_tab, npts)
    f = (n_corr_rpm - speeds[i - 1]) / (speeds[i] - speeds[i - 1])
    return m0 + f * (m1 - m0), e0 + f * (e1 - e0)


def parametric_map_rows(p: CompressorParams, speeds_rpm, n_points: int = 9, t0: float = 298.15,
                        p0: float = 1.0e5, cp: float = 1004.5, kappa: float = 0.4 / 1.4) -> np.ndarray:
    """Tabulate the parametric map (e.g. to write an example CSV): stable branch of each speed line from
    20 % to 95 % of its zero-head flow."""
    rho0 = p0 / (287.05 * t0)
    rows = []
    for n in speeds_rpm:
        u = n / RPM_PER_RAD_S * p.impeller_diameter_m / 2.0
        m_max = rho0 * p.impeller_diameter_m ** 2 * p.flow_coeff_max * u
        for m in np.linspace(0.2 * m_max, 0.95 * m_max, n_points):
            phi = m / (rho0 * u * p.impeller_diameter_m ** 2)
            dh = p.head_coeff_zero_flow * (1.0 - (phi / p.flow_coeff_max) ** 2) * u * u
            pr = (1.0 + dh / (cp * t0)) ** (1.0 / kappa)
            eta = parametric_efficiency(m, u, rho0, p.impeller_diameter_m, p.eta_max, p.flow_coeff_opt,
                                        p.tip_speed_opt_m_s, p.eta_flow_curvature, p.eta_speed_curvature,
                                        p.eta_min)
            rows.append((float(n), m, pr, eta))
    return np.array(rows)
