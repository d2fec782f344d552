"""Node ``daq``: the data-acquisition system of the bench, behind a driver (bench_nodes.daq_drivers).

With the ``sim`` driver it listens to every physical topic, assembles each block once all its parts have
arrived, and publishes the measured crank-angle channels (/daq/crank) and time channels (/daq/time).
Other drivers (``replay``, real ones) are read as the sim clock advances. Per engine cycle it publishes the
test-bed summary (/daq/cycle, sim_core.measures.cycle_summary) computed from the physical topics.

Limits: the time channels named in the limit table's ``daq_channels`` are compared with their levels each block;
warnings, alarms and the periodic summary go to /diagnostics (bench_nodes.limit_monitor). The daq runs behind
the graph, so its alarms reach the dyno late: the reaction takes effect a few blocks after the block named.
"""
from __future__ import annotations

from bench_msgs.msg import (
    AirPathState,
    BrakeState,
    CycleSummary,
    CylinderState,
    DaqCrankChannels,
    DaqTimeChannels,
    PumpState,
    ShaftState,
)

from diagnostic_msgs.msg import DiagnosticArray

from bench_nodes import limits, parameters
from bench_nodes.limit_monitor import LimitMonitor, declare_limits
from bench_nodes.daq_drivers import load_driver
from bench_nodes.observer import ObserverNode, run_observer
from bench_wire import convert, topics
from bench_wire.codec import RecordCodec
from bench_wire.header import read_header
from sim_core.drivetrain.dyno import Dyno
from sim_core.measures.cycle_summary import summarize_cycle
from sim_core.records import AirPathOutput, CylinderOutput, PumpOutput, ShaftOutput
from sim_core.run import snapshot as snapshots
from sim_core.run.engine_config import DEFAULT_ENGINE_FILE, EngineConfig

PARTS = {topics.SHAFT: ShaftState, topics.BRAKE: BrakeState, topics.PUMP: PumpState, topics.AIRPATH: AirPathState,
         **{t: CylinderState for t in topics.CYLINDERS}}


