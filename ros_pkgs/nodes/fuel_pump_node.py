"""Node ``fuel_pump``: the in-line pump with its mechanical governor (sim_core.fuel_pump)."""
from __future__ import annotations

from bench_msgs.msg import InjectionCommand, PumpState, ShaftState

from ros_pkgs import convert, topics
from ros_pkgs.nodes.physics_node import PhysicsNode
from sim_core import schedule


class FuelPumpNode(PhysicsNode):
    def __init__(self, **kwargs) -> None:
        super().__init__("fuel_pump", **kwargs)
        self.pump = self.snap.components.pump
        self.add_output(topics.PUMP, PumpState)
        self.add_input(topics.SHAFT, ShaftState)
        self.warm_up(lambda c, prev, w: schedule.step_pump(c.pump, w, prev.shaft.speed_rad_s))

    def _msg(self, record, block_index: int, start_time_s: float) -> PumpState:
        msg = PumpState()
        convert.record_to_msgs(record, msg)
        msg.commands = [convert.command_to_msg(c, InjectionCommand) for c in record.commands]
        self.header(msg, block_index, start_time_s)
        return msg

    def initial_msgs(self):
        return {topics.PUMP: self._msg(self.snap.prev.pump, 0, self.start_time_s)}

    def advance_msgs(self, block_index, inputs):
        shaft = inputs[topics.SHAFT]
        out = schedule.step_pump(self.pump, self.window(block_index), self.array(shaft.speed_rad_s))
        return {topics.PUMP: self._msg(out, block_index, float(self.array(shaft.time_s)[-1]))}
