"""Engine geometry: slider-crank kinematics, chamber volumes, valve lift and flow areas.

Crank angle φ is the cylinder angle on the paper's axis (docs/components.md): 0 = BDC before compression,
180 = firing TDC, 540 = gas-exchange TDC.  The crank angle from TDC is α = φ − 180 (rad in the kernels).

Slider-crank [Heywood 1988, Eq. 2.4]: with crank radius r = S/2 and rod ratio R = l/r, the piston
displacement from TDC is s(α) = r [1 − cos α + R − √(R² − sin² α)], so the main-chamber volume is
V_m = V_c,main + (π B²/4) s and the prechamber volume V_p = π d_p³/6 is constant (MODEL.md 1, 3).
The compression ratio refers to the whole cylinder: V_c = V_s / (CR − 1) = V_c,main + V_p.

Valve lift [MODEL.md 3, A]: L(φ) = L_max (1 − cos 2πξ)/2, ξ the fraction of the open period elapsed;
curtain area π D_v L; discharge coefficient falling linearly from cd_closed at L/D = 0 to cd_open at
L/D = ld_full and constant beyond.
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
def valve_lift(phi_deg, open_deg, close_deg, max_lift):
    """L(φ) = L_max (1 − cos 2πξ)/2 for ξ = ((φ − open) mod 720)/duration < 1, else 0 [m]."""
    dur = (close_deg - open_deg) % 720.0
    xi = ((phi_deg - open_deg) % 720.0) / dur
    if xi >= 1.0:
        return 0.0
    return 0.5 * max_lift * (1.0 - math.cos(2.0 * math.pi * xi))


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def valve_effective_area(lift, diameter, count, cd_closed, cd_open, ld_full):
    """C_D × curtain area: count × C_D(L/D) × π D L [m2], C_D linear from cd_closed to cd_open at L/D = ld_full."""
    if lift <= 0.0:
        return 0.0
    ld = lift / diameter
    if ld >= ld_full:
        cd = cd_open
    else:
        cd = cd_closed + (cd_open - cd_closed) * ld / ld_full
    return count * cd * math.pi * diameter * lift


def load_geometry(path=None) -> EngineGeometry:
    """EngineGeometry from the ``engine:`` section of config/engine.yaml (or ``path``)."""
    from sim_core.config import CONFIG_DIR, from_dict, read_yaml

    tree = read_yaml(path or CONFIG_DIR / "engine.yaml")
    return from_dict(EngineGeometry, tree["engine"], "engine")