class DaqNode(ObserverNode):
    """The bench's data acquisition: sensors (a driver) on the physical topics, the per-cycle test-bed summary.

    The engine geometry (swept volume) and the brake's full-load curve (load %) come from the run's initial
    state (parameter ``snapshot``, so ``--set`` overrides reach /daq/cycle), else from ``engine_file``."""

    def __init__(self, **kwargs) -> None:
        super().__init__("daq", **kwargs)
        parameters.declare(self, "driver", "sim", "DAQ driver: sim, replay, mdf or an installed one (docs/daq.md); "
                           "per run", read_only=True)
        parameters.declare(self, "file", "", "the driver's file (replay: CSV, mdf: MDF4); per run", read_only=True)
        parameters.declare(self, "snapshot", "", "the run's initial state, whose engine configuration gives the "
                           "swept volume and the brake's full-load curve; per run", read_only=True)
        parameters.declare(self, "engine_file", str(DEFAULT_ENGINE_FILE), "engine configuration used without a "
                           "snapshot (a replayed run); per run", read_only=True)
        engine = self._engine()
        self.swept_volume_m3 = engine.engine.swept_volume_m3
        self._brake = Dyno(engine.dyno, 100.0)   # only its load % conversion (full-load torque curve)
        self._cycle_blocks: list = []
        self._cycle_start_s = 0.0
        self._cycle_index = 0
        self.driver = load_driver(str(self.get_parameter("driver").value))
        self.driver.configure({"file": self.get_parameter("file").value})
        self.driver.start()
        self.crank_pub = self.gated_publisher(DaqCrankChannels, topics.DAQ_CRANK)
        self.time_pub = self.gated_publisher(DaqTimeChannels, topics.DAQ_TIME)
        self.cycle_pub = self.gated_publisher(CycleSummary, topics.DAQ_CYCLE)
        self.blocks: dict[int, dict] = {}
        self.limits = declare_limits(self)
        self.monitor = LimitMonitor(self, self.limits, reaction_delay_blocks=2)
        self.diag_pub = self.gated_publisher(DiagnosticArray, topics.DIAGNOSTICS)
        self.codecs = {"shaft": RecordCodec(ShaftOutput, ShaftState, BrakeState), "pump": RecordCodec(PumpOutput, PumpState),
                       "air": RecordCodec(AirPathOutput, AirPathState), "cyl": RecordCodec(CylinderOutput, CylinderState)}
        for topic, cls in PARTS.items():
            self.subscribe_raw(cls, topic, lambda raw, t=topic: self.on_part(t, raw))

    def _engine(self) -> EngineConfig:
        path = self.get_parameter("snapshot").value
        if path:
            engine = snapshots.load(path).engine
            if engine is None:
                raise ValueError(f"snapshot = {path!r}: carries no engine configuration (made by an older bench)")
            return engine
        return EngineConfig.load(self.get_parameter("engine_file").value)

    def on_part(self, topic: str, raw: bytes) -> None:
        header = read_header(raw)
        b = header.block_index
        parts = self.blocks.setdefault(b, {})
        parts[topic] = raw
        if len(parts) < len(PARTS):
            return
        del self.blocks[b]
        if b == 0:
            self._cycle_start_s = header.stamp_s
            self.driver.configure({"start_time_s": self._cycle_start_s, "file": self.get_parameter("file").value})
            return
        c = self.codecs
        physical = {
            "shaft": c["shaft"].decode(parts[topics.SHAFT], parts[topics.BRAKE]),
            "pump": c["pump"].decode(parts[topics.PUMP]),
            "air": c["air"].decode(parts[topics.AIRPATH]),
            "cylinders": [c["cyl"].decode(parts[t]) for t in topics.CYLINDERS],
        }
        header = read_header(parts[topics.SHAFT])
        self._add_to_cycle(header, physical)
        for kind, ch in self.driver.read(float(physical["shaft"].time_s[-1]), physical):
            if kind == "crank":
                out = DaqCrankChannels(driver=self.driver.name, names=list(ch.names), units=list(ch.units))
                convert.set_header(out, header)
                out.crank_angle_deg = convert.to_seq(ch.axis)
            else:
                out = DaqTimeChannels(stamp=convert.time_msg(float(ch.axis[-1])), driver=self.driver.name,
                                      names=list(ch.names), units=list(ch.units))
                out.time_s = convert.to_seq(ch.axis)
            out.values = convert.to_seq(ch.values.reshape(-1), "f")   # float32: docs/interfaces.md
            (self.crank_pub if kind == "crank" else self.time_pub).publish(out)
            if kind == "time":
                findings = [limits.check(name, self.limits.daq_channels[name], row, "daq")
                            for name, row in zip(ch.names, ch.values) if name in self.limits.daq_channels]
                for diag in self.monitor.report(b, header.stamp_s, findings):
                    self.diag_pub.publish(diag)

    def _add_to_cycle(self, header, physical) -> None:
        """Collect the blocks of the current engine cycle; publish its summary when it closes."""
        from types import SimpleNamespace

        self._cycle_blocks.append(SimpleNamespace(shaft=physical["shaft"], air=physical["air"], pump=physical["pump"],
                                                  cylinders=physical["cylinders"]))
        if (header.start_deg + header.n_deg) % 720:
            return
        s = summarize_cycle(self._cycle_blocks, self._cycle_start_s, self.swept_volume_m3, self._brake.load_fraction)
        msg = CycleSummary(stamp=convert.time_msg(s["time_s"]), cycle=self._cycle_index)
        for key in ("speed_rpm", "imep_bar", "bmep_bar", "torque_nm", "power_kw", "bsfc_g_per_kwh", "boost_bar",
                    "tc_speed_rpm", "rack_mm", "load_pct"):
            setattr(msg, key, float(s[key]))
        msg.pmax_main_bar = [float(s[f"pmax_main_bar_{i}"]) for i in range(1, 7)]
        msg.pmax_pre_bar = [float(s[f"pmax_pre_bar_{i}"]) for i in range(1, 7)]
        msg.fuel_mg = [float(s[f"fuel_mg_{i}"]) for i in range(1, 7)]
        self.cycle_pub.publish(msg)
        self._cycle_blocks = []
        self._cycle_start_s = s["time_s"]
        self._cycle_index += 1

    def finish(self) -> None:
        """The run is over and the backlog drained: stop the driver (the process ends without destroy_node)."""
        super().finish()
        self.driver.stop()


def main(argv: list[str] | None = None) -> int:
    return run_observer("daq", DaqNode, argv)

