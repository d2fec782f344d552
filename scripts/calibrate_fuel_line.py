"""Calibrate the injection line's helix (``fuel_line.effective_stroke_per_rack_mm`` and
``zero_delivery_rack_mm``) so that the stand-alone line delivers what the delivery map delivers.

Targets: the map (``fuel_pump`` section) at 1250 and 1500 rpm (the speeds where the map was fitted to
Table 1) at the full-load stop, 12 mm (where it was fitted: weight 3), and at 8 and 10 mm (weight 1; the map's
linearity in the rack is an assumption, below 8 mm the line's throttled port closure and spill add a
delivery the linear map has not); the line runs ``--cycles`` cycles at each point (pipe state carried) against a
constant prechamber pressure.  Prints the fitted values and the table of line / map deliveries at 1000, 1250
and 1500 rpm.  Usage: python scripts/calibrate_fuel_line.py [--write] (no file is changed without --write:
then prints the two YAML lines to paste).
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from scipy.optimize import least_squares  # noqa: E402

from sim_core.fuel_system.fuel_pump import FuelPump  # noqa: E402
from sim_core.fuel_system.line_params import FuelLine  # noqa: E402
from sim_core.run.engine_config import EngineConfig  # noqa: E402

RACKS = (4.0, 6.0, 8.0, 10.0, 12.0)
FIT = ((12.0, 3.0), (10.0, 1.0), (8.0, 1.0))     # rack, weight


def delivery(params, rack, rpm, cycles, pb):
    line = FuelLine(params)
    for _ in range(cycles):
        inj = line.cycle(rack, rpm, pb)
    return inj


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--cycles", type=int, default=4)
    ap.add_argument("--back-pressure-pa", type=float, default=6.0e6)
    args = ap.parse_args()
    cfg = EngineConfig.load()
    pump = FuelPump(cfg.fuel_pump, cfg.governor)
    base = cfg["fuel_line"]
    fit_speeds = (1250.0, 1500.0)

    def resid(x):
        p = dataclasses.replace(base, effective_stroke_per_rack_mm=float(x[0]), zero_delivery_rack_mm=float(x[1]))
        r = []
        for rpm in fit_speeds:
            for z, w in FIT:
                m_map = pump.delivery_kg(z, rpm)
                r.append(w * (delivery(p, z, rpm, args.cycles, args.back_pressure_pa).mass_kg / m_map - 1.0))
        return np.array(r)

    x0 = np.array([base.effective_stroke_per_rack_mm, base.zero_delivery_rack_mm])
    sol = least_squares(resid, x0, diff_step=0.02, xtol=1e-4)   # steps above the timing discreteness
    p = dataclasses.replace(base, effective_stroke_per_rack_mm=float(sol.x[0]), zero_delivery_rack_mm=float(sol.x[1]))
    print(f"effective_stroke_per_rack_mm: {sol.x[0]:.5f}\nzero_delivery_rack_mm: {sol.x[1]:.4f}")
    print("rpm   rack  line_mg  map_mg  dev_%  start_deg  dur_deg  mean_dp_bar  peak_bar")
    for rpm in (1000.0, 1250.0, 1500.0):
        for z in RACKS:
            inj = delivery(p, z, rpm, args.cycles, args.back_pressure_pa)
            m_map = pump.delivery_kg(z, rpm)
            print(f"{rpm:5.0f} {z:5.1f} {inj.mass_kg * 1e6:8.2f} {m_map * 1e6:7.2f} {100 * (inj.mass_kg / m_map - 1):6.2f}"
                  f" {inj.start_deg:9.2f} {inj.duration_deg:8.2f} {inj.mean_dp_pa * 1e-5:11.1f}"
                  f" {inj.peak_pressure_pa * 1e-5:9.1f}")


if __name__ == "__main__":
    main()
