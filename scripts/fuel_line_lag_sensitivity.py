"""How the injection line's timing lag depends on its assumed figures (fuel_pump.model: moc; docs/validation.md,
"Injection line").

Runs the stand-alone line (sim_core.fuel_system.line_params.FuelLine) at the full-load stop against a constant
back pressure, at 1000 / 1250 / 1500 rpm, once with config/engine.yaml's fuel_line section and once per
variant, each variant one or more ``fuel_line`` keys changed (the helix is not refitted, so the fuel moves
too). Prints per speed the lag of the needle opening to the static timing (port closure), the pipe delay
L/a, the lead of the dynamic start of delivery (first flow past the delivery valve) over the static timing,
the needle opening after that start, and the fuel per stroke.

Usage: python scripts/fuel_line_lag_sensitivity.py [--back-pressure-bar P] [--cycles N] [VARIANT ...]
a VARIANT is key=value[,key=value...], e.g. valve_preload_n=45 or port_diameter_m=0.0045,port_count=2;
without variants, the assumed figures of docs/validation.md's table.
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from sim_core.fuel_system import fuel_properties as fp  # noqa: E402
from sim_core.fuel_system.line_params import FuelLine, FuelLineParams  # noqa: E402
from sim_core.run.engine_config import EngineConfig  # noqa: E402

DEFAULT_VARIANTS = (
    "valve_preload_n=45", "valve_preload_n=90",
    "port_diameter_m=0.003", "port_diameter_m=0.0045", "port_diameter_m=0.006",
    "chamber_dead_volume_m3=2e-6", "pipe_length_m=0.8", "opening_pressure_pa=2e7",
)
SPEEDS_RPM = (1000.0, 1250.0, 1500.0)


def variant(base: FuelLineParams, spec: str) -> FuelLineParams:
    """``base`` with the ``key=value`` pairs of ``spec`` (comma-separated); unknown keys raise ValueError."""
    names = {f.name: f.type for f in dataclasses.fields(base)}
    changes = {}
    for item in filter(None, spec.split(",")):
        key, _, value = item.partition("=")
        if key not in names:
            raise ValueError(f"fuel_line.{key}: no such key (variant {spec!r})")
        changes[key] = int(value) if key == "port_count" else float(value)
    return dataclasses.replace(base, **changes)


def timing_row(params: FuelLineParams, rack_mm: float, rpm: float, back_pa: float, static_deg: float,
               cycles: int) -> dict[str, float]:
    line = FuelLine(params)
    for _ in range(cycles):
        inj = line.cycle(rack_mm, rpm, back_pa)
    a = fp.sound_speed(params.fuel_vector(), 3.0e7)
    return {"lag": inj.start_deg - static_deg, "delay": 6.0 * rpm * params.pipe_length_m / a,
            "lead": static_deg - inj.delivery_start_deg, "after": inj.start_deg - inj.delivery_start_deg,
            "mg": inj.mass_kg * 1e6}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--back-pressure-bar", type=float, default=60.0)
    ap.add_argument("--cycles", type=int, default=6, help="injections run, the last one reported")
    ap.add_argument("variants", nargs="*")
    args = ap.parse_args()
    cfg = EngineConfig.load()
    base = cfg["fuel_line"]
    rack, static = cfg.governor.full_load_stop_mm, cfg.fuel_pump.static_timing_deg
    print(f"stand-alone line, rack {rack:g} mm, back pressure {args.back_pressure_bar:g} bar; per speed "
          f"{'/'.join(f'{s:.0f}' for s in SPEEDS_RPM)} rpm: lag to static | pipe delay | delivery lead | "
          "needle after delivery start [degCA] | fuel [mg]")
    for spec in ["", *(args.variants or DEFAULT_VARIANTS)]:
        rows = [timing_row(variant(base, spec), rack, rpm, args.back_pressure_bar * 1e5, static, args.cycles)
                for rpm in SPEEDS_RPM]
        cells = ["/".join(f"{r[k]:.2f}" for r in rows) for k in ("lag", "delay", "lead", "after")]
        mg = "/".join(f"{r['mg']:.1f}" for r in rows)
        print(f"{spec or 'config/engine.yaml':32s} | " + " | ".join(cells) + f" | {mg}")


if __name__ == "__main__":
    main()
