"""Scenarios: steady state at a speed and load, and the brake-lever load ramp with the governor free.

**Steady state** (``kind: steady``, and the start of every transient):

* the dyno holds the shaft at ``speed_rpm`` (speed-hold mode);
* ``load_pct = 100``: the rack sits at the governor's full-load stop (speed lever at its maximum);
  otherwise a slow outer controller moves the rack, every ``torque_control_every`` engine cycles, by
  ``torque_gain`` times the secant step towards the target cycle-mean brake torque
  ``load_pct/100 * full_load_torque(speed)`` (the dyno's full-load torque curve); between updates the
  governor's speed lever is set so that the rack is an equilibrium of Eq. 6 at that speed (the rack is
  held still, as the operator would set it);
* cyclic convergence: the relative change of imep, speed and boost below ``tolerance`` from cycle to cycle
  over ``converged_cycles`` consecutive cycles -- tested as their spread (max - min) over the window of the
  last ``converged_cycles + 1`` cycles -- and the brake torque within ``tolerance`` of its target, after at
  least ``min_cycles``;
* at the end k_L = T_brake / w^2 and the governor's speed lever are set so that the point found is an
  equilibrium of the free shaft + governor, so a transient can start from it.

**Load ramp** (``kind: load_ramp``): from that steady state the speed hold is released, the governor is
free, and ``ramp_start_cycle`` engine cycles later the brake lever ramps in ``ramp_time_s`` to the lever
whose k_L absorbs ``target_load_pct`` % of the full-load torque at ``target_load_speed_rpm`` (default
``speed_rpm``) once the brake's water fill has settled (the load follows the fill, with its dead time and lag:
sim_core.drivetrain.dyno); ``transient_cycles`` engine cycles are run and summarised.

Nothing here is fitted to an expected result: the controller only realises the requested load.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

from sim_core.config import ConfigError
from sim_core.run.engine_config import EngineConfig
from sim_core.run.plant import RPM_PER_RAD_S, Plant, PlantComponents
from sim_core.run.scenario_config import LoadedScenario, Scenario, load_scenario

ProgressFn = Callable[[str, int, dict, float], None]

REQUIRED_SECTIONS = ("engine", "fuel_pump", "governor", "dyno", "valves", "throat", "combustion", "heat_transfer",
                     "friction", "cylinder", "turbocharger")


# ---------------------------------------------------------------------------------------------------
# building the plant
# ---------------------------------------------------------------------------------------------------
def build_components(engine: EngineConfig, block_deg: int, speed_rad_s: float, rack_mm: float) -> PlantComponents:
    """The real components, from the validated engine configuration."""
    engine.require(*REQUIRED_SECTIONS)
    from sim_core.airpath.turbocharger import AirPath
    from sim_core.cylinder.cylinder import Cylinder, CylinderParams
    from sim_core.drivetrain.dyno import Dyno
    from sim_core.fuel_system.fuel_pump import FuelPump

    pump = FuelPump(engine.fuel_pump, engine.governor, block_deg=block_deg, initial_speed_rad_s=speed_rad_s,
                    rack_mm=rack_mm)
    dyno = Dyno(engine.dyno, speed_rad_s)
    airpath = AirPath.from_config(engine)
    cparams = CylinderParams.from_engine_config(engine)
    cylinders = [Cylinder(cparams, i) for i in range(1, 7)]
    return PlantComponents(cylinders, pump, dyno, airpath)


def build_plant(engine: EngineConfig, scenario: Scenario, components: PlantComponents | None = None,
                rack_mm: float | None = None) -> Plant:
    """A plant at theta = 0: shaft at scenario.speed_rpm, rack at a first guess for scenario.load_pct."""
    speed = scenario.speed_rpm / RPM_PER_RAD_S
    if components is None:
        if rack_mm is None:
            rack_mm = _guess_rack_from_config(engine, scenario.load_pct / 100.0)
        components = build_components(engine, scenario.block_deg, speed, rack_mm)
    return Plant(components, scenario.block_deg, engine.engine.swept_volume_m3,
                 record_cycles=scenario.record_cycles)


def _guess_rack_from_config(engine: EngineConfig, load_fraction: float) -> float:
    g = engine.governor
    z0 = engine.fuel_pump.zero_delivery_rack_mm
    u = min(1.0, 0.12 + 0.88 * max(load_fraction, 0.0))
    return float(min(g.full_load_stop_mm, max(g.idle_stop_mm, z0 + u * (g.full_load_stop_mm - z0))))


# ---------------------------------------------------------------------------------------------------
# running
# ---------------------------------------------------------------------------------------------------
@dataclass
class RunResult:
    loaded: LoadedScenario
    plant: Plant
    converged: bool                  # steady phase reached cyclic convergence
    steady_cycles: int               # engine cycles of the steady phase
    steady_residual: float
    steady: dict                     # last cycle of the steady phase
    equilibrium: dict                # k_L, levers and rack set for the free shaft at the end of the steady phase
    transient_from_cycle: int | None = None
    final_residual: float = math.nan
    wall_s: float = 0.0
    notes: list = field(default_factory=list)

    @property
    def scenario(self) -> Scenario:
        return self.loaded.scenario

    @property
    def last(self) -> dict:
        return self.plant.cycles[-1]

    @property
    def last_converged(self) -> bool:
        """The last cycle's change to the one before is below the tolerance (for a transient: settled)."""
        if self.transient_from_cycle is None:
            return self.converged
        return bool(self.final_residual < self.scenario.tolerance)


