"""Node ``cylinder_<i>``: one two-chamber cylinder (sim_core.cylinder) on the lock-step schedule."""
from __future__ import annotations

from bench_msgs.msg import AirPathState, CylinderState, PumpState, ShaftState

from ros_pkgs import convert, topics
from ros_pkgs.nodes.physics_node import PhysicsNode
from sim_core import schedule
from sim_core.records import AirPathOutput, PumpOutput


def pump_record(msg: PumpState) -> PumpOutput:
    return PumpOutput(PhysicsNode.array(msg.rack_mm), PhysicsNode.array(msg.rack_velocity_mm_s),
                      [convert.msg_to_command(c) for c in msg.commands])


class CylinderNode(PhysicsNode):
    def __init__(self, **kwargs) -> None:
        super().__init__("cylinder", **kwargs)  # the launcher renames it cylinder_<i>
        self.declare_parameter("index", 1)
        self.index = int(self.get_parameter("index").value)
        if not 1 <= self.index <= 6:
            raise ValueError(f"parameter index = {self.index!r}: must be 1..6")
        self.cylinder = self.snap.components.cylinders[self.index - 1]
        self.out_topic = topics.cylinder_state(self.index)
        self.add_output(self.out_topic, CylinderState)
        self.add_input(topics.SHAFT, ShaftState)
        self.add_input(topics.AIRPATH, AirPathState)
        self.add_input(topics.PUMP, PumpState)
        i = self.index - 1
        self.warm_up(lambda c, prev, w: schedule.step_cylinder(
            c.cylinders[i], w, prev.shaft.speed_rad_s, prev.air, schedule.commands_by_cylinder(prev.pump)[i]))

    def _msg(self, record, block_index: int, start_time_s: float) -> CylinderState:
        msg = CylinderState(cylinder=self.index)
        convert.record_to_msgs(record, msg)
        self.header(msg, block_index, start_time_s)
        return msg

    def initial_msgs(self):
        return {self.out_topic: self._msg(self.snap.prev.cylinders[self.index - 1], 0, self.start_time_s)}

    def advance_msgs(self, block_index, inputs):
        shaft = inputs[topics.SHAFT]
        air = convert.msgs_to_record(AirPathOutput, inputs[topics.AIRPATH])
        speed = self.array(shaft.speed_rad_s)
        commands = schedule.commands_by_cylinder(pump_record(inputs[topics.PUMP]))[self.index - 1]
        out = schedule.step_cylinder(self.cylinder, self.window(block_index), speed, air, commands)
        time_s = self.array(shaft.time_s)
        return {self.out_topic: self._msg(out, block_index, float(time_s[-1]))}
