"""Read a recorded bench bag back (with rosbags, independent of our writer) and print what an engineer
looks at after a test: the cycle-by-cycle summary (/daq/cycle), the second-law table (/analyser/cycle) and the
plant-wide availability balance of the last engine cycle (/analyser/plant_cycle).
"""
from __future__ import annotations

import math
import sys
from collections import defaultdict
from pathlib import Path

from bench_bag.typestore import typestore
from bench_wire import topics

CYCLE_COLUMNS = (("cycle", "cycle", "{:5d}"), ("speed_rpm", "rpm", "{:7.1f}"), ("torque_nm", "N m", "{:7.1f}"),
                 ("power_kw", "kW", "{:6.1f}"), ("bmep_bar", "bmep", "{:5.2f}"), ("imep_bar", "imep", "{:5.2f}"),
                 ("bsfc_g_per_kwh", "bsfc", "{:6.1f}"), ("boost_bar", "boost", "{:5.3f}"),
                 ("tc_speed_rpm", "T/C rpm", "{:7.0f}"), ("rack_mm", "rack", "{:6.3f}"),
                 ("load_pct", "load%", "{:5.1f}"))
SECOND_LAW = ("work_pct", "heat_loss_pct", "irreversibility_pct", "main_irreversibility_share_pct",
              "prechamber_heat_loss_share_pct", "throat_flow_availability_pct", "exhaust_pct",
              "cycle_closure_pct", "entropy_route_mismatch_pct")

PLANT = ("brake_work_pct", "friction_pct", "heat_loss_pct", "exhaust_manifold_heat_loss_pct", "aftercooler_heat_pct",
         "exhaust_to_ambient_pct", "exhaust_fuel_chemical_pct", "plant_irreversibility_pct",
         "cylinder_irreversibility_pct", "intake_manifold_irreversibility_pct", "exhaust_manifold_irreversibility_pct",
         "compressor_irreversibility_pct", "aftercooler_irreversibility_pct", "turbine_irreversibility_pct",
         "turbocharger_friction_pct", "stored_change_pct", "closure_pct")


def read_topics(bag: Path, wanted: list[str]) -> dict[str, list]:
    """Deserialized messages of ``wanted`` topics, in log-time order."""
    from rosbags.highlevel import AnyReader

    out = defaultdict(list)
    with AnyReader([Path(bag)], default_typestore=typestore()) as reader:
        conns = [c for c in reader.connections if c.topic in wanted]
        for conn, _, raw in reader.messages(connections=conns):
            out[conn.topic].append(reader.deserialize(raw, conn.msgtype))
    return out


def print_report(bag: Path, file=sys.stdout) -> dict:
    data = read_topics(bag, [topics.DAQ_CYCLE, topics.ANALYSER_CYCLE, topics.ANALYSER_PLANT_CYCLE])
    cycles = data.get(topics.DAQ_CYCLE, [])
    print(f"\nCycle-by-cycle summary ({len(cycles)} engine cycles, from {topics.DAQ_CYCLE} in {bag})", file=file)
    print("  ".join(f"{h:>7s}" for _, h, _ in CYCLE_COLUMNS), file=file)
    for c in cycles:
        print("  ".join(fmt.format(getattr(c, key)).rjust(7) for key, _, fmt in CYCLE_COLUMNS), file=file)
    results = data.get(topics.ANALYSER_CYCLE, [])
    last = {}
    for r in results:
        last[r.cylinder] = r
    print(f"\nSecond-law table (last complete cycle of each cylinder, % of injected fuel availability;"
          f" from {topics.ANALYSER_CYCLE})", file=file)
    print(f"{'':34s}" + "".join(f"  cyl {i}" for i in sorted(last)) + "    mean", file=file)
    table = {}
    for key in SECOND_LAW:
        vals = [getattr(last[i], key) for i in sorted(last)]
        mean = sum(vals) / len(vals) if vals else math.nan
        table[key] = mean
        print(f"{key:34s}" + "".join(f"{v:7.2f}" for v in vals) + f"{mean:8.2f}", file=file)
    plant = None
    if data.get(topics.ANALYSER_PLANT_CYCLE):
        from sim_core.second_law.plant_balance import balance_from_terms

        m = data[topics.ANALYSER_PLANT_CYCLE][-1]
        plant = balance_from_terms(m.start_deg, m.end_deg, dict(zip(m.names, m.values_j)))
        print(f"\nPlant-wide availability balance, engine cycle {m.start_deg:.0f}-{m.end_deg:.0f} deg "
              f"(% of injected fuel availability; from {topics.ANALYSER_PLANT_CYCLE})", file=file)
        for key in PLANT:
            print(f"{key:40s}{plant[key]:9.3f}", file=file)
    rows = [{"cycle": c.cycle, **{key: getattr(c, key) for key, _, _ in CYCLE_COLUMNS[1:]},
             "fuel_mg": list(c.fuel_mg), "pmax_main_bar": list(c.pmax_main_bar)} for c in cycles]
    return {"cycles": len(cycles), "second_law": table, "plant_second_law": plant, "rows": rows}
