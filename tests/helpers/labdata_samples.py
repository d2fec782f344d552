"""Lab files for the lab-data tests, written by independent writers (the csv module, asammdf, rosbags)
from a bench run, with known distortions (tests only; bench_labdata's own writers are not used here)."""
from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
TIME_CHANNELS = {"speed_rpm": ("n_eng", "rpm"), "brake_torque_nm": ("M_brake", "N m"),
                 "boost_bar": ("p_boost", "bar")}


def bench_run(out: Path, *sets: str) -> Path:
    """``bench run`` of the load ramp (a short transient) into ``out``: 30 cycles, so that the load, which
    builds with the brake's water fill over ~20 cycles, is nearly settled at the end (boost past 1.07 bar)."""
    cmd = [sys.executable, "-m", "bench", "run", str(ROOT / "config/scenarios/load_ramp.yaml"),
           "--set", "transient_cycles=30", "--set", "record_cycles=3", *(a for s in sets for a in ("--set", s)),
           "--out", str(out)]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return out


def run_trace(run_dir: Path) -> dict[str, np.ndarray]:
    with np.load(run_dir / "trace.npz") as z:
        return {k: z[k] for k in z.files}


def uniform(t: np.ndarray, v: np.ndarray, rate_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """Resample on a uniform grid, as a lab DAQ samples."""
    grid = np.arange(np.ceil(t[0] * rate_hz), np.floor(t[-1] * rate_hz) + 1) / rate_hz
    return grid, np.interp(grid, t, v)


def cylinder_cycles(theta_deg: np.ndarray, p_bar: np.ndarray, cylinder: int):
    """(cycle, crank angle aTDC of firing in [-180, 540), p) of complete cylinder cycles."""
    from sim_core.records import cylinder_offset_deg

    rel = theta_deg - cylinder_offset_deg(cylinder)
    cycle = np.floor(rel / 720.0).astype(int)
    phi = rel - 720.0 * cycle
    keep = np.isin(cycle, [c for c in np.unique(cycle) if np.sum(cycle == c) == 720])
    return cycle[keep], phi[keep] - 180.0, p_bar[keep]


def plant_cycles(steady_dir, cylinder):
    """Plant truth per cylinder cycle: MFB50 [deg aTDC] from the burned fuel per degree, imep, fuel burned."""
    from sim_core.records import cylinder_offset_deg

    with np.load(steady_dir / "results.npz") as z:
        phi, cyc = z[f"cyl{cylinder}.crank_angle_deg"], z[f"cyl{cylinder}.cycle"]
        fb = z[f"cyl{cylinder}.main_fuel_burned_kg"] + z[f"cyl{cylinder}.pre_fuel_burned_kg"]
        lab_cycle = np.floor((z["shaft.crank_angle_deg"] - cylinder_offset_deg(cylinder)) / 720.0).astype(int)
    with (steady_dir / "cylinder_cycles.csv").open() as fh:
        rows = {int(r["cycle"]): r for r in csv.DictReader(fh) if int(r["cylinder"]) == cylinder}
    out = {}
    for c in np.unique(cyc):
        sel = cyc == c
        if sel.sum() < 720:
            continue
        order = np.argsort(np.mod(phi[sel], 720.0))
        cum = np.cumsum(fb[sel][order])
        mfb50 = np.interp(0.5 * cum[-1], cum, np.mod(phi[sel], 720.0)[order]) - 180.0
        assert len(set(lab_cycle[sel])) == 1                 # the lab file's cycle number of this plant cycle
        out[int(lab_cycle[sel][0])] = {"plant_cycle": int(c), "mfb50_deg": mfb50, "imep_bar": float(rows[int(c)]["imep_bar"]),
                       "burned_fuel_mg": float(rows[int(c)]["fuel_burned_mg"])}
    return out


def write_time_csv(path: Path, t: np.ndarray, cols: dict[str, tuple[str, np.ndarray]]) -> Path:
    """cols: name -> (unit, values)."""
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time_s"] + [f"{n}[{u}]" if u else n for n, (u, _) in cols.items()])
        for k in range(len(t)):
            w.writerow([f"{t[k]:.9f}"] + [f"{v[k]:.9g}" for _, v in cols.values()])
    return path


def write_crank_csv(path: Path, cycle, crank, cols: dict[str, tuple[str, np.ndarray]]) -> Path:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["cycle", "crank_deg"] + [f"{n}[{u}]" if u else n for n, (u, _) in cols.items()])
        for k in range(len(crank)):
            w.writerow([int(cycle[k]), f"{crank[k]:.6f}"] + [f"{v[k]:.9g}" for _, v in cols.values()])
    return path


