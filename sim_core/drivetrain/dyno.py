"""Schenck hydraulic brake + engine shaft: Eq. 5 integrated per crank degree."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from sim_core.records import BlockWindow, ShaftOutput
from sim_core.units import RPM_PER_RAD_S

DEG = math.pi / 180.0


@dataclass(frozen=True)
class DynoParams:
    """Shaft inertia, brake lever -> k_L map and the engine's full-load torque curve (for load %)."""

    inertia_kg_m2: float = field(metadata={"gt": 0.0})
    lever_points: tuple[float, ...] = field(metadata={"min": 0.0, "max": 1.0})   # increasing, 0 ... 1
    load_coefficient_points_nm_s2: tuple[float, ...] = field(metadata={"min": 0.0})  # k_L at those levers
    full_load_speed_rpm: tuple[float, ...] = field(metadata={"gt": 0.0})
    full_load_torque_nm: tuple[float, ...] = field(metadata={"gt": 0.0})

    def validate(self, where: str) -> None:
        from sim_core.config import ConfigError
        lv, kl = np.array(self.lever_points), np.array(self.load_coefficient_points_nm_s2)
        if len(lv) != len(kl) or len(lv) < 2:
            raise ConfigError(f"{where}.lever_points: need >= 2 points and as many load_coefficient_points_nm_s2 "
                              f"(got {len(lv)} and {len(kl)})")
        if lv[0] != 0.0 or lv[-1] != 1.0 or np.any(np.diff(lv) <= 0):
            raise ConfigError(f"{where}.lever_points = {list(self.lever_points)}: must rise strictly from 0 to 1")
        if kl[0] != 0.0 or np.any(np.diff(kl) <= 0):
            raise ConfigError(f"{where}.load_coefficient_points_nm_s2 = {list(kl)}: must start at 0 and rise "
                              "strictly (the map must be invertible)")
        if len(self.full_load_speed_rpm) != len(self.full_load_torque_nm) or \
                np.any(np.diff(self.full_load_speed_rpm) <= 0):
            raise ConfigError(f"{where}.full_load_speed_rpm: must rise strictly, one torque per speed")


@dataclass(frozen=True)
class LeverRamp:
    """Brake lever moved linearly from its value at ``start_time_s`` to ``target`` over ``duration_s``."""

    start_time_s: float
    duration_s: float
    target: float

    def __post_init__(self):
        for name in ("start_time_s", "duration_s", "target"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"LeverRamp.{name} = {v!r}: must be a finite number")
        if self.duration_s < 0.0:
            raise ValueError(f"LeverRamp.duration_s = {self.duration_s!r}: must be >= 0")
        if not 0.0 <= self.target <= 1.0:
            raise ValueError(f"LeverRamp.target = {self.target!r}: brake lever must be in [0, 1]")


@njit(cache=True)
def _shaft_kernel(w, t, te, tf, inertia, hold, lever_pts, kl_pts, r_t0, r_dur, r_from, r_to,
                  o_t, o_w, o_tl, o_lev, o_kl):
    """Per degree: lever at the degree's start time; u = w^2 obeys du/dθ = (2/G)(T − k u) (exact for constant
    T = T_e − T_fr over the degree); time by ∫dθ/w with w^2 linear in θ. Returns (w, t, stalled index)."""
    dth = math.pi / 180.0
    for j in range(te.shape[0]):
        if t <= r_t0:
            lev = r_from
        elif r_dur <= 0.0 or t >= r_t0 + r_dur:
            lev = r_to
        else:
            lev = r_from + (r_to - r_from) * (t - r_t0) / r_dur
        k = np.interp(lev, lever_pts, kl_pts)
        tq = te[j] - tf[j]
        u0 = w * w
        if hold:
            u1 = u0
            tl = k * u0
        elif k > 0.0:
            a = 2.0 * k * dth / inertia
            uinf = tq / k
            u1 = uinf + (u0 - uinf) * math.exp(-a)
            tl = tq - 0.5 * inertia * (u1 - u0) / dth      # exact mean of k w^2 over the degree
        else:
            u1 = u0 + 2.0 * tq * dth / inertia
            tl = 0.0
        if u1 <= 0.0:
            return w, t, j
        w1 = math.sqrt(u1)
        t += 2.0 * dth / (w + w1)
        w = w1
        o_t[j] = t
        o_w[j] = w
        o_tl[j] = tl
        o_lev[j] = lev
        o_kl[j] = k
    return w, t, -1


class StallError(RuntimeError):
    """The net torque brought the shaft to rest."""


