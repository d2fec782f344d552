"""Two toy lock-step nodes (no physics) for testing the block exchange: each block, a node publishes
its partner's last value + its own increment. Run as a script: toy_lockstep.py NAME BLOCKS."""
import sys

import rclpy
from bench_msgs.msg import ShaftState
from rclpy.serialization import deserialize_message

from bench_nodes.lockstep import LockstepNode, spin_until_done
from bench_wire.convert import fill_header
from sim_core.records import BlockWindow

PARTNER = {"ping": "pong", "pong": "ping"}
STEP = {"ping": 1.0, "pong": 10.0}


class ToyNode(LockstepNode):
    def __init__(self, name: str, blocks: int, timeout_s: float = 0.0, extra_params: dict | None = None):
        super().__init__(name, parameter_overrides=[
            rclpy.parameter.Parameter("stop_after_blocks", value=blocks),
            rclpy.parameter.Parameter("timeout_s", value=timeout_s),
            rclpy.parameter.Parameter("expected_subscribers", value=[f"/toy/{name}=1"]),
            *(rclpy.parameter.Parameter(k, value=v) for k, v in (extra_params or {}).items()),
        ])
        self.me = name
        self.add_output(f"/toy/{name}", ShaftState)
        self.add_input(f"/toy/{PARTNER[name]}", ShaftState)
        self.values = []
        self.said_running = False

    def _msg(self, window, value):
        msg = ShaftState()
        fill_header(msg, window, 0.0)
        msg.speed_rad_s = [value]
        return msg

    def initial_msgs(self):
        return {f"/toy/{self.me}": self._msg(None, 0.0)}

    def advance_msgs(self, block_index, inputs):
        partner = deserialize_message(inputs[f"/toy/{PARTNER[self.me]}"], ShaftState).speed_rad_s[0]
        value = partner + STEP[self.me]
        self.values.append(value)
        # an event the tests wait for: both partners exchange blocks, and this node knows its partner's node name
        # (rmw learns it from the partner's discovery info, which may come after the first blocks on a busy machine;
        # a partner killed before that is named _NODE_NAME_UNKNOWN_)
        partner_input = self._inputs[f"/toy/{PARTNER[self.me]}"]
        if len(self.values) >= 20 and not self.said_running and PARTNER[self.me] in partner_input.publisher_names:
            self.said_running = True
            print("running", flush=True)
        return {f"/toy/{self.me}": self._msg(BlockWindow(block_index - 1, block_index - 1, 1), value)}


def main():
    name, blocks = sys.argv[1], int(sys.argv[2])
    rclpy.init()
    node = ToyNode(name, blocks)
    try:
        spin_until_done(node)
        print("values", node.values[-1], flush=True)
    except Exception as exc:  # the test reads the message
        print(f"ERROR {exc}", flush=True)
        sys.exit(3)


if __name__ == "__main__":
    main()
