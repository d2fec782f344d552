"""What the launch file (ros_pkgs/bench_bringup/launch/bench.launch.py) starts, without ROS: its arguments and the
run it prepares from the same graph spec and parameters as ``bench up``.

Launch arguments: ``scenario`` (a scenario YAML), ``set`` (``key=value`` overrides separated by blanks, as
``bench up --set`` takes them), ``cycles`` (0 = the scenario's), ``record`` (true/false), ``bag`` (the bag
folder; default ``bags/<scenario>_<n>``), ``send_ramp`` (true/false).

The documented first step, done here once at launch time, is ``sim_core.run.initial_state.prepare``: the
scenario's initial state is solved in-process and written to ``<bag>_run/snapshot.pkl``; every node is then
given that file and the subscriber counts of its start gate, both derived from the spec.
"""
from __future__ import annotations

from pathlib import Path

from sim_core.config import CONFIG_DIR

ARGUMENTS = {
    "scenario": (str(CONFIG_DIR / "scenarios" / "load_ramp.yaml"), "scenario YAML file"),
    "set": ("", "overrides 'key=value key=value' (scenario keys or <engine section>.<key>)"),
    "cycles": ("0", "engine cycles to run (0 = the scenario's run length)"),
    "record": ("true", "record a bag"),
    "bag": ("", "bag folder to create (default bags/<scenario>_<n>)"),
    "send_ramp": ("true", "send the scenario's load ramp through the LoadRamp action"),
}


def is_true(text: str) -> bool:
    return text.strip().lower() in ("1", "true", "yes", "on")


def prepare_run(scenario: str, overrides: str = "", cycles: int = 0, record: bool = True, bag: str = ""):
    """The RunPlan (bench_bringup.bench_up.plan_run) of the launch arguments."""
    from bench_bringup.bench_up import plan_run
    from sim_core.run.scenario_config import load_scenario

    path = Path(scenario)
    return plan_run(load_scenario(path, overrides.split()), path.stem, cycles=cycles or None, record=record,
                    bag=Path(bag) if bag else None)
