"""Variable-speed mechanical governor of the Bosch PE-P pump: rack position z(t) (paper Eq. 6)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

DEG = math.pi / 180.0


@dataclass(frozen=True)
class GovernorParams:
    """Constants of Eq. 6, z'' = c1 z' + c2 z + c3 w^2 + c4 z w^2 + c5, z in mm, t in s, w in rad/s
    (engine speed; the pump's half speed and the linkage ratios are folded into the constants).

    c5 is the speed-lever term: c5 = c5_min + lever * (c5_max - c5_min), lever in [0, 1].
    """

    c1_per_s: float = field(metadata={"max": 0.0})          # damping (< 0)
    c2_per_s2: float = field(metadata={"max": 0.0})         # spring stiffness (< 0)
    c3_mm_s2_per_rad2: float = field(metadata={"max": 0.0})  # flyweight force at z = 0 (< 0)
    c4_per_rad2: float = field(metadata={"max": 0.0})       # flyweight radius change with z (< 0)
    c5_min_mm_s2: float
    c5_max_mm_s2: float
    idle_stop_mm: float = field(metadata={"min": 0.0})      # lowest rack travel (idle stop)
    full_load_stop_mm: float = field(metadata={"gt": 0.0})  # full-load stop
    no_load_rack_mm: float = field(metadata={"gt": 0.0})    # rack at zero brake load (droop definition)

    def validate(self, where: str) -> None:
        from sim_core.config import ConfigError
        if not self.idle_stop_mm < self.no_load_rack_mm < self.full_load_stop_mm:
            raise ConfigError(f"{where}: need idle_stop_mm < no_load_rack_mm < full_load_stop_mm, got "
                              f"{self.idle_stop_mm}, {self.no_load_rack_mm}, {self.full_load_stop_mm}")
        if not self.c5_max_mm_s2 > self.c5_min_mm_s2:
            raise ConfigError(f"{where}.c5_max_mm_s2 = {self.c5_max_mm_s2!r}: must be > c5_min_mm_s2 "
                              f"({self.c5_min_mm_s2!r})")


@njit(cache=True)
def _governor_kernel(z, v, speeds, c1, c2, c3, c4, c5, z_lo, z_hi, z_out, v_out):
    """Advance (z, v) one crank degree per speed sample; dt = 1 deg / w. Trapezoidal rule (A-stable, exact
    steady state), then clamped at the stops (velocity zeroed when pushing into a stop)."""
    for j in range(speeds.shape[0]):
        w = speeds[j]
        dt = DEG / w
        w2 = w * w
        k = c2 + c4 * w2            # effective stiffness (< 0)
        f = c3 * w2 + c5            # forcing
        # x' = A x + b, A = [[0, 1], [k, c1]], b = [0, f]; (I - dt/2 A) x1 = (I + dt/2 A) x0 + dt b
        h = 0.5 * dt
        r0 = z + h * v
        r1 = v + h * (k * z + c1 * v) + dt * f
        # [[1, -h], [-h k, 1 - h c1]] x1 = r
        det = (1.0 - h * c1) - h * h * k
        z1 = ((1.0 - h * c1) * r0 + h * r1) / det
        v1 = (h * k * r0 + r1) / det
        if z1 <= z_lo:
            z1 = z_lo
            if v1 < 0.0:
                v1 = 0.0
        elif z1 >= z_hi:
            z1 = z_hi
            if v1 > 0.0:
                v1 = 0.0
        z = z1
        v = v1
        z_out[j] = z
        v_out[j] = v
    return z, v


class Governor:
    """Variable-speed mechanical (flyweight) governor, paper Eq. 6 [P; form from Watson & Marzouk 1977].

    z'' = c1 z' + c2 z + c3 w^2 + c4 z w^2 + c5: c1 damping, c2 spring, c3 + c4 z the flyweight centrifugal
    force (its lever arm changes with rack travel), c5 the speed-lever preload. Integrated per crank degree
    (dt = 1 deg / w) from the shaft speed samples, clamped at the idle and full-load stops.
    Steady state: z_eq(w) = -(c3 w^2 + c5) / (c2 + c4 w^2).
    """

    def __init__(self, params: GovernorParams, lever: float = 0.5):
        self.p = params
        self.z = params.no_load_rack_mm
        self.v = 0.0
        self.lever = 0.0
        self.set_lever(lever)

    # --- settings ----------------------------------------------------------------------------
    def c5(self, lever: float | None = None) -> float:
        lv = self.lever if lever is None else lever
        return self.p.c5_min_mm_s2 + lv * (self.p.c5_max_mm_s2 - self.p.c5_min_mm_s2)

    def set_lever(self, lever: float) -> None:
        if not (isinstance(lever, (int, float)) and math.isfinite(lever) and 0.0 <= lever <= 1.0):
            raise ValueError(f"governor speed lever = {lever!r}: must be a finite number in [0, 1]")
        self.lever = float(lever)

    def set_state(self, rack_mm: float, rack_velocity_mm_s: float = 0.0) -> None:
        for name, val in (("rack_mm", rack_mm), ("rack_velocity_mm_s", rack_velocity_mm_s)):
            if not math.isfinite(val):
                raise ValueError(f"governor {name} = {val!r}: must be finite")
        if not self.p.idle_stop_mm <= rack_mm <= self.p.full_load_stop_mm:
            raise ValueError(f"governor rack_mm = {rack_mm!r}: must lie between the stops "
                             f"[{self.p.idle_stop_mm}, {self.p.full_load_stop_mm}]")
        self.z = float(rack_mm)
        self.v = float(rack_velocity_mm_s)

    # --- steady state --------------------------------------------------------------------------
    def lever_for_equilibrium(self, rack_mm: float, speed_rad_s: float) -> float:
        """Speed-lever setting for which (rack_mm, speed_rad_s) is an equilibrium of Eq. 6."""
        p = self.p
        w2 = speed_rad_s * speed_rad_s
        c5 = -(p.c2_per_s2 * rack_mm + p.c3_mm_s2_per_rad2 * w2 + p.c4_per_rad2 * rack_mm * w2)
        lever = (c5 - p.c5_min_mm_s2) / (p.c5_max_mm_s2 - p.c5_min_mm_s2)
        if not 0.0 <= lever <= 1.0:
            raise ValueError(f"no speed-lever setting in [0, 1] holds rack {rack_mm} mm at "
                             f"{speed_rad_s * 30 / math.pi:.1f} rpm (lever would be {lever:.3f})")
        return lever

    def equilibrium_rack(self, speed_rad_s: float, lever: float | None = None) -> float:
        """Unclamped steady rack z_eq at this speed and lever."""
        p = self.p
        w2 = speed_rad_s * speed_rad_s
        return -(p.c3_mm_s2_per_rad2 * w2 + self.c5(lever)) / (p.c2_per_s2 + p.c4_per_rad2 * w2)

    def equilibrium_speed(self, rack_mm: float, lever: float | None = None) -> float:
        """Steady speed (rad/s) at which the governor holds rack_mm at this lever."""
        p = self.p
        num = -(p.c2_per_s2 * rack_mm + self.c5(lever))
        den = p.c3_mm_s2_per_rad2 + p.c4_per_rad2 * rack_mm
        w2 = num / den
        if w2 <= 0.0:
            raise ValueError(f"no positive speed holds rack {rack_mm} mm at lever "
                             f"{self.lever if lever is None else lever}")
        return math.sqrt(w2)

    def droop(self, lever: float | None = None) -> float:
        """Speed droop (w_no_load - w_full_load) / w_full_load at a fixed lever, from Eq. 6's equilibria."""
        w_fl = self.equilibrium_speed(self.p.full_load_stop_mm, lever)
        w_nl = self.equilibrium_speed(self.p.no_load_rack_mm, lever)
        return (w_nl - w_fl) / w_fl

    def natural_frequency(self, speed_rad_s: float) -> tuple[float, float]:
        """(undamped natural frequency rad/s, damping ratio) of the linearised rack dynamics at this speed."""
        p = self.p
        k = -(p.c2_per_s2 + p.c4_per_rad2 * speed_rad_s ** 2)
        wn = math.sqrt(k)
        return wn, -p.c1_per_s / (2.0 * wn)

    # --- dynamics --------------------------------------------------------------------------------
    def integrate(self, speeds_rad_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance one degree per speed sample; returns the rack and rack velocity at the end of each."""
        speeds = np.ascontiguousarray(speeds_rad_s, dtype=np.float64)
        if not np.all(np.isfinite(speeds)) or np.any(speeds <= 0.0):
            bad = float(speeds[~(np.isfinite(speeds) & (speeds > 0.0))][0])
            raise ValueError(f"governor: shaft speed_rad_s = {bad!r}: must be finite and > 0")
        z_out = np.empty_like(speeds)
        v_out = np.empty_like(speeds)
        p = self.p
        self.z, self.v = _governor_kernel(self.z, self.v, speeds, p.c1_per_s, p.c2_per_s2,
                                          p.c3_mm_s2_per_rad2, p.c4_per_rad2, self.c5(),
                                          p.idle_stop_mm, p.full_load_stop_mm, z_out, v_out)
        return z_out, v_out
