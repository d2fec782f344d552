"""Node ``cylinder_<i>``: one two-chamber cylinder (sim_core.cylinder.cylinder) on the lock-step schedule."""
from __future__ import annotations

from bench_msgs.msg import AirPathState, BrakeState, CylinderState, PumpState, ShaftState

from bench_nodes import parameters
from bench_nodes.physics_node import PhysicsNode
from bench_wire import topics
from bench_wire.codec import RecordCodec
from sim_core.records import AirPathOutput, CylinderOutput, PumpOutput, ShaftOutput
from sim_core.run import schedule

MANIFOLD_FIELDS = ("intake_p_pa", "intake_t_k", "intake_y", "exhaust_p_pa", "exhaust_t_k", "exhaust_y")


class CylinderNode(PhysicsNode):
    def __init__(self, **kwargs) -> None:
        super().__init__("cylinder", **kwargs)  # the launcher renames it cylinder_<i>
        self.index = parameters.declare(
            self, "index", 1, "cylinder number 1..6 (its crank phase and its topic /cylinder_<index>/state); "
            "per run", read_only=True, min_value=1, max_value=6)
        self.cylinder = self.snap.components.cylinders[self.index - 1]
        self.codec = RecordCodec(CylinderOutput, CylinderState)
        self.shaft = RecordCodec(ShaftOutput, ShaftState, BrakeState)
        self.air = RecordCodec(AirPathOutput, AirPathState)
        self.pump = RecordCodec(PumpOutput, PumpState)
        self.out_topic = topics.cylinder_state(self.index)
        self.add_output(self.out_topic, CylinderState)
        self.add_input(topics.SHAFT, ShaftState)
        self.add_input(topics.AIRPATH, AirPathState)
        self.add_input(topics.PUMP, PumpState)
        i = self.index - 1
        self.warm_up(lambda c, prev, w: schedule.step_cylinder(
            c.cylinders[i], w, prev.shaft.speed_rad_s, prev.air, schedule.commands_by_cylinder(prev.pump)[i]))

    def initial_msgs(self):
        record = self.snap.prev.cylinders[self.index - 1]
        return {self.out_topic: self.codec.encode(record, self.header(0, self.start_time_s))}

    def advance_msgs(self, block_index, inputs):
        shaft = self.shaft.decode(inputs[topics.SHAFT], fields=("speed_rad_s", "time_s"))
        air = self.air.decode(inputs[topics.AIRPATH], fields=MANIFOLD_FIELDS)
        commands = schedule.commands_by_cylinder(self.pump.decode(inputs[topics.PUMP], fields=("commands",)))
        out = schedule.step_cylinder(self.cylinder, self.window(block_index), shaft.speed_rad_s, air,
                                     commands[self.index - 1])
        t_s = float(shaft.time_s[-1])
        out, diagnostics = self.monitored(block_index, t_s, out, self.out_topic)   # pmax: the dyno checks it
        return {topics.DIAGNOSTICS: diagnostics, self.out_topic: self.codec.encode(out, self.header(block_index, t_s))}
