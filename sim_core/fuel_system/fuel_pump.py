"""Bosch PE-P in-line fuel pump + variable-speed governor: injection commands per cylinder and cycle."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sim_core.fuel_system.governor import Governor, GovernorParams
from sim_core.records import FIRING_ORDER, BlockWindow, InjectionCommand, PumpOutput, ShaftOutput, cylinder_offset_deg
from sim_core.units import RPM_PER_RAD_S


@dataclass(frozen=True)
class FuelPumpParams:
    """Delivery map, hydraulic delay and nozzle data of the pump-pipe-injector line (see FuelPump)."""

    static_timing_deg: float = field(metadata={"min": 0.0, "max": 719.0})   # phi of port closure
    rated_delivery_kg: float = field(metadata={"gt": 0.0})     # at the full-load stop and rated speed
    rated_speed_rpm: float = field(metadata={"gt": 0.0})
    zero_delivery_rack_mm: float = field(metadata={"min": 0.0})  # rack below which the needle never opens
    speed_coeff_1: float        # delivery factor 1 + a1 (n - 1) + a2 (n - 1)^2, n = N / rated
    speed_coeff_2: float
    pipe_length_m: float = field(metadata={"gt": 0.0})
    fuel_sound_speed_m_s: float = field(metadata={"gt": 0.0})
    line_volume_m3: float = field(metadata={"gt": 0.0})          # delivery valve + pipe + nozzle volume
    fuel_bulk_modulus_pa: float = field(metadata={"gt": 0.0})
    residual_pressure_pa: float = field(metadata={"min": 0.0})   # line pressure between injections
    opening_pressure_pa: float = field(metadata={"gt": 0.0})     # needle opening pressure
    plunger_diameter_m: float = field(metadata={"gt": 0.0})
    plunger_lift_per_deg_mm: float = field(metadata={"gt": 0.0})  # plunger velocity per crank degree
    fuel_density_kg_m3: float = field(metadata={"gt": 0.0})
    nozzle_hole_diameter_m: float = field(metadata={"gt": 0.0})
    nozzle_cd: float = field(metadata={"gt": 0.0, "max": 1.0})
    needle_closing_deg: float = field(metadata={"min": 0.0})      # tail after the plunger spills
    min_mean_dp_pa: float = field(metadata={"min": 0.0})          # floor of the mean nozzle pressure drop
    model: str = field(default="map", metadata={"choices": ("map", "moc")})  # moc: sim_core.fuel_system.fuel_line

    def validate(self, where: str) -> None:
        from sim_core.config import ConfigError
        if self.opening_pressure_pa <= self.residual_pressure_pa:
            raise ConfigError(f"{where}.opening_pressure_pa = {self.opening_pressure_pa!r}: must exceed "
                              f"residual_pressure_pa ({self.residual_pressure_pa!r})")


def cycle_index(cylinder: int, theta_deg: float) -> int:
    """Cycle index of ``cylinder`` at engine angle θ: its passes through φ = 0 in [0, θ].

    Cylinder 1 (at φ = 0 at θ = 0) and every other cylinder are in cycle 1 from their first φ = 0 on; the
    partial cycle a cylinder is in at θ = 0 (φ > 0) is cycle 0.
    """
    return int(math.floor((theta_deg - cylinder_offset_deg(cylinder)) / 720.0)) + 1


def injection_rate(cmd: InjectionCommand, phi_deg):
    """Injection rate [kg/°CA] at cylinder angle φ: half-sine over [start, start + duration].

    dm/dφ = m π / (2 D) · sin(π (φ − start) / D), whose integral over the injection is exactly ``mass_kg``.
    Accepts a scalar or an array of φ (cylinder axis, no wrap: the pump keeps start + duration < 720).
    """
    phi = np.asarray(phi_deg, dtype=np.float64)
    d = cmd.duration_deg
    if d <= 0.0 or cmd.mass_kg <= 0.0:
        out = np.zeros_like(phi)
    else:
        x = (phi - cmd.start_deg) / d
        out = np.where((x >= 0.0) & (x <= 1.0), cmd.mass_kg * math.pi / (2.0 * d) * np.sin(math.pi * x), 0.0)
    return float(out) if out.ndim == 0 else out


def injected_mass(cmd: InjectionCommand, phi_deg):
    """Cumulative injected mass [kg] up to cylinder angle φ (exact integral of ``injection_rate``).

    The per-degree increment of the degree ending at φ is ``injected_mass(cmd, φ) − injected_mass(cmd, φ − 1)``.
    """
    phi = np.asarray(phi_deg, dtype=np.float64)
    d = cmd.duration_deg
    if d <= 0.0 or cmd.mass_kg <= 0.0:
        out = np.zeros_like(phi)
    else:
        x = np.clip((phi - cmd.start_deg) / d, 0.0, 1.0)
        out = 0.5 * cmd.mass_kg * (1.0 - np.cos(math.pi * x))
    return float(out) if out.ndim == 0 else out


class FuelPump:
    """Bosch PE-P in-line pump + pipe + pintle injector — **delivery-map model** (MODEL.md 5), not the
    paper's method-of-characteristics solution of the line hydraulics [P, ref. 33].

    * Fuel per cycle and cylinder, from the rack z and speed N at that cylinder's static injection timing
      (port closure, φ = 154°) [P]: m_f = m_rated · (z − z0)/(z_fl − z0) · [1 + a1 (n − 1) + a2 (n − 1)²],
      n = N / N_rated, zero for z ≤ z0 (the effective stroke then only compresses the line and the needle
      never opens).
    * Dynamic injection timing = static + compression lag + pipe delay: the plunger must first compress the
      line volume V from the residual to the needle opening pressure, V (p_open − p_res)/K_fuel, at
      A_pl · c_pl per crank degree, and the pressure wave then travels the pipe, L / a seconds = 6 N L / a °CA.
    * Duration = delivered volume / (A_pl c_pl) + a needle-closing tail; rate shape a half-sine (see
      ``injection_rate``); mean nozzle Δp from the orifice equation with the half-sine's mean square rate,
      Δp = (π²/8) (ρ/2) (Q_mean / (C_d A_n))², floored at ``min_mean_dp_pa``.
    * The rack follows the governor (Eq. 6, ``sim_core.fuel_system.governor``).

    ``advance(window, shaft)`` takes the block k−1 shaft speed samples (a ShaftOutput or the array
    ``speed_rad_s``), integrates the governor over block k and issues the commands of every cylinder whose
    static timing falls in block k+1 (rack at the end of block k, the last known shaft speed).
    """

    def __init__(self, params: FuelPumpParams, governor: GovernorParams, block_deg: int = 1,
                 initial_speed_rad_s: float = 1500.0 / RPM_PER_RAD_S, lever: float | None = None,
                 rack_mm: float | None = None):
        if block_deg < 1:
            raise ValueError(f"block_deg = {block_deg!r}: must be >= 1")
        self.p = params
        self.governor = Governor(governor)
        self.block_deg = int(block_deg)
        self.speed = float(initial_speed_rad_s)
        if rack_mm is not None:
            self.governor.set_state(rack_mm, 0.0)
        if lever is None:
            lever = self.governor.lever_for_equilibrium(self.governor.z, self.speed)
        self.governor.set_lever(lever)
        self._a_pl = math.pi / 4.0 * params.plunger_diameter_m ** 2
        self._q_geo = self._a_pl * params.plunger_lift_per_deg_mm * 1e-3          # m^3 per crank degree
        v_comp = params.line_volume_m3 * (params.opening_pressure_pa - params.residual_pressure_pa) \
            / params.fuel_bulk_modulus_pa
        self.compression_lag_deg = v_comp / self._q_geo
        self._a_noz = math.pi / 4.0 * params.nozzle_hole_diameter_m ** 2

    # --- settings (between blocks) ----------------------------------------------------------------
    def set_state(self, rack_mm: float, rack_velocity_mm_s: float = 0.0, speed_rad_s: float | None = None):
        self.governor.set_state(rack_mm, rack_velocity_mm_s)
        if speed_rad_s is not None:
            self.speed = float(speed_rad_s)

    def set_speed_lever(self, lever: float) -> None:
        self.governor.set_lever(lever)

    def set_equilibrium(self, rack_mm: float, speed_rad_s: float) -> float:
        """Put the rack at rest at ``rack_mm`` and set the lever that holds it at ``speed_rad_s``."""
        lever = self.governor.lever_for_equilibrium(rack_mm, speed_rad_s)
        self.governor.set_lever(lever)
        self.set_state(rack_mm, 0.0, speed_rad_s)
        return lever

    # --- delivery map ------------------------------------------------------------------------------
    def delivery_kg(self, rack_mm: float, speed_rpm: float) -> float:
        """Fuel delivered per cycle and cylinder [kg] (the calibrated delivery map)."""
        p = self.p
        u = (rack_mm - p.zero_delivery_rack_mm) / (self.governor.p.full_load_stop_mm - p.zero_delivery_rack_mm)
        if u <= 0.0:
            return 0.0
        d = speed_rpm / p.rated_speed_rpm - 1.0
        f = 1.0 + p.speed_coeff_1 * d + p.speed_coeff_2 * d * d
        return max(p.rated_delivery_kg * u * f, 0.0)

    def command(self, cylinder: int, cycle: int, rack_mm: float, speed_rpm: float) -> InjectionCommand:
        """The injection of one cylinder and cycle from the rack and speed at its static timing."""
        p = self.p
        m = self.delivery_kg(rack_mm, speed_rpm)
        delay = self.compression_lag_deg + 6.0 * speed_rpm * p.pipe_length_m / p.fuel_sound_speed_m_s
        start = p.static_timing_deg + delay
        if m <= 0.0:
            return InjectionCommand(cylinder, cycle, start, 0.0, 0.0, 0.0, rack_mm, speed_rpm)
        vol = m / p.fuel_density_kg_m3
        dur = vol / self._q_geo + p.needle_closing_deg
        t_inj = dur / (6.0 * speed_rpm)
        q_mean = vol / t_inj
        dp = (math.pi ** 2 / 8.0) * 0.5 * p.fuel_density_kg_m3 * (q_mean / (p.nozzle_cd * self._a_noz)) ** 2
        dp = max(dp, p.min_mean_dp_pa)
        if start + dur >= 720.0:
            raise ValueError(f"injection of cylinder {cylinder} would wrap past 720 deg "
                             f"(start {start:.1f}, duration {dur:.1f})")
        return InjectionCommand(cylinder, cycle, start, dur, m, dp, rack_mm, speed_rpm)

    def _commands_for(self, lo_deg: int, hi_deg: int) -> list[InjectionCommand]:
        """Commands of every static timing in engine degrees (lo, hi], from the current rack and speed."""
        out = []
        rpm = self.speed * RPM_PER_RAD_S
        st = self.p.static_timing_deg
        for cyl in FIRING_ORDER:
            off = cylinder_offset_deg(cyl)
            j = math.floor((lo_deg - off - st) / 720.0) + 1
            theta = off + st + 720.0 * j
            while theta <= hi_deg:
                if theta > lo_deg:
                    out.append((theta, self.command(cyl, cycle_index(cyl, theta), self.governor.z, rpm)))
                theta += 720.0
        out.sort(key=lambda tc: tc[0])        # in the order of their static timings
        return [c for _, c in out]

    # --- block interface ---------------------------------------------------------------------------
    def initial_output(self) -> PumpOutput:
        """State at θ = 0 (one row) and the commands of block 0's static timings, (0, K]."""
        g = self.governor
        return PumpOutput(np.array([g.z]), np.array([g.v]), self._commands_for(0, self.block_deg))

    def advance(self, window: BlockWindow, shaft) -> PumpOutput:
        speeds = shaft.speed_rad_s if isinstance(shaft, ShaftOutput) else shaft
        speeds = np.asarray(speeds, dtype=np.float64)
        if speeds.ndim != 1 or speeds.size == 0:
            raise ValueError(f"fuel pump: speed_rad_s must be a 1-D array of samples, got shape {speeds.shape}")
        n = window.n_deg
        if speeds.size != n:   # e.g. block 0 fed from a one-row initial output: hold the last sample
            speeds = np.full(n, speeds[-1])
        z, v = self.governor.integrate(speeds)
        self.speed = float(speeds[-1])
        end = window.start_deg + n
        return PumpOutput(z, v, self._commands_for(end, end + n))
