"""Node faults other than a killed cylinder: SIGKILL of the fuel pump or of the dyno (the clock owner) stops
the graph; a partner's log and bench up's exit name the lost node; the bag recovers to contiguous blocks."""
import os
import signal
import subprocess

import pytest
from bench_up import bench, up_in_background, wait_for_status

from bench_wire import topics

pytestmark = pytest.mark.ros


@pytest.mark.parametrize("victim", ["fuel_pump", "dyno"])
def test_kill_of_a_node_stops_the_graph_naming_it(tmp_path, victim):
    import rclpy
    from rclpy.node import Node

    proc, bag_dir = up_in_background(tmp_path, "--cycles", "2000")
    rclpy.init()
    node = Node("fault_test_watcher")
    try:
        assert wait_for_status(node, min_block=40) is not None, "bench did not come up"
    finally:
        node.destroy_node()
        rclpy.shutdown()
    run_dir = bag_dir.with_name(bag_dir.name + "_run")
    try:
        pids = subprocess.run(["pgrep", "-f", f"__node:={victim} .*{run_dir}"], capture_output=True,
                              text=True).stdout.split()
        assert pids, f"no {victim} process found"
        os.kill(int(pids[0]), signal.SIGKILL)
        _, err = proc.communicate(timeout=600)
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            proc.wait(timeout=120)
    assert proc.returncode != 0
    assert victim in err, err[-3000:]
    log = (run_dir / "cylinder_1.log").read_text()
    assert victim in log and ("timeout" in log or "lost its publisher" in log), log[-1500:]
    left = subprocess.run(["pgrep", "-f", str(run_dir)], capture_output=True, text=True).stdout.split()
    assert not left, f"processes left running: {left}"
    rec = bench("recover", str(bag_dir))
    assert rec.returncode == 0, rec.stderr
    from bench_bringup.report import read_topics

    data = read_topics(bag_dir, [topics.SHAFT, topics.CYLINDERS[0]])
    for topic, msgs in data.items():
        assert msgs and [m.header.block_index for m in msgs] == list(range(len(msgs))), topic
