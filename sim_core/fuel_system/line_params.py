"""Parameters of the injection line (``fuel_line:`` section of config/engine.yaml) and a stand-alone driver.

``FuelLineParams`` is the typed section (the provenance of each value is in the YAML); ``packed()`` gives the
float vector of ``fuel_line`` (indices LP_*), ``initial_state()`` a line at rest at ``initial_pressure_pa``.
``FuelLine`` runs one element's line cycle by cycle against a given prechamber pressure (constant, or a
function of the cylinder angle): the stand-alone use of the steady-state tables, the calibration and the
tests.  In the engine the same numba functions run inside the cylinder's block (``fuel_pump.model: moc``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sim_core.fuel_system import fuel_line as fl
from sim_core.fuel_system import fuel_properties as fp
from sim_core.fuel_system.injector import needle_preload
from sim_core.fuel_system.pump_chamber import effective_stroke, plunger_lift, port_area

POS = {"gt": 0.0}


@dataclass(frozen=True)
class FuelLineParams:
    """Pump element, delivery valve, pipe and injector of one cylinder (see ``sim_core.fuel_system.fuel_line``)."""

    # fuel (fuel_properties)
    fuel_density_kg_m3: float = field(metadata=POS)
    fuel_bulk_modulus_pa: float = field(metadata=POS)
    fuel_bulk_modulus_slope: float = field(metadata={"gt": 1.0, "max": 20.0})
    fuel_vapour_pressure_pa: float = field(metadata=POS)
    fuel_viscosity_m2_s: float = field(metadata=POS)
    fuel_viscosity_pressure_coeff_per_pa: float = field(metadata={"min": 0.0})
    # cam and plunger (pump_chamber)
    cam_rise_start_deg: float = field(metadata={"min": 0.0, "max": 719.0})
    cam_rise_deg: float = field(metadata={"gt": 0.0, "max": 360.0})
    cam_lift_m: float = field(metadata=POS)
    plunger_diameter_m: float = field(metadata=POS)
    port_closure_lift_m: float = field(metadata=POS)
    port_diameter_m: float = field(metadata=POS)                  # each port's
    port_count: int = field(metadata={"min": 1, "max": 4})
    port_cd: float = field(metadata={"gt": 0.0, "max": 1.0})
    gallery_pressure_pa: float = field(metadata=POS)
    zero_delivery_rack_mm: float = field(metadata={"min": 0.0})
    effective_stroke_per_rack_mm: float = field(metadata=POS)     # helix lead: mm stroke per mm rack
    chamber_dead_volume_m3: float = field(metadata=POS)           # pump chamber at zero lift
    # delivery valve
    valve_guide_diameter_m: float = field(metadata=POS)
    valve_mass_kg: float = field(metadata=POS)
    valve_preload_n: float = field(metadata={"min": 0.0})
    valve_rate_n_per_m: float = field(metadata={"min": 0.0})
    valve_damping_n_s_per_m: float = field(metadata={"min": 0.0})
    valve_max_lift_m: float = field(metadata=POS)
    valve_retraction_lift_m: float = field(metadata={"min": 0.0})
    valve_cd: float = field(metadata={"gt": 0.0, "max": 1.0})
    valve_passage_area_m2: float = field(metadata=POS)
    delivery_chamber_volume_m3: float = field(metadata=POS)       # valve holder, line side
    # pipe (hp_pipe_moc)
    pipe_length_m: float = field(metadata=POS)
    pipe_inner_diameter_m: float = field(metadata=POS)
    pipe_cells: int = field(metadata={"min": 2, "max": 400})
    courant: float = field(metadata={"gt": 0.0, "max": 1.0})
    max_pressure_pa: float = field(metadata=POS)                  # sets a_max of the Courant step
    # injector
    opening_pressure_pa: float = field(metadata=POS)              # Table 1: 120 bar
    needle_guide_diameter_m: float = field(metadata=POS)
    needle_seat_diameter_m: float = field(metadata=POS)
    needle_mass_kg: float = field(metadata=POS)
    needle_rate_n_per_m: float = field(metadata={"min": 0.0})
    needle_damping_n_s_per_m: float = field(metadata={"min": 0.0})
    needle_max_lift_m: float = field(metadata=POS)
    seat_cd: float = field(metadata={"gt": 0.0, "max": 1.0})
    hole_diameter_m: float = field(metadata=POS)                  # Table 1: one pintle hole of 1 mm
    hole_cd: float = field(metadata={"gt": 0.0, "max": 1.0})
    nozzle_chamber_volume_m3: float = field(metadata=POS)
    sac_volume_m3: float = field(metadata=POS)
    # numerics and window
    linear_dp_pa: float = field(metadata=POS)
    window_start_deg: float = field(metadata={"min": 0.0, "max": 719.0})
    window_end_deg: float = field(metadata={"min": 0.0, "max": 719.0})
    initial_pressure_pa: float = field(metadata=POS)              # line at rest at the first window
    settle_between_injections: bool                               # the frozen part starts from the settled line

    def validate(self, where: str) -> None:
        from sim_core.config import ConfigError
        if self.needle_seat_diameter_m >= self.needle_guide_diameter_m:
            raise ConfigError(f"{where}.needle_seat_diameter_m = {self.needle_seat_diameter_m!r}: must be below "
                              f"needle_guide_diameter_m ({self.needle_guide_diameter_m!r})")
        if self.window_end_deg <= self.window_start_deg:
            raise ConfigError(f"{where}.window_end_deg = {self.window_end_deg!r}: must exceed window_start_deg "
                              f"({self.window_start_deg!r})")
        if self.valve_retraction_lift_m >= self.valve_max_lift_m:
            raise ConfigError(f"{where}.valve_retraction_lift_m = {self.valve_retraction_lift_m!r}: must be below "
                              f"valve_max_lift_m ({self.valve_max_lift_m!r})")
        if self.port_closure_lift_m >= self.cam_lift_m:
            raise ConfigError(f"{where}.port_closure_lift_m = {self.port_closure_lift_m!r}: must be below "
                              f"cam_lift_m ({self.cam_lift_m!r})")

    # ------------------------------------------------------------------------------------------------
    def fuel_vector(self) -> np.ndarray:
        F = np.zeros(fp.NFUEL)
        F[fp.F_RHO0], F[fp.F_K0], F[fp.F_KP] = (self.fuel_density_kg_m3, self.fuel_bulk_modulus_pa,
                                                self.fuel_bulk_modulus_slope)
        F[fp.F_PVAP], F[fp.F_NU0], F[fp.F_ALPHA] = (self.fuel_vapour_pressure_pa, self.fuel_viscosity_m2_s,
                                                    self.fuel_viscosity_pressure_coeff_per_pa)
        return F

    def packed(self) -> np.ndarray:
        """The float64 vector of ``fuel_line`` (fuel properties F_* then LP_*)."""
        P = np.zeros(fl.NLP)
        P[:fp.NFUEL] = self.fuel_vector()
        ag = math.pi / 4.0 * self.needle_guide_diameter_m ** 2
        a_s = math.pi / 4.0 * self.needle_seat_diameter_m ** 2
        P[fl.LP_PHI0], P[fl.LP_RISE], P[fl.LP_LIFT] = self.cam_rise_start_deg, self.cam_rise_deg, self.cam_lift_m
        P[fl.LP_APL] = math.pi / 4.0 * self.plunger_diameter_m ** 2
        P[fl.LP_HPC], P[fl.LP_DPORT], P[fl.LP_CDPORT] = self.port_closure_lift_m, self.port_diameter_m, self.port_cd
        P[fl.LP_PGAL], P[fl.LP_Z0], P[fl.LP_DSDZ] = (self.gallery_pressure_pa, self.zero_delivery_rack_mm,
                                                     self.effective_stroke_per_rack_mm)
        P[fl.LP_V0] = self.chamber_dead_volume_m3
        P[fl.LP_AV] = math.pi / 4.0 * self.valve_guide_diameter_m ** 2
        P[fl.LP_DV], P[fl.LP_MV], P[fl.LP_FV] = self.valve_guide_diameter_m, self.valve_mass_kg, self.valve_preload_n
        P[fl.LP_KV], P[fl.LP_CV] = self.valve_rate_n_per_m, self.valve_damping_n_s_per_m
        P[fl.LP_YMAX], P[fl.LP_YR] = self.valve_max_lift_m, self.valve_retraction_lift_m
        P[fl.LP_CDV], P[fl.LP_APASS], P[fl.LP_VDC] = (self.valve_cd, self.valve_passage_area_m2,
                                                      self.delivery_chamber_volume_m3)
        P[fl.LP_L], P[fl.LP_D], P[fl.LP_N] = self.pipe_length_m, self.pipe_inner_diameter_m, self.pipe_cells
        P[fl.LP_COUR] = self.courant
        P[fl.LP_AMAX] = fp.sound_speed(P, self.max_pressure_pa)
        P[fl.LP_AG], P[fl.LP_AS], P[fl.LP_MN] = ag, a_s, self.needle_mass_kg
        P[fl.LP_FN] = needle_preload(self.opening_pressure_pa, ag, a_s)
        P[fl.LP_KN], P[fl.LP_CN], P[fl.LP_XMAX] = (self.needle_rate_n_per_m, self.needle_damping_n_s_per_m,
                                                   self.needle_max_lift_m)
        P[fl.LP_CDS], P[fl.LP_DS] = self.seat_cd, self.needle_seat_diameter_m
        P[fl.LP_CDAH] = self.hole_cd * math.pi / 4.0 * self.hole_diameter_m ** 2
        P[fl.LP_VCH], P[fl.LP_VSAC] = self.nozzle_chamber_volume_m3, self.sac_volume_m3
        P[fl.LP_DPLIN], P[fl.LP_W0], P[fl.LP_W1] = self.linear_dp_pa, self.window_start_deg, self.window_end_deg
        P[fl.LP_RHOGAL] = fp.density(P, self.gallery_pressure_pa)
        P[fl.LP_SETTLE] = 1.0 if self.settle_between_injections else 0.0
        P[fl.LP_NPORT] = float(self.port_count)
        return P

    def initial_state(self, back_pressure_pa: float = 1.0e5) -> np.ndarray:
        """The line at rest: pipe, delivery and nozzle chambers at ``initial_pressure_pa``, pump chamber at the
        gallery pressure, valve and needle seated, sac at the back pressure."""
        P = self.packed()
        n = self.pipe_cells
        s = np.zeros(fl.state_size(n))
        rho = fp.density(P, self.initial_pressure_pa)
        s[fl.LS_MPC] = fp.density(P, self.gallery_pressure_pa) * self.chamber_dead_volume_m3
        s[fl.LS_MDC] = rho * self.delivery_chamber_volume_m3
        s[fl.LS_MCH] = rho * self.nozzle_chamber_volume_m3
        s[fl.LS_MSAC] = fp.density(P, back_pressure_pa) * self.sac_volume_m3
        v_cell = math.pi / 4.0 * self.pipe_inner_diameter_m ** 2 * self.pipe_length_m / n
        s[fl.NLS_HEAD:fl.NLS_HEAD + n] = rho * v_cell
        s[fl.LS_CSTART] = s[fl.LS_CEND] = s[fl.LS_DSTART] = s[fl.LS_LAST_DSTART] = -1.0
        return s


@dataclass
class Injection:
    """One injection of the stand-alone line: rate per crank degree and its figures."""

    phi_deg: np.ndarray          # degree starts (cylinder angle)
    rate_kg_per_deg: np.ndarray  # mass injected in [φ, φ + 1)
    nozzle_p_pa: np.ndarray      # nozzle-chamber pressure at the end of each degree
    pump_p_pa: np.ndarray        # pump-chamber pressure at the end of each degree
    delivery_p_pa: np.ndarray    # delivery-chamber (pipe inlet) pressure at the end of each degree
    valve_lift_m: np.ndarray     # delivery-valve lift at the end of each degree
    needle_lift_m: np.ndarray    # needle lift at the end of each degree
    port_area_m2: np.ndarray     # open area of the fill and spill ports at the end of each degree
    mass_kg: float
    start_deg: float
    duration_deg: float
    mean_dp_pa: float
    peak_pressure_pa: float
    delivery_start_deg: float    # first flow past the delivery valve (the pump's dynamic start of delivery)


class FuelLine:
    """One pump element's line run stand-alone, one window (injection) per call of ``cycle``."""

    def __init__(self, params: FuelLineParams, state: np.ndarray | None = None):
        self.params = params
        self.LP = params.packed()
        self.state = params.initial_state() if state is None else np.array(state, dtype=np.float64)
        self.wk = fl.workspace(params.pipe_cells)

    def mass(self) -> float:
        return float(fl.line_mass(self.LP, self.state))

    def cycle(self, rack_mm: float, speed_rpm: float, back_pressure_pa=6.0e6) -> Injection:
        """Run the window of one cycle at a fixed rack and speed; ``back_pressure_pa`` a number or a function
        of the cylinder angle φ [deg] (the prechamber pressure)."""
        p = self.params
        omega = speed_rpm * math.pi / 30.0
        self.state[fl.LS_RACK] = rack_mm
        n_before = self.state[fl.LS_NWIN]
        LP, s = self.LP, self.state
        s_eff = effective_stroke(rack_mm, p.zero_delivery_rack_mm, p.effective_stroke_per_rack_mm)
        rows = []
        phi = math.floor(p.window_start_deg)
        while True:
            pb = back_pressure_pa(phi) if callable(back_pressure_pa) else float(back_pressure_pa)
            dm = fl.advance_degree(LP, s, self.wk, float(phi), omega, pb)
            if s[fl.LS_NWIN] > n_before:
                break
            h, _ = plunger_lift(phi + 1.0, p.cam_rise_start_deg, p.cam_rise_deg, p.cam_lift_m)
            v_pc, v_dc, v_ch = fl.lumped_volumes(LP, s, h)
            rows.append((phi, dm, fp.pressure(LP, s[fl.LS_MCH] / v_ch), fp.pressure(LP, s[fl.LS_MPC] / v_pc),
                         fp.pressure(LP, s[fl.LS_MDC] / v_dc), s[fl.LS_Y], s[fl.LS_X],
                         port_area(h, p.port_closure_lift_m, s_eff, p.port_diameter_m, p.port_count)))
            phi += 1
        cols = [np.array(c, dtype=float) for c in zip(*rows)] if rows else [np.zeros(0)] * 8
        return Injection(*cols, float(s[fl.LS_LAST_M]), float(s[fl.LS_LAST_START]), float(s[fl.LS_LAST_DUR]),
                         float(s[fl.LS_LAST_DP]), float(s[fl.LS_LAST_PEAK]), float(s[fl.LS_LAST_DSTART]))