class Dyno:
    """Engine shaft on a Schenck variable-fill hydraulic brake, paper Eq. 5 [P; Watson & Marzouk 1977]:

        G_tot dω/dt = T_e − T_L − T_fr,   T_L = k_L ω²  (a hydraulic brake only absorbs power, k_L ≥ 0),

    G_tot = 15.6 kg·m² (Table 1). k_L is set by the brake lever (0–1) through a calibrated monotone map
    (``lever_points`` → ``load_coefficient_points_nm_s2``, linear in between); a load change is a
    ``LeverRamp`` of the lever evaluated at the time of each degree. Integrated per crank degree in the
    energy form: with u = ω², G du/dθ = 2 (T − k_L u) is solved exactly over a degree for constant
    T = T_e − T_fr (so a constant net torque and k_L = 0 give ω²_{n+1} = ω²_n + 2 T Δθ / G exactly);
    time advances by Δt = 2Δθ / (ω_n + ω_{n+1}) (exact when u is linear in θ).

    ``advance(window, engine_torque_nm, friction_torque_nm)``: the per-degree sums over the cylinders of
    gas + inertia torque and of friction torque (a positive loss) of block k−1 (K samples).
    Speed-hold mode (``hold_speed``): ω stays constant, time and the load torque k_L ω² are still computed.
    """

    def __init__(self, params: DynoParams, initial_speed_rad_s: float, lever: float = 0.0):
        self.p = params
        self._lev_pts = np.array(params.lever_points, dtype=np.float64)
        self._kl_pts = np.array(params.load_coefficient_points_nm_s2, dtype=np.float64)
        self._fl_n = np.array(params.full_load_speed_rpm, dtype=np.float64)
        self._fl_t = np.array(params.full_load_torque_nm, dtype=np.float64)
        self.speed = 0.0
        self.time = 0.0
        self.theta = 0
        self.hold = False
        self.set_state(initial_speed_rad_s, 0.0)
        self._ramp = (0.0, 0.0, 0.0, 0.0)
        self.set_lever(lever)

    # --- settings (between blocks) ----------------------------------------------------------------
    def set_state(self, speed_rad_s: float, time_s: float | None = None) -> None:
        _check_number("speed_rad_s", speed_rad_s, positive=True)
        self.speed = float(speed_rad_s)
        if time_s is not None:
            _check_number("time_s", time_s)
            self.time = float(time_s)

    def set_lever(self, lever: float) -> None:
        """Step the lever now (cancels a ramp)."""
        _check_lever(lever)
        self._ramp = (-math.inf, 0.0, float(lever), float(lever))

    def set_lever_ramp(self, ramp: LeverRamp) -> None:
        """Ramp from the lever value at ``ramp.start_time_s`` (the current setting) to ``ramp.target``."""
        if not isinstance(ramp, LeverRamp):
            raise TypeError(f"set_lever_ramp: expected a LeverRamp, got {type(ramp).__name__}")
        start = self.lever_at(ramp.start_time_s)
        self._ramp = (float(ramp.start_time_s), float(ramp.duration_s), start, float(ramp.target))

    def set_load_coefficient(self, k_l: float) -> None:
        self.set_lever(self.lever_for_load_coefficient(k_l))

    def hold_speed(self, speed_rad_s: float | None) -> None:
        """Hold the shaft at ``speed_rad_s`` (None releases it and the speed is free again)."""
        if speed_rad_s is None:
            self.hold = False
            return
        self.set_state(speed_rad_s)
        self.hold = True

    def lever_at(self, time_s: float) -> float:
        t0, dur, a, b = self._ramp
        if time_s <= t0:
            return a
        if dur <= 0.0 or time_s >= t0 + dur:
            return b
        return a + (b - a) * (time_s - t0) / dur

    # --- maps ------------------------------------------------------------------------------------
    def load_coefficient(self, lever: float) -> float:
        _check_lever(lever)
        return float(np.interp(lever, self._lev_pts, self._kl_pts))

    def lever_for_load_coefficient(self, k_l: float) -> float:
        _check_number("load_coefficient_nm_s2", k_l)
        if not 0.0 <= k_l <= self._kl_pts[-1]:
            raise ValueError(f"load_coefficient_nm_s2 = {k_l!r}: must be in [0, {self._kl_pts[-1]}] "
                             "(the brake's range at full lever)")
        return float(np.interp(k_l, self._kl_pts, self._lev_pts))

    def full_load_torque(self, speed_rad_s: float) -> float:
        """Full-load torque at this speed (table, linear; held constant outside the table)."""
        return float(self._full_load_torque(speed_rad_s))

    def _full_load_torque(self, speed_rad_s):
        return np.interp(speed_rad_s * RPM_PER_RAD_S, self._fl_n, self._fl_t)   # scalar or per sample

    def load_coefficient_for_load(self, load_fraction: float, speed_rad_s: float) -> float:
        """k_L that absorbs ``load_fraction`` (0-1, not %) of the full-load torque at this speed."""
        _check_number("load_fraction", load_fraction)
        _check_number("speed_rad_s", speed_rad_s, positive=True)
        if load_fraction < 0.0:
            raise ValueError(f"load_fraction = {load_fraction!r}: must be >= 0 (the brake only absorbs)")
        return load_fraction * self.full_load_torque(speed_rad_s) / speed_rad_s ** 2

    def load_fraction(self, k_l: float, speed_rad_s: float) -> float:
        """Fraction of full-load torque that k_L absorbs at this speed (scalars, or arrays of samples)."""
        return k_l * speed_rad_s ** 2 / self._full_load_torque(speed_rad_s)

    def load_pct(self, k_l: np.ndarray, speed_rad_s: np.ndarray) -> np.ndarray:
        """``load_fraction`` of each sample, in % (per degree of a ShaftOutput: its k_L and speed)."""
        return 100.0 * self.load_fraction(np.asarray(k_l, dtype=np.float64),
                                          np.asarray(speed_rad_s, dtype=np.float64))

    def lever_for_load(self, load_fraction: float, speed_rad_s: float) -> float:
        return self.lever_for_load_coefficient(self.load_coefficient_for_load(load_fraction, speed_rad_s))

    # --- block interface ---------------------------------------------------------------------------
    def _record(self, n, t, w, te, tf, tl, lev, kl, theta) -> ShaftOutput:
        return ShaftOutput(crank_angle_deg=theta, time_s=t, speed_rad_s=w, engine_torque_nm=te,
                           friction_torque_nm=tf, load_torque_nm=tl, brake_lever=lev,
                           load_coefficient_nm_s2=kl)

    def initial_output(self) -> ShaftOutput:
        lev = self.lever_at(self.time)
        kl = self.load_coefficient(lev)
        one = lambda v: np.array([float(v)])  # noqa: E731
        return self._record(1, one(self.time), one(self.speed), one(0.0), one(0.0), one(kl * self.speed ** 2),
                            one(lev), one(kl), one(self.theta))

    def advance(self, window: BlockWindow, engine_torque_nm, friction_torque_nm,
                lever: float | LeverRamp | None = None) -> ShaftOutput:
        """Integrate block k; ``lever`` (optional) is a new lever command: a value (step) or a LeverRamp."""
        if isinstance(lever, LeverRamp):
            self.set_lever_ramp(lever)
        elif lever is not None:
            self.set_lever(lever)
        n = window.n_deg
        te = _torque_array("engine_torque_nm", engine_torque_nm, n)
        tf = _torque_array("friction_torque_nm", friction_torque_nm, n)
        if np.any(tf < 0.0):
            raise ValueError(f"dyno: friction_torque_nm = {tf[tf < 0.0][0]!r}: must be >= 0 (a loss)")
        o_t, o_w, o_tl, o_lev, o_kl = (np.empty(n) for _ in range(5))
        t0, dur, a, b = self._ramp
        w, t, bad = _shaft_kernel(self.speed, self.time, te, tf, self.p.inertia_kg_m2, self.hold,
                                  self._lev_pts, self._kl_pts, t0, dur, a, b, o_t, o_w, o_tl, o_lev, o_kl)
        if bad >= 0:
            raise StallError(f"dyno: shaft stalled at engine angle {window.start_deg + bad + 1} deg "
                             f"(speed {w:.3f} rad/s, net torque {te[bad] - tf[bad]:.1f} N m)")
        self.speed, self.time = w, t
        self.theta = window.start_deg + n
        return self._record(n, o_t, o_w, te, tf, o_tl, o_lev, o_kl, window.sample_deg)


def _check_number(name: str, v, positive: bool = False) -> None:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.floating)) or not math.isfinite(v):
        raise ValueError(f"dyno: {name} = {v!r}: must be a finite number")
    if positive and v <= 0.0:
        raise ValueError(f"dyno: {name} = {v!r}: must be > 0")


def _check_lever(lever) -> None:
    _check_number("brake_lever", lever)
    if not 0.0 <= lever <= 1.0:
        raise ValueError(f"dyno: brake_lever = {lever!r}: must be in [0, 1]")


def _torque_array(name: str, v, n: int) -> np.ndarray:
    a = np.asarray(v, dtype=np.float64)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        if a.ndim == 1 and a.size == 1:      # a one-row initial output feeding a K-degree block
            a = np.full(n, float(a[0]))
        else:
            raise ValueError(f"dyno: {name} has shape {a.shape}, expected ({n},)")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"dyno: {name} = {a[~np.isfinite(a)][0]!r}: must be finite")
    return np.ascontiguousarray(a)