CONVERGENCE_KEYS = ("imep_bar", "speed_rpm", "boost_bar")


def cycle_residual(prev: dict | None, cur: dict) -> float:
    """Largest relative cycle-to-cycle change of imep, speed and boost."""
    if prev is None:
        return math.inf
    r = 0.0
    for key in CONVERGENCE_KEYS:
        a, b = prev[key], cur[key]
        scale = max(abs(b), 1e-9)
        r = max(r, abs(b - a) / scale)
    return r


def window_residual(cycles: list[dict]) -> float:
    """Largest relative spread (max - min over |last|) of imep, speed and boost over ``cycles``: below the
    tolerance over a window of several cycles, a slow drift (e.g. of the turbocharger) is not mistaken for
    convergence the way a single cycle-to-cycle change could be."""
    if len(cycles) < 2:
        return math.inf
    r = 0.0
    for key in CONVERGENCE_KEYS:
        vals = [c[key] for c in cycles]
        r = max(r, (max(vals) - min(vals)) / max(abs(vals[-1]), 1e-9))
    return r


def _hold_rack(pump, rack_mm: float, speed_rad_s: float, full_load: bool) -> None:
    """Hold the rack still at ``rack_mm`` (speed lever set for an equilibrium there)."""
    g = pump.governor
    if full_load:
        pump.set_state(g.p.full_load_stop_mm, 0.0, speed_rad_s)
        pump.set_speed_lever(1.0)
        return
    try:
        pump.set_equilibrium(rack_mm, speed_rad_s)
    except ValueError as exc:
        raise ConfigError(f"speed_rpm = {speed_rad_s * RPM_PER_RAD_S:.6g}: the governor cannot hold the rack at "
                          f"{rack_mm:.4g} mm at this speed ({exc})") from None


