"""One cylinder against FIXED manifold states, constant speed and a fixed injection, for N cycles.

For calibration and tests: the same Cylinder.advance as in the plant, with blocks of ``block_deg`` degrees,
starting at cylinder 1's φ = 0 and issuing one InjectionCommand per cycle (mass, timing, duration, Δp).
"""
from __future__ import annotations

import math

import numpy as np

from sim_core.cylinder.cylinder import AIR_Y, Cylinder, CylinderParams
from sim_core.records import BlockWindow, CylinderOutput, InjectionCommand


def concat_outputs(outs: list[CylinderOutput]) -> CylinderOutput:
    """Concatenate block records of one cylinder along the sample axis."""
    first = outs[0]
    kw = {name: np.concatenate([getattr(o, name) for o in outs]) for name in first.arrays()}
    return CylinderOutput(cylinder=first.cylinder, **kw)


def run_fixed(params: CylinderParams | None = None, n_cycles: int = 3, speed_rpm: float = 1180.0,
              intake=(1.45e5, 320.0, None), exhaust=(1.35e5, 750.0, None), fuel_mass_kg: float = 0.0,
              start_deg: float = 157.0, duration_deg: float = 20.0, mean_dp_pa: float = 2.0e7,
              block_deg: int = 60, cylinder: int = 1) -> tuple[CylinderOutput, Cylinder]:
    """Run ``n_cycles`` cycles (720·n degrees from cylinder's φ = 0) and return (record, cylinder object).

    ``intake``/``exhaust`` are (p [Pa], T [K], y [4] or None = air).  Cylinder 1 is used by default so that
    θ = φ and cycle c covers θ ∈ [720 (c−1), 720 c).
    """
    params = params or CylinderParams.load()
    cyl = Cylinder(params, cylinder)
    if cyl.offset != 0:
        raise ValueError("run_fixed uses a cylinder with zero firing offset (cylinder 1)")
    omega = speed_rpm * math.pi / 30.0
    yi = AIR_Y if intake[2] is None else np.asarray(intake[2], dtype=float)
    ye = AIR_Y if exhaust[2] is None else np.asarray(exhaust[2], dtype=float)
    man_i = (float(intake[0]), float(intake[1]), yi)
    man_e = (float(exhaust[0]), float(exhaust[1]), ye)
    total = 720 * int(n_cycles)
    outs = []
    theta = 0
    k = 0
    while theta < total:
        n = min(block_deg, total - theta)
        cmds = []
        cyc = theta // 720 + 1
        if fuel_mass_kg > 0.0:
            cmds = [InjectionCommand(cylinder, cyc, start_deg, duration_deg, fuel_mass_kg, mean_dp_pa, 0.0,
                                     speed_rpm)]
        outs.append(cyl.advance(BlockWindow(k, theta, n), omega, man_i, man_e, cmds))
        theta += n
        k += 1
    return concat_outputs(outs), cyl
