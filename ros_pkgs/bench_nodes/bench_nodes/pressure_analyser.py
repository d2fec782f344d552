"""Node ``pressure_analyser``: the analyser's measured-pressure mode. The pressure analysis of
``bench analyse-pressure`` (bench_labdata.pressure_stream, bench_labdata.heat_release) on the DAQ stream:
/daq/crank (cylinder pressures on the engine angle) and /daq/time (speed, air flow, exhaust temperature for
the conditions), live or from a replayed lab bag (``bench replay BAG --analyse-pressure``).

Publishes one PressureCycle per analysed cylinder cycle on /analyser/pressure, and with ``out_dir`` writes
``pressure_analysis.json`` there at exit (the layout of ``bench analyse-pressure``'s, per channel).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from bench_msgs.msg import DaqCrankChannels, DaqTimeChannels, PressureCycle

from bench_labdata.channel_map import load_map
from bench_labdata.pressure_stream import PressureStream
from bench_nodes import parameters
from bench_nodes.observer import ObserverNode, run_observer
from bench_wire import convert, topics
from bench_wire.cdr import decode_message
from sim_core.run.engine_config import DEFAULT_ENGINE_FILE

FIELDS = tuple(f for f, kind in PressureCycle.get_fields_and_field_types().items() if kind == "double")   # the rows' figures


def _optional(value: float) -> float | None:
    return None if math.isnan(value) else float(value)


class PressureAnalyserNode(ObserverNode):
    """Per-cycle heat release, MFB, imep and second-law terms of the measured pressure on /daq/crank."""

    def __init__(self, **kwargs) -> None:
        super().__init__("pressure_analyser", **kwargs)
        nan = float("nan")
        p = {name: parameters.declare(self, name, default, text, read_only=True) for name, default, text in (
            ("speed_rpm", nan, "engine speed [rpm]; nan: the mean of speed_rpm on /daq/time so far"),
            ("trapped_mass_mg", nan, "trapped mass per cylinder [mg]; nan: from the mean air flow and exhaust "
             "manifold temperature on /daq/time"),
            ("filter_deg", 0, "Savitzky-Golay window of the pressure [samples]; 0: none"),
            ("peg_bar", nan, "peg the pressure to this value at IVC [bar]; nan: absolute as measured"),
            ("engine_file", str(DEFAULT_ENGINE_FILE), "engine configuration (geometry, heat transfer)"),
            ("map", "", "channel map renaming lab channels to bench names, with unit, gain and offset; '': the "
             "stream carries bench names"),
            ("out_dir", "", "directory for pressure_analysis.json at exit; '': none"))}
        self.stream = PressureStream(_optional(p["speed_rpm"]), _optional(p["trapped_mass_mg"]), p["filter_deg"],
                                     _optional(p["peg_bar"]), p["engine_file"], load_map(p["map"]) if p["map"] else None)
        self.out_dir = p["out_dir"]
        self.results: list[dict] = []
        self.pub = self.gated_publisher(PressureCycle, topics.ANALYSER_PRESSURE)
        self.subscribe_raw(DaqCrankChannels, topics.DAQ_CRANK, self.on_crank)
        self.subscribe_raw(DaqTimeChannels, topics.DAQ_TIME, self.on_time)

    def on_time(self, raw: bytes) -> None:
        m = decode_message(raw, DaqTimeChannels)
        time_s = np.asarray(m["time_s"], dtype=float)
        self._publish(self.stream.feed_time(m["names"], m["units"], time_s,
                                            np.asarray(m["values"]).reshape(len(m["names"]), len(time_s))))

    def on_crank(self, raw: bytes) -> None:
        m = decode_message(raw, DaqCrankChannels)
        axis = np.asarray(m["crank_angle_deg"], dtype=float)
        self._publish(self.stream.feed_crank(m["names"], m["units"], axis,
                                             np.asarray(m["values"]).reshape(len(m["names"]), len(axis)),
                                             m["header.stamp.sec"] + 1e-9 * m["header.stamp.nanosec"]))

    def _publish(self, rows: list[dict]) -> None:
        for row in rows:
            self.results.append(row)
            msg = PressureCycle(stamp=convert.time_msg(row["stamp_s"]), channel=row["channel"],
                                cylinder=row["cylinder"], cycle=row["cycle"],
                                prechamber_pressure=bool(row["prechamber_pressure"]),
                                trapped_mass_method=row["trapped_mass_method"])
            for name in FIELDS:
                setattr(msg, name, float(row[name]))
            self.pub.publish(msg)

    def finish(self) -> None:
        """At shutdown: the last complete cycles, then the JSON file."""
        self._publish(self.stream.finish())
        if self.out_dir:
            out = Path(self.out_dir)
            out.mkdir(parents=True, exist_ok=True)
            channels: dict[str, list] = {}
            for row in self.results:
                channels.setdefault(row["channel"], []).append({k: v for k, v in row.items() if k != "channel"})
            (out / "pressure_analysis.json").write_text(json.dumps({"channels": channels}, indent=2, default=float) + "\n")


def main(argv: list[str] | None = None) -> int:
    return run_observer("pressure_analyser", PressureAnalyserNode, argv)


def start_process(params: dict, ros_args: list[str] | None = None):
    """Start a pressure_analyser process with ``params`` (name -> value; None left out); returns the Popen."""
    import os
    import subprocess
    import sys

    cmd = [sys.executable, "-m", "bench_nodes", "pressure_analyser", "--ros-args", *(ros_args or [])]
    for name, value in params.items():
        if value is not None:
            cmd += ["-p", f"{name}:={value}"]
    from bench_wire.qos import bench_environment

    return subprocess.Popen(cmd, env=bench_environment(dict(os.environ)), start_new_session=True)
