"""Node ``turbocharger``: compressor, aftercooler, manifolds, turbine and T/C shaft (sim_core.turbocharger)."""
from __future__ import annotations

from bench_msgs.msg import AirPathState, CylinderState, ShaftState

from ros_pkgs import convert, topics
from ros_pkgs.nodes.physics_node import PhysicsNode
from sim_core import schedule
from sim_core.records import CylinderOutput, ShaftOutput


class TurbochargerNode(PhysicsNode):
    def __init__(self, **kwargs) -> None:
        super().__init__("turbocharger", **kwargs)
        self.airpath = self.snap.components.airpath
        self.add_output(topics.AIRPATH, AirPathState)
        for topic in topics.CYLINDERS:
            self.add_input(topic, CylinderState)
        self.add_input(topics.SHAFT, ShaftState)
        self.warm_up(lambda c, prev, w: schedule.step_airpath(c.airpath, w, prev.cylinders, prev.shaft))

    def _msg(self, record, block_index: int, start_time_s: float) -> AirPathState:
        msg = AirPathState()
        convert.record_to_msgs(record, msg)
        self.header(msg, block_index, start_time_s)
        return msg

    def initial_msgs(self):
        return {topics.AIRPATH: self._msg(self.snap.prev.air, 0, self.start_time_s)}

    def advance_msgs(self, block_index, inputs):
        cylinders = [convert.msgs_to_record(CylinderOutput, inputs[t], cylinder=i + 1)
                     for i, t in enumerate(topics.CYLINDERS)]
        shaft = convert.msgs_to_record(ShaftOutput, inputs[topics.SHAFT], partial=True)
        out = schedule.step_airpath(self.airpath, self.window(block_index), cylinders, shaft)
        return {topics.AIRPATH: self._msg(out, block_index, float(shaft.time_s[-1]))}
