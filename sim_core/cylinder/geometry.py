"""Engine geometry: slider-crank kinematics, chamber volumes, valve lift and flow areas.

Crank angle φ is the cylinder angle on the paper's axis (docs/components.md): 0 = BDC before compression,
180 = firing TDC, 540 = gas-exchange TDC.  The crank angle from TDC is α = φ − 180 (rad in the kernels).

Slider-crank [Heywood 1988, Eq. 2.4]: with crank radius r = S/2 and rod ratio R = l/r, the piston
displacement from TDC is s(α) = r [1 − cos α + R − √(R² − sin² α)], so the main-chamber volume is
V_m = V_c,main + (π B²/4) s and the prechamber volume V_p = π d_p³/6 is constant (MODEL.md 1, 3).
The compression ratio refers to the whole cylinder: V_c = V_s / (CR − 1) = V_c,main + V_p.

Valve lift [MODEL.md 3, A]: a polydyne cam with lash ramps.  With ξ the fraction of the open period
elapsed (0 at the Table 1 opening angle, 1 at closing), ramp fraction r and ramp height h (fraction of L_max):

    ramp      L = h L_max ξ/r                 (ξ < r; closing ramp mirrored, ξ > 1 − r)
    (ξ runs over the open period extended by the ramps, ``ramp_deg`` before the Table 1 opening angle and
    after the closing angle: the timing angles are where the flanks start, above the lash ramps)
    flanks    L = L_max [h + (1 − h) g(w)],   w = 2 (ξ − r)/(1 − 2r) − 1 ∈ [−1, 1]
    g(w) = 1 + c2 w² + cp w^p + cq w^(p+4) + cr w^(p+8)

the "2-p-(p+4)-(p+8)" polydyne (Dudley/Thoren): g(±1) = 0 and its first three derivatives vanish at the
flank ends (no jump in lift velocity, acceleration or jerk from the flanks; the constant-velocity ramps take up
the lash, the seating velocity is h L_max/(r Δφ)).  Higher p gives fuller lift (a larger lift-time area);
p = 10 is the classical 2-10-14-18 cam.  Curtain area π D_v L, discharge coefficient vs L/D from a table
(``*_cd_ld_points`` / ``*_cd_points``, linear between points, constant beyond the last).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from numba import njit

POS = {"gt": 0.0}


@dataclass(frozen=True)
class EngineGeometry:
    """Table 1 geometry and valve timing (``engine:`` section of config/engine.yaml) with derived values."""

    bore_m: float = field(metadata=POS)
    stroke_m: float = field(metadata=POS)
    compression_ratio: float = field(metadata={"gt": 1.0})
    conrod_to_crank_ratio: float = field(metadata={"gt": 1.0})
    prechamber_diameter_m: float = field(metadata=POS)
    throat_hole_diameter_m: float = field(metadata=POS)
    throat_hole_count: int = field(metadata={"min": 1})
    n_cylinders: int = field(metadata={"min": 1})
    firing_order: tuple[int, ...] = ()
    ivo_deg: float = field(default=489.0, metadata={"min": 0.0, "max": 720.0})
    ivc_deg: float = field(default=60.0, metadata={"min": 0.0, "max": 720.0})
    evo_deg: float = field(default=296.0, metadata={"min": 0.0, "max": 720.0})
    evc_deg: float = field(default=587.0, metadata={"min": 0.0, "max": 720.0})

    def validate(self, where: str = "engine") -> None:
        from sim_core.config import ConfigError

        if self.prechamber_volume_m3 >= self.clearance_volume_m3:
            raise ConfigError(f"{where}.prechamber_diameter_m = {self.prechamber_diameter_m!r}: the prechamber "
                              f"({self.prechamber_volume_m3:.4g} m3) must fit inside the clearance volume "
                              f"({self.clearance_volume_m3:.4g} m3)")
        if self.firing_order and sorted(self.firing_order) != list(range(1, self.n_cylinders + 1)):
            raise ConfigError(f"{where}.firing_order = {list(self.firing_order)!r}: must be a permutation of "
                              f"1..{self.n_cylinders}")
        if self.throat_area_m2 >= self.piston_area_m2:
            raise ConfigError(f"{where}.throat_hole_diameter_m = {self.throat_hole_diameter_m!r}: too large")

    # --- derived ----------------------------------------------------------------------------
    @property
    def crank_radius_m(self) -> float:
        return 0.5 * self.stroke_m

    @property
    def conrod_length_m(self) -> float:
        return self.conrod_to_crank_ratio * self.crank_radius_m

    @property
    def piston_area_m2(self) -> float:
        return 0.25 * math.pi * self.bore_m ** 2

    @property
    def swept_volume_m3(self) -> float:
        return self.piston_area_m2 * self.stroke_m

    @property
    def clearance_volume_m3(self) -> float:
        """Whole-cylinder clearance (main + prechamber), V_s/(CR − 1)."""
        return self.swept_volume_m3 / (self.compression_ratio - 1.0)

    @property
    def prechamber_volume_m3(self) -> float:
        return math.pi * self.prechamber_diameter_m ** 3 / 6.0

    @property
    def main_clearance_volume_m3(self) -> float:
        return self.clearance_volume_m3 - self.prechamber_volume_m3

    @property
    def prechamber_wall_area_m2(self) -> float:
        return math.pi * self.prechamber_diameter_m ** 2

    @property
    def throat_area_m2(self) -> float:
        return self.throat_hole_count * 0.25 * math.pi * self.throat_hole_diameter_m ** 2

    def mean_piston_speed(self, speed_rad_s: float) -> float:
        """S̄_p = 2 S N/60 = S ω/π [m/s]."""
        return self.stroke_m * speed_rad_s / math.pi

    def main_volume(self, phi_deg: float) -> float:
        """Main-chamber volume [m3] at cylinder angle φ (deg)."""
        s, _, _ = piston_kinematics(phi_deg, self.crank_radius_m, self.conrod_to_crank_ratio)
        return self.main_clearance_volume_m3 + self.piston_area_m2 * s

    def main_volume_derivative(self, phi_deg: float) -> float:
        """dV_m/dφ [m3/rad]."""
        _, ds, _ = piston_kinematics(phi_deg, self.crank_radius_m, self.conrod_to_crank_ratio)
        return self.piston_area_m2 * ds

    def piston_speed(self, phi_deg: float, speed_rad_s: float) -> float:
        """Instantaneous piston speed U_p = ω ds/dα [m/s], positive moving away from the head."""
        _, ds, _ = piston_kinematics(phi_deg, self.crank_radius_m, self.conrod_to_crank_ratio)
        return speed_rad_s * ds

    def liner_height(self, phi_deg: float) -> float:
        """Height x of liner wetted by the main-chamber gas: the equivalent height V_m / (π B²/4) [m]."""
        return self.main_volume(phi_deg) / self.piston_area_m2


@dataclass(frozen=True)
class ValveParams:
    """Intake and exhaust valves (``valves:`` section), MODEL.md 3 [A]."""

    intake_diameter_m: float = field(metadata=POS)
    intake_max_lift_m: float = field(metadata=POS)
    exhaust_diameter_m: float = field(metadata=POS)
    exhaust_max_lift_m: float = field(metadata=POS)
    intake_valve_count: int = field(default=1, metadata={"min": 1})
    exhaust_valve_count: int = field(default=1, metadata={"min": 1})
    cd_closed: float = field(default=0.7, metadata={"gt": 0.0, "max": 1.0})
    cd_open: float = field(default=0.5, metadata={"gt": 0.0, "max": 1.0})
    ld_full: float = field(default=0.25, metadata=POS)
    # cam profile (module docstring): polydyne power p, lash ramps (degrees outside the timing, lift fraction)
    cam_power: int = field(default=10, metadata={"min": 4, "max": 40})
    ramp_deg: float = field(default=0.0, metadata={"min": 0.0, "max": 40.0})
    ramp_height_fraction: float = field(default=0.0, metadata={"min": 0.0, "max": 0.2})
    # discharge coefficient (curtain area) vs L/D, intake and exhaust; empty = the linear cd_closed -> cd_open
    intake_cd_ld_points: tuple[float, ...] = ()
    intake_cd_points: tuple[float, ...] = ()
    exhaust_cd_ld_points: tuple[float, ...] = ()
    exhaust_cd_points: tuple[float, ...] = ()

    def validate(self, where: str = "valves") -> None:
        from sim_core.config import ConfigError

        for kind in ("intake", "exhaust"):
            ld, cd = getattr(self, f"{kind}_cd_ld_points"), getattr(self, f"{kind}_cd_points")
            if len(ld) != len(cd) or len(ld) > CD_TABLE_MAX:
                raise ConfigError(f"{where}.{kind}_cd_points = {list(cd)!r}: needs as many points as "
                                  f"{kind}_cd_ld_points ({len(ld)}), at most {CD_TABLE_MAX}")
            if any(b <= a for a, b in zip(ld, ld[1:])) or (ld and ld[0] < 0.0):
                raise ConfigError(f"{where}.{kind}_cd_ld_points = {list(ld)!r}: must be >= 0 and increasing")
            if any(not 0.0 < c <= 1.0 for c in cd):
                raise ConfigError(f"{where}.{kind}_cd_points = {list(cd)!r}: each must be in (0, 1]")

    def cd_table(self, kind: str) -> tuple[list[float], list[float]]:
        """(L/D points, C_D points) of ``kind`` (intake/exhaust), the linear default if none configured."""
        ld, cd = getattr(self, f"{kind}_cd_ld_points"), getattr(self, f"{kind}_cd_points")
        if ld:
            return list(ld), list(cd)
        return [0.0, self.ld_full], [self.cd_closed, self.cd_open]

    def cam_coefficients(self) -> tuple[float, float, float, float]:
        """(c2, cp, cq, cr) of the 2-p-(p+4)-(p+8) polydyne: g(1) = g'(1) = g''(1) = g'''(1) = 0."""
        return polydyne_coefficients(self.cam_power)


CD_TABLE_MAX = 8


def polydyne_coefficients(p: int) -> tuple[float, float, float, float]:
    """Coefficients (c2, cp, cq, cr) of g(w) = 1 + c2 w² + cp w^p + cq w^(p+4) + cr w^(p+8) with g and its
    first three derivatives zero at w = 1 (solved exactly, 4 × 4 linear system)."""
    import numpy as np

    pw = np.array([2.0, p, p + 4.0, p + 8.0])
    a = np.vstack([np.ones(4), pw, pw * (pw - 1.0), pw * (pw - 1.0) * (pw - 2.0)])
    c = np.linalg.solve(a, np.array([-1.0, 0.0, 0.0, 0.0]))
    return tuple(float(x) for x in c)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def piston_kinematics(phi_deg, crank_radius, rod_ratio):
    """(s, ds/dα, d²s/dα²) of the slider crank at cylinder angle φ [deg]; α = φ − 180 in rad; s from TDC [m]."""
    a = (phi_deg - 180.0) * (math.pi / 180.0)
    sa = math.sin(a)
    ca = math.cos(a)
    q = math.sqrt(rod_ratio * rod_ratio - sa * sa)
    s = crank_radius * (1.0 - ca + rod_ratio - q)
    ds = crank_radius * sa * (1.0 + ca / q)
    d2s = crank_radius * (ca + (ca * ca - sa * sa) / q + (sa * ca) ** 2 / (q * q * q))
    return s, ds, d2s


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def valve_lift(phi_deg, open_deg, close_deg, max_lift, cam):
    """Cam lift L(φ) [m] (module docstring); ``cam`` = (p, c2, cp, cq, cr, ramp degrees, ramp height).
    The flanks span the configured opening → closing interval, the ramps lie outside it."""
    ramp = cam[5]
    dur = (close_deg - open_deg) % 720.0 + 2.0 * ramp
    xi = ((phi_deg - open_deg + ramp) % 720.0) / dur
    if xi >= 1.0:
        return 0.0
    r = ramp / dur
    h = cam[6]
    if xi < r:
        return max_lift * h * xi / r
    if xi > 1.0 - r:
        return max_lift * h * (1.0 - xi) / r
    w = 2.0 * (xi - r) / (1.0 - 2.0 * r) - 1.0
    w2 = w * w
    wp = abs(w) ** cam[0]
    w4 = w2 * w2
    g = 1.0 + cam[1] * w2 + wp * (cam[2] + w4 * (cam[3] + w4 * cam[4]))
    if g < 0.0:
        g = 0.0
    return max_lift * (h + (1.0 - h) * g)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def valve_effective_area(lift, diameter, count, cd_ld, cd_val, n_pts):
    """C_D × curtain area: count × C_D(L/D) × π D L [m2], C_D linear in L/D between the n_pts table points
    (cd_ld, cd_val), constant outside."""
    if lift <= 0.0:
        return 0.0
    ld = lift / diameter
    n = int(n_pts)
    if ld <= cd_ld[0]:
        cd = cd_val[0]
    elif ld >= cd_ld[n - 1]:
        cd = cd_val[n - 1]
    else:
        cd = cd_val[n - 1]
        for j in range(1, n):
            if ld < cd_ld[j]:
                f = (ld - cd_ld[j - 1]) / (cd_ld[j] - cd_ld[j - 1])
                cd = cd_val[j - 1] + f * (cd_val[j] - cd_val[j - 1])
                break
    return count * cd * math.pi * diameter * lift


def cam_vector(v: "ValveParams"):
    """The kernel's cam array (p, c2, cp, cq, cr, ramp degrees, ramp height) of ``v``."""
    import numpy as np

    return np.array([float(v.cam_power), *v.cam_coefficients(), v.ramp_deg, v.ramp_height_fraction])


def load_geometry(path=None) -> EngineGeometry:
    """EngineGeometry from the ``engine:`` section of config/engine.yaml (or ``path``)."""
    from sim_core.config import CONFIG_DIR, from_dict, read_yaml

    tree = read_yaml(path or CONFIG_DIR / "engine.yaml")
    return from_dict(EngineGeometry, tree["engine"], "engine")
