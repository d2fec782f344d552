"""Schenck hydraulic brake + engine shaft: Eq. 5 integrated per crank degree."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from sim_core.cycle_predictor import CyclePredictor
from sim_core.records import BlockWindow, ShaftOutput
from sim_core.units import RPM_PER_RAD_S

DEG = math.pi / 180.0


@dataclass(frozen=True)
class DynoParams:
    """Shaft inertia, the brake's water fill (lever -> fill dynamics -> k(F)), its load cell, and the engine's
    full-load torque curve (for load %).

    ``inertia_kg_m2`` is G_tot (engine + flywheel + brake rotor, Table 1): the shaft integrates with it alone;
    ``rotor_inertia_kg_m2`` is the brake rotor's part of it (reported, never added again).
    Fill: the lever sets the steady fill F_ss = lever (the inlet valve opening; assumed linear), the casing
    follows it after ``fill_dead_time_s`` with the first-order lag tau dF/dt = F_ss - F, tau =
    ``fill_time_constant_s`` while filling and ``drain_time_constant_s`` while draining (0 = instantaneous).
    Absorbed torque T_L = k(F) w^2 with k(F) the table ``fill_points`` -> ``load_coefficient_points_nm_s2``
    (linear in between, monotone). Load cell: first-order low-pass of T_L, -3 dB at ``load_cell_bandwidth_hz``.
    """

    inertia_kg_m2: float = field(metadata={"gt": 0.0})
    fill_points: tuple[float, ...] = field(metadata={"min": 0.0, "max": 1.0})   # increasing, 0 ... 1
    load_coefficient_points_nm_s2: tuple[float, ...] = field(metadata={"min": 0.0})  # k_L at those fills
    full_load_speed_rpm: tuple[float, ...] = field(metadata={"gt": 0.0})
    full_load_torque_nm: tuple[float, ...] = field(metadata={"gt": 0.0})
    rotor_inertia_kg_m2: float = field(default=5.375, metadata={"gt": 0.0})
    fill_time_constant_s: float = field(default=0.0, metadata={"min": 0.0, "max": 60.0})
    drain_time_constant_s: float = field(default=0.0, metadata={"min": 0.0, "max": 60.0})
    fill_dead_time_s: float = field(default=0.0, metadata={"min": 0.0, "max": 10.0})
    load_cell_bandwidth_hz: float = field(default=0.0, metadata={"min": 0.0})   # 0 = unfiltered
    # the shaft takes block k's cylinder torques predicted from one engine cycle earlier, corrected a block later
    # (sim_core.cycle_predictor); False: the block k-1 torques as they are (one block late)
    torque_prediction: bool = False

    def validate(self, where: str) -> None:
        from sim_core.config import ConfigError
        fp, kl = np.array(self.fill_points), np.array(self.load_coefficient_points_nm_s2)
        if len(fp) != len(kl) or len(fp) < 2:
            raise ConfigError(f"{where}.fill_points: need >= 2 points and as many load_coefficient_points_nm_s2 "
                              f"(got {len(fp)} and {len(kl)})")
        if fp[0] != 0.0 or fp[-1] != 1.0 or np.any(np.diff(fp) <= 0):
            raise ConfigError(f"{where}.fill_points = {list(self.fill_points)}: must rise strictly from 0 to 1")
        if kl[0] != 0.0 or np.any(np.diff(kl) <= 0):
            raise ConfigError(f"{where}.load_coefficient_points_nm_s2 = {list(kl)}: must start at 0 and rise "
                              "strictly (the map must be invertible)")
        if len(self.full_load_speed_rpm) != len(self.full_load_torque_nm) or \
                np.any(np.diff(self.full_load_speed_rpm) <= 0):
            raise ConfigError(f"{where}.full_load_speed_rpm: must rise strictly, one torque per speed")
        if not self.rotor_inertia_kg_m2 < self.inertia_kg_m2:
            raise ConfigError(f"{where}.rotor_inertia_kg_m2 = {self.rotor_inertia_kg_m2!r}: the brake rotor is part "
                              f"of inertia_kg_m2 = {self.inertia_kg_m2!r} (G_tot), so it must be smaller")

    @property
    def load_cell_time_constant_s(self) -> float:
        """tau = 1 / (2 pi f_-3dB) of the first-order load-cell filter (0 when unfiltered)."""
        return 1.0 / (2.0 * math.pi * self.load_cell_bandwidth_hz) if self.load_cell_bandwidth_hz > 0 else 0.0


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
def _command_at(ts, vs, t):
    """Piecewise-linear lever command through the breakpoints (ts, vs) (ts non-decreasing; equal times are a
    step, right-continuous); constant before the first and after the last breakpoint."""
    n = ts.shape[0]
    if t < ts[0]:
        return vs[0]
    if t >= ts[n - 1]:
        return vs[n - 1]
    i = np.searchsorted(ts, t, side="right") - 1        # ts[i] <= t < ts[i + 1], so ts[i + 1] > ts[i]
    if vs[i + 1] == vs[i]:
        return vs[i]
    return vs[i] + (vs[i + 1] - vs[i]) * (t - ts[i]) / (ts[i + 1] - ts[i])


@njit(cache=True)
def _shaft_kernel(w, t, fill, meas, te, tf, inertia, hold, cmd_t, cmd_v, fill_pts, kl_pts,
                  tau_fill, tau_drain, dead, tau_cell, o_t, o_w, o_tl, o_lev, o_kl, o_fill, o_meas):
    """Per degree: the lever at the degree's start time, the fill command F_ss = lever(t - dead time) and
    k = k(F) with F at the degree's start; u = w^2 obeys du/dθ = (2/G)(T − k u) (exact for constant
    T = T_e − T_fr over the degree); time by ∫dθ/w with w^2 linear in θ; then F and the load-cell reading
    relax exactly over the degree's Δt towards the (constant over the degree) command and absorbed torque.
    Returns (w, t, fill, measured torque, stalled index)."""
    dth = math.pi / 180.0
    for j in range(te.shape[0]):
        lev = _command_at(cmd_t, cmd_v, t)
        f_cmd = _command_at(cmd_t, cmd_v, t - dead)
        k = np.interp(fill, fill_pts, kl_pts)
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
            return w, t, fill, meas, j
        w1 = math.sqrt(u1)
        dt = 2.0 * dth / (w + w1)
        t += dt
        w = w1
        tau = tau_fill if f_cmd > fill else tau_drain
        if tau > 0.0:
            fill = f_cmd + (fill - f_cmd) * math.exp(-dt / tau)
        else:
            fill = f_cmd
        if tau_cell > 0.0:
            meas = tl + (meas - tl) * math.exp(-dt / tau_cell)
        else:
            meas = tl
        o_t[j] = t
        o_w[j] = w
        o_tl[j] = tl
        o_lev[j] = lev
        o_kl[j] = k
        o_fill[j] = fill
        o_meas[j] = meas
    return w, t, fill, meas, -1


class StallError(RuntimeError):
    """The net torque brought the shaft to rest."""


class Dyno:
    """Engine shaft on a Schenck variable-fill hydraulic brake, paper Eq. 5 [P; Watson & Marzouk 1977] with the
    water-fill dynamics of MODEL.md 6:

        G_tot dω/dt = T_e − T_L − T_fr,   T_L = k(F) ω²  (a hydraulic brake only absorbs power, k ≥ 0),
        τ dF/dt = F_ss(lever(t − t_d)) − F,   τ = τ_fill (F_ss > F) or τ_drain (F_ss < F),  F_ss = lever,

    G_tot = 15.6 kg·m² (Table 1, the 5.375 kg·m² brake rotor included once). The lever (0–1) opens the water
    inlet; the absorbed torque follows the fill F of the casing, not the lever: a LeverRamp moves the lever in
    sim time, the fill follows it after the dead time t_d with the fill or drain time constant, and k(F) is the
    calibrated monotone table ``fill_points`` → ``load_coefficient_points_nm_s2``. Integrated per crank degree
    in the energy form: with u = ω², G du/dθ = 2 (T − k u) is solved exactly over a degree for constant
    T = T_e − T_fr and k (F at the degree's start), so a constant net torque and k = 0 give
    ω²_{n+1} = ω²_n + 2 T Δθ / G exactly; time advances by Δt = 2Δθ / (ω_n + ω_{n+1}); F relaxes exactly over
    Δt towards the command held over the degree. The trunnion load cell reads T_L through a first-order
    low-pass (``load_cell_bandwidth_hz``): ``measured_torque_nm``, the DAQ's brake torque channel.

    ``advance(window, engine_torque_nm, friction_torque_nm)``: the per-degree sums over the cylinders of
    gas + inertia torque and of friction torque (a positive loss) of block k−1 (K samples). With
    ``torque_prediction`` the shaft applies them by the block coupling's rule (sim_core.cycle_predictor): block
    k's torques predicted by those one engine cycle earlier plus the previous block's prediction error, so the
    torque pulses act at their own degrees instead of K degrees late; the record's torques are those applied.
    Speed-hold mode (``hold_speed``): ω stays constant; time, the fill and the load torque k(F) ω² still evolve.
    """

    def __init__(self, params: DynoParams, initial_speed_rad_s: float, lever: float = 0.0):
        self.p = params
        self._fill_pts = np.array(params.fill_points, dtype=np.float64)
        self._kl_pts = np.array(params.load_coefficient_points_nm_s2, dtype=np.float64)
        self._fl_n = np.array(params.full_load_speed_rpm, dtype=np.float64)
        self._fl_t = np.array(params.full_load_torque_nm, dtype=np.float64)
        self.speed = 0.0
        self.time = 0.0
        self.theta = 0
        self.hold = False
        self.fill = 0.0
        self.measured_torque = 0.0
        self.set_state(initial_speed_rad_s, 0.0)
        self._cmd_t = np.array([0.0])
        self._cmd_v = np.array([0.0])
        self.set_lever(lever, settle=True)
        self.predictor = CyclePredictor(2, "dyno", "cylinder torques") if params.torque_prediction else None

    # --- settings (between blocks) ----------------------------------------------------------------
    def set_state(self, speed_rad_s: float, time_s: float | None = None) -> None:
        _check_number("speed_rad_s", speed_rad_s, positive=True)
        self.speed = float(speed_rad_s)
        if time_s is not None:
            _check_number("time_s", time_s)
            self.time = float(time_s)

    def set_lever(self, lever: float, settle: bool = False) -> None:
        """Step the lever now (cancels a ramp still to come). ``settle``: the brake is at once in the steady
        state of that lever (fill F_ss, load cell reading its torque, no command history): a set-up, not a move."""
        _check_lever(lever)
        if settle:
            self._cmd_t = np.array([self.time])
            self._cmd_v = np.array([float(lever)])
            self.fill = float(lever)
            self.measured_torque = float(np.interp(self.fill, self._fill_pts, self._kl_pts)) * self.speed ** 2
            return
        self._set_command(self.time, 0.0, float(lever))

    def set_lever_ramp(self, ramp: LeverRamp) -> None:
        """Ramp from the lever value at ``ramp.start_time_s`` (the current setting) to ``ramp.target``."""
        if not isinstance(ramp, LeverRamp):
            raise TypeError(f"set_lever_ramp: expected a LeverRamp, got {type(ramp).__name__}")
        self._set_command(float(ramp.start_time_s), float(ramp.duration_s), float(ramp.target))

    def _set_command(self, t0: float, dur: float, target: float) -> None:
        """Replace the command from ``t0`` on by a linear move from its value there to ``target`` in ``dur``
        (the past stays: the fill still sees it through the dead time)."""
        start = self.lever_at(t0)
        keep = self._cmd_t <= t0
        self._cmd_t = np.concatenate((self._cmd_t[keep], [t0, t0 + dur]))
        self._cmd_v = np.concatenate((self._cmd_v[keep], [start, target]))

    def set_load_coefficient(self, k_l: float) -> None:
        """Set the brake (settled, see ``set_lever``) to the lever whose steady fill absorbs k_L."""
        self.set_lever(self.lever_for_load_coefficient(k_l), settle=True)

    def hold_speed(self, speed_rad_s: float | None) -> None:
        """Hold the shaft at ``speed_rad_s`` (None releases it and the speed is free again)."""
        if speed_rad_s is None:
            self.hold = False
            return
        self.set_state(speed_rad_s)
        self.hold = True

    def lever_at(self, time_s: float) -> float:
        """The lever command at ``time_s``."""
        return float(_command_at(self._cmd_t, self._cmd_v, float(time_s)))

    def steady_fill(self, lever: float) -> float:
        """F_ss: the fill the casing settles at for this lever (the inlet opening; assumed equal to it)."""
        _check_lever(lever)
        return float(lever)

    def _prune_command(self) -> None:
        """Forget breakpoints no degree can reach any more (older than time - dead time), keeping one."""
        horizon = self.time - self.p.fill_dead_time_s
        i = int(np.searchsorted(self._cmd_t, horizon, side="right")) - 1
        if i > 0:
            self._cmd_t = self._cmd_t[i:].copy()
            self._cmd_v = self._cmd_v[i:].copy()

    # --- maps ------------------------------------------------------------------------------------
    def load_coefficient_at_fill(self, fill: float) -> float:
        """k(F) of the brake's table."""
        _check_number("brake_fill", fill)
        if not 0.0 <= fill <= 1.0:
            raise ValueError(f"dyno: brake_fill = {fill!r}: must be in [0, 1]")
        return float(np.interp(fill, self._fill_pts, self._kl_pts))

    def load_coefficient(self, lever: float) -> float:
        """Steady-state k_L of a lever: k(F_ss(lever))."""
        return self.load_coefficient_at_fill(self.steady_fill(lever))

    def lever_for_load_coefficient(self, k_l: float) -> float:
        """The lever whose steady fill absorbs k_L."""
        _check_number("load_coefficient_nm_s2", k_l)
        if not 0.0 <= k_l <= self._kl_pts[-1]:
            raise ValueError(f"load_coefficient_nm_s2 = {k_l!r}: must be in [0, {self._kl_pts[-1]}] "
                             "(the brake's range at full lever)")
        return float(np.interp(k_l, self._kl_pts, self._fill_pts))    # F_ss = lever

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
    def _record(self, t, w, te, tf, tl, lev, kl, fill, meas, theta) -> ShaftOutput:
        return ShaftOutput(crank_angle_deg=theta, time_s=t, speed_rad_s=w, engine_torque_nm=te,
                           friction_torque_nm=tf, load_torque_nm=tl, brake_lever=lev,
                           load_coefficient_nm_s2=kl, brake_fill=fill, measured_torque_nm=meas)

    def initial_output(self) -> ShaftOutput:
        lev = self.lever_at(self.time)
        kl = self.load_coefficient_at_fill(self.fill)
        one = lambda v: np.array([float(v)])  # noqa: E731
        return self._record(one(self.time), one(self.speed), one(0.0), one(0.0), one(kl * self.speed ** 2),
                            one(lev), one(kl), one(self.fill), one(self.measured_torque), one(self.theta))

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
        if self.predictor is not None:
            applied = self.predictor.applied(int(window.start_deg), np.column_stack((te, tf)))
            te, tf = np.ascontiguousarray(applied[:, 0]), np.ascontiguousarray(applied[:, 1])
        self._prune_command()
        o_t, o_w, o_tl, o_lev, o_kl, o_fill, o_meas = (np.empty(n) for _ in range(7))
        p = self.p
        w, t, fill, meas, bad = _shaft_kernel(
            self.speed, self.time, self.fill, self.measured_torque, te, tf, p.inertia_kg_m2, self.hold,
            self._cmd_t, self._cmd_v, self._fill_pts, self._kl_pts, p.fill_time_constant_s,
            p.drain_time_constant_s, p.fill_dead_time_s, p.load_cell_time_constant_s,
            o_t, o_w, o_tl, o_lev, o_kl, o_fill, o_meas)
        if bad >= 0:
            raise StallError(f"dyno: shaft stalled at engine angle {window.start_deg + bad + 1} deg "
                             f"(speed {w:.3f} rad/s, net torque {te[bad] - tf[bad]:.1f} N m)")
        self.speed, self.time, self.fill, self.measured_torque = w, t, fill, meas
        self.theta = window.start_deg + n
        return self._record(o_t, o_w, te, tf, o_tl, o_lev, o_kl, o_fill, o_meas, window.sample_deg)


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