def run_steady(plant: Plant, sc: Scenario, progress: ProgressFn | None = None) -> tuple[bool, int, float, dict]:
    """Steady state at sc.speed_rpm, sc.load_pct (speed hold; rack controller); see the module docstring."""
    dyno, pump = plant.c.dyno, plant.c.pump
    g = pump.governor
    w = sc.speed_rpm / RPM_PER_RAD_S
    dyno.hold_speed(w)
    full = sc.load_pct >= 100.0
    t_fl = dyno.full_load_torque(w)
    t_target = sc.load_pct / 100.0 * t_fl
    z_lo = max(g.p.idle_stop_mm, pump.p.zero_delivery_rack_mm)
    z_hi = g.p.full_load_stop_mm
    z = g.p.full_load_stop_mm if full else float(min(max(g.z, z_lo), z_hi))
    _hold_rack(pump, z, w, full)
    slope0 = t_fl / max(z_hi - pump.p.zero_delivery_rack_mm, 1e-9)     # N m per mm, first guess
    slope = slope0
    last_update = -1
    z_prev_upd = t_prev_upd = None
    prev = None
    hist: list[dict] = []
    res = math.inf
    n = 0
    torque_scale = max(t_target, 0.1 * t_fl)
    for n in range(1, sc.max_cycles + 1):
        s = plant.run_cycles(1)[0]
        prev = s
        hist.append(s)
        if len(hist) > sc.converged_cycles + 1:
            hist.pop(0)
        res = window_residual(hist) if len(hist) == sc.converged_cycles + 1 else math.inf
        err = 0.0 if full else (s["torque_nm"] - t_target) / torque_scale
        ok = res < sc.tolerance and abs(err) < sc.tolerance
        if progress:
            progress("steady", n, s, max(res, abs(err)))
        if ok and n >= sc.min_cycles:
            return True, n, res, s
        if not full and (n - last_update) >= sc.torque_control_every and abs(err) >= 0.25 * sc.tolerance:
            t = s["torque_nm"]
            if z_prev_upd is not None and abs(z - z_prev_upd) > 1e-6:
                sec = (t - t_prev_upd) / (z - z_prev_upd)
                if math.isfinite(sec) and sec > 0:
                    slope = min(max(sec, 0.25 * slope0), 4.0 * slope0)
            z_prev_upd, t_prev_upd = z, t
            z = float(min(max(z + sc.torque_gain * (t_target - t) / slope, z_lo), z_hi))
            _hold_rack(pump, z, w, False)
            last_update = n
    return False, n, res, prev


def set_free_equilibrium(plant: Plant, sc: Scenario, last: dict) -> dict:
    """Make the point found an equilibrium of the free shaft + governor: k_L and the speed lever."""
    dyno, pump = plant.c.dyno, plant.c.pump
    w = last["speed_rpm"] / RPM_PER_RAD_S
    torque = last["torque_nm"]
    if torque <= 0:
        raise ConfigError(f"load_pct = {sc.load_pct!r}: the engine gives no brake torque at this point "
                          f"({torque:.1f} N m), nothing for the brake to absorb")
    k_l = torque / (w * w)
    try:
        dyno.set_load_coefficient(k_l)
    except ValueError as exc:
        raise ConfigError(f"load_pct = {sc.load_pct!r}: brake cannot absorb {torque:.1f} N m at "
                          f"{last['speed_rpm']:.1f} rpm ({exc})") from None
    g = pump.governor
    if sc.load_pct >= 100.0:
        lever = 1.0
        pump.set_speed_lever(lever)
    else:
        lever = pump.set_equilibrium(g.z, w)
    return {"load_coefficient_nm_s2": k_l, "brake_lever": dyno.lever_at(dyno.time), "speed_lever": lever,
            "rack_mm": g.z, "speed_rpm": last["speed_rpm"], "torque_nm": torque}


@dataclass(frozen=True)
class RampCommand:
    """The scenario's load ramp as a command (the fields of the LoadRamp action goal): from sim time
    ``start_time_s`` the brake lever moves in ``duration_s`` to the lever whose k_L absorbs
    ``target_load_pct`` % of the full-load torque at ``reference_speed_rpm``."""

    target_load_pct: float
    duration_s: float
    start_time_s: float
    reference_speed_rpm: float

    def lever_ramp(self, dyno):
        """The dyno's LeverRamp for this command (ValueError when no lever absorbs the target)."""
        from sim_core.drivetrain.dyno import LeverRamp

        w_ref = self.reference_speed_rpm / RPM_PER_RAD_S
        lever = dyno.lever_for_load_coefficient(dyno.load_coefficient_for_load(self.target_load_pct / 100.0, w_ref))
        return LeverRamp(self.start_time_s, self.duration_s, lever)