def write_mdf(path: Path, time_group=None, angle_group=None) -> Path:
    """time_group: (t, {name: (unit, values)}); angle_group: (cycle, crank, {name: (unit, values)}): an angle
    master (720 cycle + crank) with a cycle channel, as an indicating system writes it."""
    from asammdf import MDF, Signal

    mdf = MDF(version="4.10")
    if time_group:
        t, cols = time_group
        mdf.append([Signal(np.asarray(v, float), t, name=n, unit=u, comment=f"lab {n}") for n, (u, v) in cols.items()],
                   acq_name="time raster")
    if angle_group:
        cycle, crank, cols = angle_group
        ang = 720.0 * cycle + crank
        meta = ("crank_angle", 2)
        sigs = [Signal(np.asarray(cycle, np.int32), ang, name="cycle", unit="", master_metadata=meta)]
        sigs += [Signal(np.asarray(v, float), ang, name=n, unit=u, master_metadata=meta) for n, (u, v) in cols.items()]
        mdf.append(sigs, acq_name="angle raster")
    mdf.save(str(path), overwrite=True)
    mdf.close()
    return path


def write_bag(path: Path, t: np.ndarray, cols: dict[str, tuple[str, np.ndarray]], float_topic=None) -> Path:
    """A rosbag2 MCAP written by rosbags: /daq/time blocks of 50 samples (bench_msgs/DaqTimeChannels, float32 values), and
    optionally ``float_topic`` = (topic, t, values) as std_msgs/msg/Float64 (a standard message)."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    from bench_bag.typestore import typestore

    store = typestore()
    Daq = store.types["bench_msgs/msg/DaqTimeChannels"]
    Time = store.types["builtin_interfaces/msg/Time"]
    names = list(cols)
    with Writer(path, version=8, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection("/daq/time", Daq.__msgtype__, typestore=store)
        for s in range(0, len(t), 50):
            sl = slice(s, s + 50)
            ts = t[sl]
            msg = Daq(stamp=Time(sec=int(ts[-1]), nanosec=int(round((ts[-1] % 1) * 1e9))), driver="lab",
                      names=names, units=[cols[n][0] for n in names], time_s=np.asarray(ts, float),
                      values=np.concatenate([np.asarray(cols[n][1][sl], np.float32) for n in names]))
            w.write(conn, int(round(ts[-1] * 1e9)), store.serialize_cdr(msg, Daq.__msgtype__))
        if float_topic:
            topic, ft, fv = float_topic
            F = store.types["std_msgs/msg/Float64"]
            c2 = w.add_connection(topic, F.__msgtype__, typestore=store)
            for k in range(len(ft)):
                w.write(c2, int(round(ft[k] * 1e9)), store.serialize_cdr(F(data=float(fv[k])), F.__msgtype__))
    return path


def write_block_bag(path: Path, trace: dict[str, np.ndarray], block_deg: int = 10) -> Path:
    """A rosbag2 MCAP written by rosbags with bench block messages from a run's trace: /shaft/state
    (ShaftState, blocks of ``block_deg`` degrees with their BlockHeader), /daq/crank (the cylinder-1 and -2
    main-chamber pressures) and /lab/value (std_msgs/msg/Float64, one per block)."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    from bench_bag.typestore import typestore

    store = typestore()
    T = store.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["bench_msgs/msg/BlockHeader"]
    theta, t = trace["theta_deg"], trace["time_s"]
    with Writer(path, version=8, storage_plugin=StoragePlugin.MCAP) as w:
        cs = w.add_connection("/shaft/state", "bench_msgs/msg/ShaftState", typestore=store)
        cc = w.add_connection("/daq/crank", "bench_msgs/msg/DaqCrankChannels", typestore=store)
        cf = w.add_connection("/lab/value", "std_msgs/msg/Float64", typestore=store)
        for b, s in enumerate(range(0, len(theta) - block_deg + 1, block_deg)):
            sl = slice(s, s + block_deg)
            stamp = Time(sec=int(t[s]), nanosec=int(round((t[s] % 1) * 1e9)) % 1_000_000_000)
            head = Header(stamp=stamp, block_index=b + 1, start_deg=int(theta[s]) - 1, n_deg=block_deg)
            ns = int(round(t[s] * 1e9))
            shaft = T["bench_msgs/msg/ShaftState"](
                header=head, crank_angle_deg=theta[sl].copy(), time_s=t[sl].copy(),
                speed_rad_s=trace["speed_rpm"][sl] * np.pi / 30.0, engine_torque_nm=trace["engine_torque_nm"][sl].copy(),
                friction_torque_nm=trace["friction_torque_nm"][sl].copy())
            w.write(cs, ns, store.serialize_cdr(shaft, "bench_msgs/msg/ShaftState"))
            crank = T["bench_msgs/msg/DaqCrankChannels"](
                header=head, driver="lab", names=["cyl1_main_p", "cyl2_main_p"], units=["bar", "bar"],
                crank_angle_deg=theta[sl].copy(),
                values=np.concatenate([trace["p_main_bar_1"][sl], trace["p_main_bar_2"][sl]]).astype(np.float32))
            w.write(cc, ns, store.serialize_cdr(crank, "bench_msgs/msg/DaqCrankChannels"))
            w.write(cf, ns, store.serialize_cdr(T["std_msgs/msg/Float64"](data=float(trace["rack_mm"][s])),
                                                "std_msgs/msg/Float64"))
    return path


