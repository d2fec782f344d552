"""One cylinder of the IDI engine (main chamber + prechamber) as a block component (docs/components.md).

``Cylinder(params, cylinder_index)`` holds the state; ``advance(window, speed, intake, exhaust, commands)``
integrates the K degrees of the block in a single numba call (``cylinder_kernel.run_block``) and returns a
``CylinderOutput``.  The physics and the conservative scheme are described in ``cylinder_kernel``; the
sub-models in thermo, geometry, flow, combustion, heat_transfer and friction.

Cylinder angle φ = (θ − offset) mod 720 with ``records.cylinder_offset_deg``; the cycle index of a sample at
engine angle θ is ⌊(θ − offset)/720⌋ + 1 (``fuel_pump.cycle_index``).  An InjectionCommand for cycle c starts
at engine angle offset + 720 (c − 1) + start_deg; it is delivered exactly (mass_kg) even if it arrives late
(the missed part is injected at the first sub-step).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sim_core.config import CONFIG_DIR, from_dict, read_yaml
from sim_core.cylinder import kernel as ck
from sim_core.cylinder.combustion import CombustionParams
from sim_core.cylinder.flow import ThroatParams
from sim_core.cylinder.friction import FrictionParams
from sim_core.cylinder.geometry import EngineGeometry, ValveParams, cam_vector
from sim_core.cylinder.heat_transfer import HeatTransferParams
from sim_core.fuel_system import fuel_line as fl
from sim_core.fuel_system.line_params import FuelLineParams
from sim_core.properties import thermo
from sim_core.records import BlockWindow, CylinderOutput, InjectionCommand, cylinder_offset_deg

AIR_Y = np.array([0.21 * thermo.MW_KG_PER_MOL[0], 0.79 * thermo.MW_KG_PER_MOL[1], 0.0, 0.0])
AIR_Y = AIR_Y / AIR_Y.sum()


@dataclass(frozen=True)
class CylinderSettings:
    """Crank-train mass, initial state and integration controls (``cylinder:`` section)."""

    reciprocating_mass_kg: float = field(metadata={"min": 0.0})
    initial_p_pa: float = field(default=1.4e5, metadata={"gt": 0.0})
    initial_t_k: float = field(default=330.0, metadata={"gt": 0.0})
    min_substeps_per_deg: int = field(default=1, metadata={"min": 1, "max": 1000})
    min_substeps_combustion: int = field(default=3, metadata={"min": 1, "max": 1000})
    max_substeps_per_deg: int = field(default=64, metadata={"min": 1, "max": 10000})
    stability_factor: float = field(default=1.0, metadata={"gt": 0.0, "max": 2.0})
    flow_linear_fraction: float = field(default=0.01, metadata={"gt": 0.0, "max": 0.2})
    throat_flux_limiter: bool = True
    # valve overlap with the limiter on: sub-steps so that the explicit step's stiffness stays below this many
    # times stability_factor (the limiter damps only the rest); 0 = no extra sub-steps in the overlap
    overlap_limiter_allowance: float = field(default=0.0, metadata={"min": 0.0, "max": 1000.0})
    # the manifold pressures a block is integrated against: extrapolated linearly from the air path's last
    # two samples for at most this many degrees into the block, then held (0: held over the whole block)
    manifold_extrapolation_deg: float = field(default=0.0, metadata={"min": 0.0, "max": 720.0})

    def validate(self, where: str = "cylinder") -> None:
        from sim_core.config import ConfigError

        if self.max_substeps_per_deg < self.min_substeps_per_deg:
            raise ConfigError(f"{where}.max_substeps_per_deg = {self.max_substeps_per_deg!r}: must be >= "
                              f"min_substeps_per_deg ({self.min_substeps_per_deg!r})")


@dataclass(frozen=True)
class CylinderParams:
    """Everything one cylinder needs, assembled from the sections of config/engine.yaml."""

    geometry: EngineGeometry
    valves: ValveParams
    throat: ThroatParams
    combustion: CombustionParams
    heat_transfer: HeatTransferParams
    friction: FrictionParams
    settings: CylinderSettings
    fuel_line: FuelLineParams | None = None    # set: injection by the line model (fuel_pump.model: moc)

    SECTIONS = {"engine": EngineGeometry, "valves": ValveParams, "throat": ThroatParams,
                "combustion": CombustionParams, "heat_transfer": HeatTransferParams, "friction": FrictionParams,
                "cylinder": CylinderSettings}

    @classmethod
    def from_tree(cls, tree: dict) -> "CylinderParams":
        """From a parsed engine.yaml tree (extra sections are ignored)."""
        s = {name: from_dict(tp, tree[name], name) for name, tp in cls.SECTIONS.items()}
        moc = (tree.get("fuel_pump") or {}).get("model", "map") == "moc"
        line = from_dict(FuelLineParams, tree["fuel_line"], "fuel_line") if moc else None
        return cls(s["engine"], s["valves"], s["throat"], s["combustion"], s["heat_transfer"], s["friction"],
                   s["cylinder"], line)

    @classmethod
    def from_engine_config(cls, cfg) -> "CylinderParams":
        """From a validated ``engine_config.EngineConfig``."""
        moc = "fuel_pump" in cfg and cfg["fuel_pump"].model == "moc"
        if moc:
            cfg.require("fuel_line")
        return cls(cfg["engine"], cfg["valves"], cfg["throat"], cfg["combustion"], cfg["heat_transfer"],
                   cfg["friction"], cfg["cylinder"], cfg["fuel_line"] if moc else None)

    @classmethod
    def load(cls, path=None) -> "CylinderParams":
        return cls.from_tree(read_yaml(path or CONFIG_DIR / "engine.yaml"))

    def packed(self) -> np.ndarray:
        """The float64 parameter vector of cylinder_kernel (indices P_*)."""
        g, v, c, h, st = self.geometry, self.valves, self.combustion, self.heat_transfer, self.settings
        P = np.zeros(ck.NPARAM)
        P[ck.P_RCRANK] = g.crank_radius_m
        P[ck.P_ROD] = g.conrod_to_crank_ratio
        P[ck.P_APIST] = g.piston_area_m2
        P[ck.P_VCM] = g.main_clearance_volume_m3
        P[ck.P_VPRE] = g.prechamber_volume_m3
        P[ck.P_BORE] = g.bore_m
        P[ck.P_DPRE] = g.prechamber_diameter_m
        P[ck.P_APREW] = g.prechamber_wall_area_m2
        P[ck.P_STROKE] = g.stroke_m
        P[ck.P_IVO], P[ck.P_IVC], P[ck.P_EVO], P[ck.P_EVC] = g.ivo_deg, g.ivc_deg, g.evo_deg, g.evc_deg
        P[ck.P_DI], P[ck.P_LI], P[ck.P_NI] = v.intake_diameter_m, v.intake_max_lift_m, v.intake_valve_count
        P[ck.P_DE], P[ck.P_LE], P[ck.P_NE] = v.exhaust_diameter_m, v.exhaust_max_lift_m, v.exhaust_valve_count
        P[ck.P_CD0], P[ck.P_CD1], P[ck.P_LDF] = v.cd_closed, v.cd_open, v.ld_full
        P[ck.P_CDA_THR] = self.throat.discharge_coefficient * g.throat_area_m2
        P[ck.P_LIN] = st.flow_linear_fraction
        P[ck.P_NMIN], P[ck.P_NMAX] = st.min_substeps_per_deg, st.max_substeps_per_deg
        P[ck.P_STAB] = st.stability_factor
        P[ck.P_K1P], P[ck.P_K2P], P[ck.P_ACTP] = c.pre_k1_ref, c.pre_k2, c.pre_activation_t_k
        P[ck.P_K1M], P[ck.P_K2M], P[ck.P_ACTM] = c.main_k1_ref, c.main_k2, c.main_activation_t_k
        P[ck.P_X], P[ck.P_M], P[ck.P_SMDREF], P[ck.P_RHOF] = (c.exponent_x, c.exponent_m, c.smd_ref_um,
                                                              c.fuel_density_kg_m3)
        P[ck.P_AM], P[ck.P_AP], P[ck.P_B], P[ck.P_CRAD] = h.a_main, h.a_pre, h.b, h.c_radiation
        P[ck.P_TW], P[ck.P_DTPIST], P[ck.P_DTHEAD], P[ck.P_DTPRE] = (h.liner_t_k, h.piston_dt_k, h.head_dt_k,
                                                                    h.pre_dt_k)
        P[ck.P_MREC] = st.reciprocating_mass_kg
        P[ck.P_PCC] = self.friction.crankcase_p_pa
        P[ck.P_THRLIM] = 1.0 if st.throat_flux_limiter else 0.0
        P[ck.P_NMINC] = st.min_substeps_combustion
        P[ck.P_XCH] = self.throat.exchange_per_deg
        P[ck.P_OVLALLOW] = st.overlap_limiter_allowance
        P[ck.P_CAM:ck.P_CAM + ck.NCAM] = cam_vector(v)
        for base, kind in ((ck.P_CDI, "intake"), (ck.P_CDE, "exhaust")):
            ld, cd = v.cd_table(kind)
            n = len(ld)
            P[base:base + n] = ld
            P[base + ck.CDN:base + ck.CDN + n] = cd
            P[base + 2 * ck.CDN] = n
        return P


def manifold_vector(p_pa: float, t_k: float, y) -> np.ndarray:
    """Packed manifold state (p, T, R, γ, h, s, y[4]) for the kernel, from (p, T, mass fractions)."""
    y = np.asarray(y, dtype=np.float64)
    s = y.sum()
    y = y / s if s > 0 else AIR_Y.copy()
    cp = thermo.mix_cp(t_k, y)
    r = thermo.mix_r(y)
    out = np.empty(ck.NMAN)
    out[ck.M_P], out[ck.M_T], out[ck.M_R], out[ck.M_G] = p_pa, t_k, r, cp / (cp - r)
    out[ck.M_H] = thermo.mix_h(t_k, y)
    out[ck.M_S] = thermo.mix_s(t_k, p_pa, y)
    out[ck.M_Y:ck.M_Y + 4] = y
    return out


# manifold vectors of the latest manifold states (intake and exhaust of the current block), all cylinders
_MANIFOLD_CACHE: dict[tuple, np.ndarray] = {}


def cycle_of(cylinder: int, theta_deg) -> np.ndarray:
    """Cycle index ⌊(θ − offset)/720⌋ + 1 of samples at engine angles θ (same as fuel_pump.cycle_index)."""
    return np.floor((np.asarray(theta_deg, dtype=np.float64) - cylinder_offset_deg(cylinder)) / 720.0).astype(
        np.int64) + 1


class Cylinder:
    """Main chamber + prechamber of cylinder ``cylinder_index`` (1–6); see module docstring."""

    def __init__(self, params: CylinderParams, cylinder_index: int):
        self.params = params
        self.cylinder = int(cylinder_index)
        self.offset = cylinder_offset_deg(self.cylinder)
        self._P = params.packed()
        self._FP = params.friction.as_array()
        self._cmds = np.zeros((0, ck.NCMD))
        self._seen: set = set()
        self.theta_deg = 0
        self.state = self._initial_state()
        self._last_out = None
        line = params.fuel_line
        self._LP = line.packed() if line is not None else np.zeros(0)
        self._ls = line.initial_state() if line is not None else np.zeros(0)
        self._lwk = fl.workspace(line.pipe_cells) if line is not None else np.zeros(0)
        self._nwin = 0.0
        self.injection_log: list[dict] = []     # line model: one row per injection (see _log_injection)
        self._manifold_p_last = None            # (intake, exhaust) pressure the last block started from

    # ------------------------------------------------------------------------------------------------
    def _initial_state(self) -> np.ndarray:
        st_cfg = self.params.settings
        g = self.params.geometry
        phi0 = float((-self.offset) % 720)
        vm = g.main_volume(phi0)
        vp = g.prechamber_volume_m3
        r = thermo.mix_r(AIR_Y)
        t = st_cfg.initial_t_k
        p = st_cfg.initial_p_pa
        s = np.zeros(ck.NSTATE)
        mm = AIR_Y * p * vm / (r * t)
        mp = AIR_Y * p * vp / (r * t)
        s[ck.S_MM:ck.S_MM + 4] = mm
        s[ck.S_MP:ck.S_MP + 4] = mp
        s[ck.S_UM] = thermo.mix_u(t, mm)
        s[ck.S_UP] = thermo.mix_u(t, mp)
        s[ck.S_TM] = s[ck.S_TP] = t
        s[ck.S_K1S] = 1.0
        return s

    def initial_output(self) -> CylinderOutput:
        """State at θ = 0 (one sample, zero increments and torques)."""
        s = self.state
        g = self.params.geometry
        phi0 = float((-self.offset) % 720)
        out = CylinderOutput.zeros(1, cylinder=self.cylinder)
        out.crank_angle_deg[0] = phi0
        out.cycle = cycle_of(self.cylinder, [0.0])
        mm, mp = s[ck.S_MM:ck.S_MM + 4], s[ck.S_MP:ck.S_MP + 4]
        vm = g.main_volume(phi0)
        out.main_v_m3[0] = vm
        out.pre_v_m3[0] = g.prechamber_volume_m3
        out.main_t_k[0] = s[ck.S_TM]
        out.pre_t_k[0] = s[ck.S_TP]
        out.main_p_pa[0] = thermo.mix_r(mm) * s[ck.S_TM] / vm
        out.pre_p_pa[0] = thermo.mix_r(mp) * s[ck.S_TP] / g.prechamber_volume_m3
        out.main_mass_kg[0] = mm
        out.pre_mass_kg[0] = mp
        out.main_fuel_liquid_kg[0] = s[ck.S_LIQM]
        out.main_fuel_prepared_kg[0] = s[ck.S_PREPM]
        out.pre_fuel_liquid_kg[0] = s[ck.S_LIQP]
        out.pre_fuel_prepared_kg[0] = s[ck.S_PREPP]
        return out

    def _accept(self, commands) -> None:
        """Queue this cylinder's new commands (engine-angle start), drop the fully delivered ones."""
        new = []
        for c in commands or ():
            if not isinstance(c, InjectionCommand) or c.cylinder != self.cylinder:
                continue
            if len(self._ls):                       # line model: the command only sets the rack
                self._ls[fl.LS_RACK] = c.rack_mm
            key = (c.cycle, c.start_deg, c.mass_kg)
            if key in self._seen or c.mass_kg <= 0.0 or c.duration_deg <= 0.0:
                continue
            self._seen.add(key)
            th = self.offset + 720.0 * (c.cycle - 1) + c.start_deg
            new.append([th, c.duration_deg, c.mass_kg, c.mean_dp_pa, 0.0])
        cmds = self._cmds
        done = cmds[:, ck.C_DONE] >= cmds[:, ck.C_MASS] if len(cmds) else None
        if not new and (done is None or not done.any()):
            return
        rows = [cmds[~done]] if done is not None else []
        if new:
            rows.append(np.array(new, dtype=np.float64))
        self._cmds = np.ascontiguousarray(np.concatenate(rows)) if rows else np.zeros((0, ck.NCMD))
        if len(self._seen) > 64:  # keep only recent keys (cycles are increasing)
            newest = max(k[0] for k in self._seen)
            self._seen = {k for k in self._seen if k[0] >= newest - 4}

    @staticmethod
    def _manifold(state) -> np.ndarray:
        """Packed manifold vector of (p, T, y), shared by every cylinder that sees the same state in one
        block (a pure function of the key, so sharing changes no bit)."""
        y = state[2]
        key = (float(state[0]), float(state[1]), float(y[0]), float(y[1]), float(y[2]), float(y[3]))
        vec = _MANIFOLD_CACHE.get(key)
        if vec is None:
            if len(_MANIFOLD_CACHE) >= 8:
                _MANIFOLD_CACHE.clear()
            vec = _MANIFOLD_CACHE[key] = manifold_vector(key[0], key[1], np.array(key[2:]))
        return vec

    def advance(self, window: BlockWindow, speed_rad_s: float, intake, exhaust,
                commands: list | None = None) -> CylinderOutput:
        """Integrate block ``window`` at constant speed against the given manifold states (p, T, y) or
        (p, T, y, p one degree earlier): the pressures are extrapolated for ``manifold_extrapolation_deg``
        (one degree earlier: given, else the pressure the previous block started from, else none)."""
        if window.start_deg != self.theta_deg:
            raise ValueError(f"cylinder {self.cylinder}: block starts at {window.start_deg}, state is at "
                             f"{self.theta_deg}")
        omega = float(speed_rad_s)
        if not omega > 0.0:
            raise ValueError(f"cylinder {self.cylinder}: speed must be > 0, got {speed_rad_s!r}")
        self._accept(commands)
        k = int(window.n_deg)
        man_i = self._manifold(intake)
        man_e = self._manifold(exhaust)
        dp_i, dp_e = self._pressure_slopes(intake, exhaust)
        out = np.empty((ck.NOUT, k))
        ck.run_block(self._P, self._FP, self.state, int(window.start_deg), k, int(self.offset), omega, man_i,
                     man_e, dp_i, dp_e, float(self.params.settings.manifold_extrapolation_deg), self._cmds, out,
                     self._LP, self._ls, self._lwk)
        self.theta_deg += k
        if len(self._ls) and self._ls[fl.LS_NWIN] > self._nwin:
            self._nwin = float(self._ls[fl.LS_NWIN])
            self._log_injection()
        self._last_out = out
        return self._record(out, window.start_deg, k)

    def _pressure_slopes(self, intake, exhaust) -> tuple[float, float]:
        """Manifold pressure change per degree at the end of the previous block [Pa/deg] (0 without a
        degree before it, or with the extrapolation off)."""
        p_i, p_e = float(intake[0]), float(exhaust[0])
        last, self._manifold_p_last = self._manifold_p_last, (p_i, p_e)
        if self.params.settings.manifold_extrapolation_deg <= 0.0:
            return 0.0, 0.0
        given = len(intake) > 3 and intake[3] is not None and len(exhaust) > 3 and exhaust[3] is not None
        before = (intake[3], exhaust[3]) if given else last
        if before is None:
            return 0.0, 0.0
        return p_i - float(before[0]), p_e - float(before[1])

    def _log_injection(self) -> None:
        """Append the line's last injection: cycle, needle opening (dynamic timing), start of delivery at the
        pump and duration [°CA], mass, mean nozzle Δp, peak nozzle pressure, rack (the last 64 kept)."""
        s = self._ls
        self.injection_log.append({
            "cycle": int((s[fl.LS_LAST_WTH] - self.offset) // 720) + 1,
            "start_deg": float(s[fl.LS_LAST_START]) if s[fl.LS_LAST_M] > 0.0 else float("nan"),
            "delivery_start_deg": float(s[fl.LS_LAST_DSTART]) if s[fl.LS_LAST_DSTART] >= 0.0 else float("nan"),
            "duration_deg": float(s[fl.LS_LAST_DUR]), "mass_kg": float(s[fl.LS_LAST_M]),
            "mean_dp_pa": float(s[fl.LS_LAST_DP]), "peak_pressure_pa": float(s[fl.LS_LAST_PEAK]),
            "rack_mm": float(s[fl.LS_LAST_RACK])})
        del self.injection_log[:-64]

    def line_mass_kg(self) -> float:
        """Fuel in the injection line + spilled + injected (constant; 0 with the map model)."""
        return float(fl.line_mass(self._LP, self._ls)) if len(self._ls) else 0.0

    @property
    def substeps_last_block(self) -> int:
        """Integration sub-steps used in the last block (diagnostics)."""
        return 0 if self._last_out is None else int(self._last_out[ck.O_NSUB].sum())

    def _record(self, o: np.ndarray, start_deg: int, k: int) -> CylinderOutput:
        """CylinderOutput from the kernel's (NOUT, K) array: scalar fields are row views of the fresh array,
        species fields contiguous (K, 4) copies."""
        rel = np.arange(start_deg + 1 - self.offset, start_deg + k + 1 - self.offset)
        phi = (rel % 720).astype(np.float64)
        cycle = rel // 720 + 1

        def sp(c):
            return np.ascontiguousarray(o[c:c + 4].T)

        return CylinderOutput(
            cylinder=self.cylinder, crank_angle_deg=phi, cycle=cycle,
            main_p_pa=o[ck.O_PM], main_t_k=o[ck.O_TM], main_v_m3=o[ck.O_VM],
            main_mass_kg=sp(ck.O_MM), main_fuel_liquid_kg=o[ck.O_LIQM], main_fuel_prepared_kg=o[ck.O_PREPM],
            pre_p_pa=o[ck.O_PP], pre_t_k=o[ck.O_TP], pre_v_m3=o[ck.O_VP],
            pre_mass_kg=sp(ck.O_MP), pre_fuel_liquid_kg=o[ck.O_LIQP], pre_fuel_prepared_kg=o[ck.O_PREPP],
            work_j=o[ck.O_W], main_heat_j=o[ck.O_QM], pre_heat_j=o[ck.O_QP],
            main_heat_over_t_j_per_k=o[ck.O_QTM], pre_heat_over_t_j_per_k=o[ck.O_QTP],
            fuel_injected_kg=o[ck.O_INJ], main_fuel_burned_kg=o[ck.O_FBM], pre_fuel_burned_kg=o[ck.O_FBP],
            intake_mass_kg=sp(ck.O_MI), intake_enthalpy_j=o[ck.O_HI], intake_entropy_j_per_k=o[ck.O_SI],
            exhaust_mass_kg=sp(ck.O_ME), exhaust_enthalpy_j=o[ck.O_HE], exhaust_entropy_j_per_k=o[ck.O_SE],
            throat_mass_kg=sp(ck.O_MT), throat_enthalpy_j=o[ck.O_HT], throat_entropy_j_per_k=o[ck.O_ST],
            gas_torque_nm=o[ck.O_TQG], inertia_torque_nm=o[ck.O_TQI], friction_torque_nm=o[ck.O_TQF],
            fuel_unburned_exhausted_kg=o[ck.O_FUEX],
        )
