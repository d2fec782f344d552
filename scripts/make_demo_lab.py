"""Make tests/data/demo_lab.mf4: the small "lab measurement" that `make demo` compares its bag with.

Written with asammdf directly (an independent writer, not bench_labdata's), from `bench run
config/scenarios/load_ramp.yaml` (which computes bit for bit what the demo's graph computes), with known
distortions a real test bed would add:

* time raster at 200 Hz (n_eng [rpm], M_brake [N m], p_boost [kPa]); the lab clock 20 ms late; white
  noise of 2 rpm on the speed; the torque transducer (the bench's load-cell channel) 2 % high;
* angle raster at 1 degCA of cylinder 1's main-chamber pressure p_cyl1 [bar] over the last 3 cycles, crank
  angle 0 = firing TDC with the indicating system's TDC 0.5 degCA early (its angles read 0.5 high), white
  noise of 0.3 bar.

Usage: python scripts/make_demo_lab.py [RUN_DIR]  (runs bench run into a temporary folder without one).
The channel map is config/labdata/demo.yaml.
"""
from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "tests" / "data" / "demo_lab.mf4"
SHIFT_S, NOISE_RPM, GAIN, TDC_DEG, P_NOISE_BAR, RATE_HZ = 0.020, 2.0, 1.02, 0.5, 0.3, 200.0


def main(argv: list[str]) -> int:
    from asammdf import MDF, Signal

    from sim_core.records import cylinder_offset_deg

    if argv:
        run = Path(argv[0])
    else:
        run = Path(tempfile.mkdtemp()) / "run"
        subprocess.run([sys.executable, "-m", "bench", "run", str(ROOT / "config/scenarios/load_ramp.yaml"), "--out",
                        str(run)], check=True, cwd=ROOT)
    with np.load(run / "trace.npz") as z:
        tr = {k: z[k] for k in z.files}
    rng = np.random.default_rng(2005)
    t = np.arange(np.ceil(tr["time_s"][0] * RATE_HZ), np.floor(tr["time_s"][-1] * RATE_HZ) + 1) / RATE_HZ
    n = np.interp(t, tr["time_s"], tr["speed_rpm"]) + rng.normal(0.0, NOISE_RPM, len(t))
    q = GAIN * np.interp(t, tr["time_s"], tr["measured_torque_nm"])      # the bench's load-cell channel
    b = 100.0 * np.interp(t, tr["time_s"], tr["boost_bar"])
    rel = tr["theta_deg"] - cylinder_offset_deg(1)
    cycle = np.floor(rel / 720.0).astype(np.int64)
    full = [c for c in np.unique(cycle) if np.sum(cycle == c) == 720][-3:]
    sel = np.isin(cycle, full)
    crank = rel[sel] - 720.0 * cycle[sel] - 180.0 + TDC_DEG
    p = tr["p_main_bar_1"][sel] + rng.normal(0.0, P_NOISE_BAR, int(sel.sum()))
    lab_cycle = cycle[sel]          # the test bed's cycle counter runs with the bench's (map: cycle_offset 0)
    mdf = MDF(version="4.10")
    tl = t + SHIFT_S
    mdf.append([Signal(n, tl, name="n_eng", unit="rpm", comment="engine speed"),
                Signal(q, tl, name="M_brake", unit="N m", comment="brake torque"),
                Signal(b, tl, name="p_boost", unit="kPa", comment="boost pressure, absolute")],
               acq_name="test bed 200 Hz")
    ang = 720.0 * lab_cycle + crank
    meta = ("crank_angle", 2)
    mdf.append([Signal(lab_cycle.astype(np.int32), ang, name="cycle", unit="", master_metadata=meta),
                Signal(crank, ang, name="crank_deg", unit="deg", master_metadata=meta),
                Signal(p, ang, name="p_cyl1", unit="bar", comment="cylinder 1 indicated pressure",
                       master_metadata=meta)], acq_name="indicating 1 degCA")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    mdf.save(str(OUT), overwrite=True, compression=2)
    mdf.close()
    print(f"{OUT}: {OUT.stat().st_size} bytes")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
