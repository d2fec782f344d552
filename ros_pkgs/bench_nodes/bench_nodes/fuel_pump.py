"""Node ``fuel_pump``: the in-line pump with its mechanical governor (sim_core.fuel_system.fuel_pump).

A limit alarm whose reaction is ``fuel_cut`` (from any node, on /diagnostics) sets the governor speed lever to 0
from the block the alarm names (``apply_at_block``; the next block if that one is already computed): the
command a bench operator gives, through the governor, not a change of the physics."""
from __future__ import annotations

from bench_msgs.msg import BrakeState, PumpState, ShaftState

from bench_nodes.limit_monitor import ReactionListener
from bench_nodes.physics_node import PhysicsNode
from bench_wire import topics
from bench_wire.codec import RecordCodec
from sim_core.records import PumpOutput, ShaftOutput
from sim_core.run import schedule


class FuelPumpNode(PhysicsNode):
    def __init__(self, **kwargs) -> None:
        super().__init__("fuel_pump", **kwargs)
        self.pump = self.snap.components.pump
        self.codec = RecordCodec(PumpOutput, PumpState)
        self.shaft = RecordCodec(ShaftOutput, ShaftState, BrakeState)
        self.add_output(topics.PUMP, PumpState)
        self.add_input(topics.SHAFT, ShaftState)
        self.warm_up(lambda c, prev, w: schedule.step_pump(c.pump, w, prev.shaft.speed_rad_s))
        self.fuel_cut_at: int | None = None    # block from which the governor lever is 0 (a fuel_cut alarm)
        self.fuel_cut_applied_at: int | None = None
        self._alarms = ReactionListener(self, self._on_alarm)

    def _on_alarm(self, reaction: str, apply_at_block: int, text: str) -> None:
        if reaction == "fuel_cut" and self.fuel_cut_at is None:
            self.fuel_cut_at = apply_at_block
            self.get_logger().warning(f"fuel cut from block {apply_at_block}: {text}")

    def initial_msgs(self):
        return {topics.PUMP: self.codec.encode(self.snap.prev.pump, self.header(0, self.start_time_s))}

    def advance_msgs(self, block_index, inputs):
        shaft = self.shaft.decode(inputs[topics.SHAFT], fields=("speed_rad_s", "time_s"))
        if self.fuel_cut_at is not None and self.fuel_cut_applied_at is None and block_index >= self.fuel_cut_at:
            self.pump.set_speed_lever(0.0)
            self.fuel_cut_applied_at = block_index
            if block_index > self.fuel_cut_at:
                self.get_logger().warning(f"fuel cut applied at block {block_index}, {block_index - self.fuel_cut_at}"
                                          f" late: the alarm arrived after block {self.fuel_cut_at}")
        out = schedule.step_pump(self.pump, self.window(block_index), shaft.speed_rad_s)
        t_s = float(shaft.time_s[-1])
        out, diagnostics = self.monitored(block_index, t_s, out, topics.PUMP)
        return {topics.DIAGNOSTICS: diagnostics, topics.PUMP: self.codec.encode(out, self.header(block_index, t_s))}
