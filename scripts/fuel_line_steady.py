"""Full-load steady states with the injection line (fuel_pump.model: moc) at 1000 / 1250 / 1500 rpm.

Prints per speed: brake torque and power (Table 1: 1520 ± 45 N m at 1250 rpm, 236 ± 7 kW at 1500 rpm),
fuel per cylinder and cycle, and cylinder 1's last injection: dynamic timing (needle opening), its lag to the
static timing (port closure, fuel_pump.static_timing_deg) with the pipe delay L/a in crank degrees, how far
the dynamic start of delivery (first flow past the delivery valve) leads the static timing, the needle
opening after the start of delivery, the duration, the mean nozzle Δp and the peak nozzle pressure.
Usage: python scripts/fuel_line_steady.py [model]
"""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from sim_core.fuel_system import fuel_properties as fp  # noqa: E402
from sim_core.run.scenario_config import load_scenario  # noqa: E402
from sim_core.run.scenarios import run_scenario  # noqa: E402

STEADY = Path(__file__).resolve().parent.parent / "config/scenarios/steady.yaml"


def main() -> None:
    model = sys.argv[1] if len(sys.argv) > 1 else "moc"
    print("rpm  conv torque_Nm power_kW fuel_mg  start_deg lag_deg pipe_delay_deg delivery_lead_deg"
          " soi_after_delivery_deg dur_deg mean_dp_bar peak_bar")
    for rpm in (1000, 1250, 1500):
        r = run_scenario(load_scenario(STEADY, [f"speed_rpm={rpm}", "load_pct=100", f"fuel_pump.model={model}"]))
        s = r.last
        line = r.loaded.engine["fuel_line"]
        static = r.loaded.engine.fuel_pump.static_timing_deg
        a = fp.sound_speed(line.fuel_vector(), 3.0e7)
        delay = 6.0 * rpm * line.pipe_length_m / a
        log = r.plant.c.cylinders[0].injection_log
        inj = log[-1] if log else None
        if inj:
            print(f"{rpm:4d} {int(r.converged):4d} {s['torque_nm']:9.1f} {s['power_kw']:8.1f} {s['fuel_mg_per_cyl']:7.2f}"
                  f" {inj['start_deg']:10.2f} {inj['start_deg'] - static:7.2f} {delay:14.2f}"
                  f" {static - inj['delivery_start_deg']:17.2f} {inj['start_deg'] - inj['delivery_start_deg']:22.2f}"
                  f" {inj['duration_deg']:7.2f} {inj['mean_dp_pa'] * 1e-5:11.1f} {inj['peak_pressure_pa'] * 1e-5:8.1f}")
        else:
            print(f"{rpm:4d} {int(r.converged):4d} {s['torque_nm']:9.1f} {s['power_kw']:8.1f} {s['fuel_mg_per_cyl']:7.2f}")


if __name__ == "__main__":
    main()
