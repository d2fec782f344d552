"""Measured channels of the simulated test-bed instrumentation, from the plant's block records.

A simulated sensor is ideal here (no noise, no lag: the channel is the physical quantity in the units a
test-bed engineer reads), except the brake torque: the trunnion load cell's reading, i.e. the absorbed torque
through the load-cell low-pass (``dyno.load_cell_bandwidth_hz``, first order; computed by the dyno, which owns
its state, as ``ShaftOutput.measured_torque_nm``). Crank-angle based, at 1 degCA: indicated pressure of every
cylinder and chamber, and every cylinder's intake and exhaust port pressure, as an indicating system records
them beside the cylinder pressure for a gas-exchange analysis. The model has no runners: a cylinder's ports
are at its manifolds' pressure, so the six intake (exhaust) port channels carry the same samples.
Time based (one sample per degree, stamped with the shaft time): speed, brake torque, rack, boost, T/C
speed, manifold and compressor temperatures, air and fuel flow.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim_core.units import RPM_PER_RAD_S


@dataclass(frozen=True)
class Channels:
    """A block of channels: names, units, the sample axis (crank angle or time) and values (n_ch x n)."""

    names: tuple
    units: tuple
    axis: np.ndarray
    values: np.ndarray


CHAMBER_NAMES = tuple(f"cyl{i}_{c}_p" for i in range(1, 7) for c in ("main", "pre"))
PORT_NAMES = tuple(f"cyl{i}_{port}_p" for i in range(1, 7) for port in ("intake", "exhaust"))
CRANK_NAMES = CHAMBER_NAMES + PORT_NAMES
TIME_NAMES = ("speed_rpm", "brake_torque_nm", "rack_mm", "boost_bar", "exhaust_manifold_bar", "tc_speed_rpm",
              "intake_manifold_t_k", "exhaust_manifold_t_k", "compressor_outlet_t_k", "air_flow_kg_s",
              "fuel_flow_kg_h")
TIME_UNITS = ("rpm", "N m", "mm", "bar", "bar", "rpm", "K", "K", "K", "kg/s", "kg/h")


def crank_channels(shaft, cylinders, air) -> Channels:
    """Indicated pressure [bar] of each cylinder's main chamber and prechamber, then each cylinder's intake and
    exhaust port pressure [bar] (its manifolds'), over a block."""
    values = np.empty((len(CRANK_NAMES), shaft.crank_angle_deg.shape[0]))
    for i, c in enumerate(cylinders):
        values[2 * i] = c.main_p_pa / 1e5
        values[2 * i + 1] = c.pre_p_pa / 1e5
    ports = len(CHAMBER_NAMES)
    values[ports::2] = air.intake_p_pa / 1e5
    values[ports + 1::2] = air.exhaust_p_pa / 1e5
    return Channels(CRANK_NAMES, ("bar",) * len(CRANK_NAMES), shaft.crank_angle_deg, values)


def time_channels(shaft, pump, air, cylinders, previous_time_s: float) -> Channels:
    """Time-based channels over a block; flows are per-degree means (the degree's duration from the shaft)."""
    t = shaft.time_s
    dt = np.diff(np.concatenate(([previous_time_s], t)))
    fuel = sum(c.fuel_injected_kg for c in cylinders)
    values = np.vstack([
        shaft.speed_rad_s * RPM_PER_RAD_S, _brake_torque(shaft), pump.rack_mm, air.intake_p_pa / 1e5,
        air.exhaust_p_pa / 1e5, air.tc_speed_rad_s * RPM_PER_RAD_S, air.intake_t_k, air.exhaust_t_k,
        air.compressor_outlet_t_k, air.compressor_mass_flow_kg_s, np.where(dt > 0, fuel / np.where(dt > 0, dt, 1) * 3600, 0.0),
    ])
    return Channels(TIME_NAMES, TIME_UNITS, t, values)


def _brake_torque(shaft) -> np.ndarray:
    """The load cell's reading (a record from before the load cell existed has none: its absorbed torque)."""
    m = getattr(shaft, "measured_torque_nm", None)
    return shaft.load_torque_nm if m is None else m