def write_daq_bag(path: Path, steady_dir: Path, cylinders=(1, 4), block_deg: int = 10, ports: bool = False) -> Path:
    """A lab bag as the DAQ node records one, written by rosbags from a steady run's results: /daq/crank
    (the main-chamber pressure of ``cylinders`` [bar] on the engine angle, with ``ports`` their intake and
    exhaust port pressures as well, ``block_deg`` per message, with its BlockHeader) and /daq/time (speed_rpm,
    air_flow_kg_s, exhaust_manifold_t_k, intake_manifold_t_k, the samples of each block)."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    from bench_bag.typestore import typestore

    store = typestore()
    T = store.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["bench_msgs/msg/BlockHeader"]
    names = [f"cyl{i}_main_p" for i in cylinders]
    with np.load(steady_dir / "results.npz") as z:
        theta, t = z["shaft.crank_angle_deg"], z["shaft.time_s"]
        p = [z[f"cyl{i}.main_p_pa"] / 1e5 for i in cylinders]
        if ports:
            names += [f"cyl{i}_{k}_p" for i in cylinders for k in ("intake", "exhaust")]
            p += [z[f"air.{k}_p_pa"] / 1e5 for _i in cylinders for k in ("intake", "exhaust")]
        p = np.vstack(p)
        cond = np.vstack([z["shaft.speed_rad_s"] * 30 / np.pi, z["air.compressor_mass_flow_kg_s"], z["air.exhaust_t_k"],
                          z["air.intake_t_k"]])
    with Writer(path, version=8, storage_plugin=StoragePlugin.MCAP) as w:
        cc = w.add_connection("/daq/crank", "bench_msgs/msg/DaqCrankChannels", typestore=store)
        ct = w.add_connection("/daq/time", "bench_msgs/msg/DaqTimeChannels", typestore=store)
        for b, s in enumerate(range(0, len(theta) - block_deg + 1, block_deg)):
            sl = slice(s, s + block_deg)
            end = t[s + block_deg - 1]
            stamp = Time(sec=int(end), nanosec=int(round((end % 1) * 1e9)) % 1_000_000_000)
            head = Header(stamp=stamp, block_index=b + 1, start_deg=int(round(theta[s])) - 1, n_deg=block_deg)
            ns = int(round(end * 1e9))
            crank = T["bench_msgs/msg/DaqCrankChannels"](
                header=head, driver="lab", names=names, units=["bar"] * len(names), crank_angle_deg=theta[sl].copy(),
                values=p[:, sl].reshape(-1).astype(np.float32))
            w.write(cc, ns, store.serialize_cdr(crank, "bench_msgs/msg/DaqCrankChannels"))
            tm = T["bench_msgs/msg/DaqTimeChannels"](
                stamp=stamp, driver="lab", names=["speed_rpm", "air_flow_kg_s", "exhaust_manifold_t_k",
                                                  "intake_manifold_t_k"],
                units=["rpm", "kg/s", "K", "K"], time_s=t[sl].copy(), values=cond[:, sl].reshape(-1).astype(np.float32))
            w.write(ct, ns + 1, store.serialize_cdr(tm, "bench_msgs/msg/DaqTimeChannels"))
    return path


def daq_bag_map(path: Path, cylinders=(1, 4), ports: bool = False) -> Path:
    """The channel map of ``write_daq_bag``'s bag for ``bench analyse-pressure`` (bench names, cylinder angle)."""
    import yaml

    m = {"channels": {"speed_rpm": {"bench": "speed_rpm"}, "air_flow_kg_s": {"bench": "air_flow_kg_s"},
                      "exhaust_manifold_t_k": {"bench": "exhaust_manifold_t_k"},
                      "intake_manifold_t_k": {"bench": "intake_manifold_t_k"},
                      **{f"cyl{i}_main_p": {"cylinder": i, "chamber": "main"} for i in cylinders},
                      **{f"cyl{i}_{k}_p": {"bench": f"cyl{i}_{k}_p"} for i in cylinders for k in ("intake", "exhaust")
                         if ports}},
         "crank": {"tdc_deg": 180.0, "tdc_fit": False}}
    path.write_text(yaml.safe_dump(m))
    return path


def feed_daq_bag(stream, bag: Path) -> list[dict]:
    """Every /daq message of ``bag`` in log-time order into a bench_labdata PressureStream; all its results."""
    from rosbags.highlevel import AnyReader

    from bench_bag.typestore import typestore

    rows = []
    with AnyReader([bag], default_typestore=typestore()) as reader:
        for conn, _t, raw in reader.messages():
            m = reader.deserialize(raw, conn.msgtype)
            values = np.asarray(m.values, dtype=float).reshape(len(m.names), -1)
            if conn.topic == "/daq/crank":
                st = m.header.stamp
                rows += stream.feed_crank(m.names, m.units, m.crank_angle_deg, values, st.sec + 1e-9 * st.nanosec)
            elif conn.topic == "/daq/time":
                rows += stream.feed_time(m.names, m.units, m.time_s, values)
    return rows + stream.finish()
