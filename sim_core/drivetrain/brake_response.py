"""Responses of the hydraulic brake alone (shaft held at a speed), for calibrating and testing its fill dynamics.

The shaft is held (``Dyno.hold_speed``), so the absorbed torque is k(F) w^2 at a constant w and only the
brake's lever -> fill -> k(F) chain acts. Used by scripts/calibrate_brake_fill.py (the fill time constant) and
the tests (time constants and dead time recovered from a simulated step).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim_core.drivetrain.dyno import Dyno, DynoParams, LeverRamp
from sim_core.records import BlockWindow
from sim_core.units import RPM_PER_RAD_S


@dataclass(frozen=True)
class BrakeTrace:
    """Per-degree time, lever, fill, absorbed and measured torque of a held-speed brake run."""

    time_s: np.ndarray
    brake_lever: np.ndarray
    brake_fill: np.ndarray
    load_torque_nm: np.ndarray
    measured_torque_nm: np.ndarray


def held_speed_run(params: DynoParams, speed_rpm: float, lever0: float, ramp: LeverRamp, duration_s: float,
                   block_deg: int = 10) -> BrakeTrace:
    """The brake settled at ``lever0`` at ``speed_rpm`` (held), then ``ramp``; ``duration_s`` of sim time."""
    w = speed_rpm / RPM_PER_RAD_S
    dyno = Dyno(params, w, lever=lever0)
    dyno.hold_speed(w)
    dyno.set_lever_ramp(ramp)
    n_deg = int(math.ceil(duration_s * w / (math.pi / 180.0) / block_deg)) * block_deg
    outs = [dyno.advance(BlockWindow(k, k * block_deg, block_deg), np.zeros(block_deg), np.zeros(block_deg))
            for k in range(n_deg // block_deg)]
    cat = np.concatenate
    return BrakeTrace(cat([o.time_s for o in outs]), cat([o.brake_lever for o in outs]),
                      cat([o.brake_fill for o in outs]), cat([o.load_torque_nm for o in outs]),
                      cat([o.measured_torque_nm for o in outs]))


def load_build_cycles(params: DynoParams, speed_rpm: float, from_load_pct: float, to_load_pct: float,
                      ramp_time_s: float, fraction: float = 0.9) -> float:
    """Engine cycles (720 degCA at ``speed_rpm``) from the start of a lever ramp of ``ramp_time_s`` from the
    lever of ``from_load_pct`` to that of ``to_load_pct`` (% of full-load torque at ``speed_rpm``) until the
    absorbed torque has made ``fraction`` of its change (interpolated between degrees)."""
    w = speed_rpm / RPM_PER_RAD_S
    probe = Dyno(params, w)
    lev0 = probe.lever_for_load(from_load_pct / 100.0, w)
    lev1 = probe.lever_for_load(to_load_pct / 100.0, w)
    t0 = 0.01
    cycle_s = 4.0 * math.pi / w
    tr = held_speed_run(params, speed_rpm, lev0, LeverRamp(t0, ramp_time_s, lev1), t0 + 200 * cycle_s)
    tq0, tq1 = probe.load_coefficient(lev0) * w * w, probe.load_coefficient(lev1) * w * w
    level = tq0 + fraction * (tq1 - tq0)
    above = np.flatnonzero(tr.load_torque_nm >= level)
    if above.size == 0:
        return math.inf
    j = int(above[0])
    if j == 0:
        t = float(tr.time_s[0])
    else:
        a, b = tr.load_torque_nm[j - 1], tr.load_torque_nm[j]
        t = float(tr.time_s[j - 1] + (tr.time_s[j] - tr.time_s[j - 1]) * (level - a) / (b - a))
    return (t - t0) / cycle_s


__all__ = ["BrakeTrace", "held_speed_run", "load_build_cycles"]