def ramp_command(plant: Plant, sc: Scenario) -> RampCommand:
    """The ramp of a load-ramp scenario once its steady state is solved: it starts ``ramp_start_cycle``
    engine cycles (at the last steady cycle's mean speed) after the current sim time. ``bench up`` sends
    exactly this through the LoadRamp action, so the graph and ``bench run`` ramp alike."""
    cycle_s = 4.0 * math.pi / (plant.cycles[-1]["speed_rpm"] / RPM_PER_RAD_S)
    return RampCommand(float(sc.target_load_pct), float(sc.ramp_time_s),
                       plant.c.dyno.time + sc.ramp_start_cycle * cycle_s, float(sc.load_speed_rpm))


def run_transient(plant: Plant, sc: Scenario, progress: ProgressFn | None = None) -> float:
    """Release the speed hold, ramp the brake lever, run sc.transient_cycles cycles with the governor free."""
    dyno = plant.c.dyno
    dyno.hold_speed(None)
    plant.start_trace()
    try:
        ramp = ramp_command(plant, sc).lever_ramp(dyno)
    except ValueError as exc:
        raise ConfigError(f"target_load_pct = {sc.target_load_pct!r}: {exc}") from None
    dyno.set_lever_ramp(ramp)
    prev = plant.cycles[-1]
    res = math.inf
    for n in range(1, sc.transient_cycles + 1):
        s = plant.run_cycles(1)[0]
        res = cycle_residual(prev, s)
        prev = s
        if progress:
            progress("transient", n, s, res)
    return res


@dataclass
class InitialState:
    """The scenario's steady state made an equilibrium of the free shaft + governor (see the module docstring):
    the first half of every run, in-process or on the node graph."""

    plant: Plant
    converged: bool
    steady_cycles: int
    residual: float
    last_cycle: dict
    equilibrium: dict
    notes: list


def solve_initial_state(loaded: LoadedScenario, progress: ProgressFn | None = None,
                        components: PlantComponents | None = None) -> InitialState:
    """Build the plant, run the steady state and set the free equilibrium (the speed hold is still on)."""
    sc = loaded.scenario
    plant = build_plant(loaded.engine, sc, components)
    converged, n, res, last = run_steady(plant, sc, progress)
    notes = []
    if not converged:
        notes.append(f"steady state not converged after {n} cycles (residual {res:.3g} >= {sc.tolerance})")
    if not converged and not last["torque_nm"] > 0:
        raise ConfigError(f"steady state at speed_rpm = {sc.speed_rpm!r}, load_pct = {sc.load_pct!r} did not converge "
                          f"in {n} cycles (residual {res:.3g}) and ended without brake torque "
                          f"({last['torque_nm']:.1f} N m); with block_deg = {sc.block_deg!r} try a smaller block")
    eq = set_free_equilibrium(plant, sc, last)
    return InitialState(plant, converged, n, res, last, eq, notes)


def run_cycles_after_start(sc: Scenario) -> int:
    """Engine cycles a run goes on after its initial state: the ramp's start and transient, or min_cycles."""
    return (sc.ramp_start_cycle + sc.transient_cycles) if sc.kind == "load_ramp" else sc.min_cycles


def run_scenario(loaded: LoadedScenario, progress: ProgressFn | None = None,
                 components: PlantComponents | None = None) -> RunResult:
    t_wall = time.perf_counter()
    sc = loaded.scenario
    start = solve_initial_state(loaded, progress, components)
    plant = start.plant
    result = RunResult(loaded, plant, start.converged, start.steady_cycles, start.residual, dict(start.last_cycle),
                       start.equilibrium, notes=start.notes)
    if sc.kind == "load_ramp":
        result.transient_from_cycle = len(plant.cycles)
        result.final_residual = run_transient(plant, sc, progress)
    result.wall_s = time.perf_counter() - t_wall
    return result


__all__ = ["RunResult", "InitialState", "run_scenario", "solve_initial_state", "run_cycles_after_start", "run_steady",
           "run_transient", "set_free_equilibrium", "build_plant", "build_components", "cycle_residual",
           "load_scenario"]
