"""Node ``turbocharger``: compressor, aftercooler, manifolds, turbine and T/C shaft (sim_core.airpath.turbocharger)."""
from __future__ import annotations

from bench_msgs.msg import AirPathState, BrakeState, CylinderState, ShaftState

from bench_nodes import limits
from bench_nodes.physics_node import PhysicsNode
from bench_wire import topics
from bench_wire.codec import RecordCodec
from sim_core.records import AirPathOutput, CylinderOutput, ShaftOutput
from sim_core.run import schedule
from sim_core.units import RPM_PER_RAD_S

FLOW_FIELDS = ("intake_mass_kg", "intake_enthalpy_j", "exhaust_mass_kg", "exhaust_enthalpy_j")


class TurbochargerNode(PhysicsNode):
    def __init__(self, **kwargs) -> None:
        super().__init__("turbocharger", **kwargs)
        self.airpath = self.snap.components.airpath
        self.codec = RecordCodec(AirPathOutput, AirPathState)
        self.cyl = RecordCodec(CylinderOutput, CylinderState)
        self.shaft = RecordCodec(ShaftOutput, ShaftState, BrakeState)
        self.add_output(topics.AIRPATH, AirPathState)
        for topic in topics.CYLINDERS:
            self.add_input(topic, CylinderState)
        self.add_input(topics.SHAFT, ShaftState)
        self.warm_up(lambda c, prev, w: schedule.step_airpath(c.airpath, w, prev.cylinders, prev.shaft))

    def initial_msgs(self):
        return {topics.AIRPATH: self.codec.encode(self.snap.prev.air, self.header(0, self.start_time_s))}

    def advance_msgs(self, block_index, inputs):
        cylinders = [self.cyl.decode(inputs[t], fields=FLOW_FIELDS) for t in topics.CYLINDERS]
        shaft = self.shaft.decode(inputs[topics.SHAFT], fields=("time_s", "speed_rad_s"))
        out = schedule.step_airpath(self.airpath, self.window(block_index), cylinders, shaft)
        t_s = float(shaft.time_s[-1])
        lim = self.limits
        out, diagnostics = self.monitored(block_index, t_s, out, topics.AIRPATH, (
            limits.check("exhaust_t_k", lim.exhaust_t_k, out.exhaust_t_k),
            limits.check("tc_speed_rpm", lim.tc_speed_rpm, out.tc_speed_rad_s * RPM_PER_RAD_S)))
        return {topics.DIAGNOSTICS: diagnostics, topics.AIRPATH: self.codec.encode(out, self.header(block_index, t_s))}
