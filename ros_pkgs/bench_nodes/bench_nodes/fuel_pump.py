"""Node ``fuel_pump``: the in-line pump with its mechanical governor (sim_core.fuel_system.fuel_pump)."""
from __future__ import annotations

from bench_msgs.msg import BrakeState, PumpState, ShaftState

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

    def initial_msgs(self):
        return {topics.PUMP: self.codec.encode(self.snap.prev.pump, self.header(0, self.start_time_s))}

    def advance_msgs(self, block_index, inputs):
        shaft = self.shaft.decode(inputs[topics.SHAFT], fields=("speed_rad_s", "time_s"))
        out = schedule.step_pump(self.pump, self.window(block_index), shaft.speed_rad_s)
        return {topics.PUMP: self.codec.encode(out, self.header(block_index, float(shaft.time_s[-1])))}
