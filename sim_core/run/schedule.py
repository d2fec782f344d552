"""One block of the Jacobi schedule per component (docs/components.md), shared by ``sim_core.run.plant`` and
the ROS nodes so both transports run literally the same code.

Each function advances one component over block ``window`` from the block k-1 outputs of its partners
(the initial outputs may hold a single row: they are broadcast over the block).
"""
from __future__ import annotations

import numpy as np

from sim_core.records import N_CYLINDERS, BlockWindow


def commands_by_cylinder(pump_out) -> list[list]:
    """The pump's injection commands of a block, per cylinder (index i -> cylinder i + 1)."""
    out = [[] for _ in range(N_CYLINDERS)]
    for cmd in pump_out.commands:
        out[cmd.cylinder - 1].append(cmd)
    return out


def step_cylinder(cylinder, window: BlockWindow, speed_rad_s, air, commands):
    """Cylinder i <- shaft speed[-1], intake and exhaust manifold (p, T, Y)[-1] and p[-2] (the pressure a
    degree before, if the block has one), its injection commands."""
    def manifold(p, t, y):
        return (float(p[-1]), float(t[-1]), y[-1], float(p[-2]) if len(p) > 1 else None)

    intake = manifold(air.intake_p_pa, air.intake_t_k, air.intake_y)
    exhaust = manifold(air.exhaust_p_pa, air.exhaust_t_k, air.exhaust_y)
    return cylinder.advance(window, float(speed_rad_s[-1]), intake, exhaust, commands)


def step_pump(pump, window: BlockWindow, speed_rad_s):
    """Pump + governor <- all K shaft speed samples."""
    K = window.n_deg
    spd = speed_rad_s if speed_rad_s.shape[0] == K else np.full(K, float(speed_rad_s[-1]))
    return pump.advance(window, spd)


def step_dyno(dyno, window: BlockWindow, cylinders):
    """Brake + shaft <- the sums over cylinders of gas + inertia torque and of friction torque."""
    K = window.n_deg
    te = cylinders[0].gas_torque_nm + cylinders[0].inertia_torque_nm
    tf = cylinders[0].friction_torque_nm
    for o in cylinders[1:]:
        te = te + o.gas_torque_nm + o.inertia_torque_nm
        tf = tf + o.friction_torque_nm
    if te.shape[0] != K:
        te = np.full(K, te[-1])
        tf = np.full(K, tf[-1])
    return dyno.advance(window, te, tf)


def step_airpath(airpath, window: BlockWindow, cylinders, shaft):
    """Air path <- every cylinder's valve flow increments and the shaft times of block k-1."""
    return airpath.advance(window, cylinders, shaft)
