"""Topic, action and service names of the bench graph (docs/interfaces.md is the contract)."""

SHAFT = "/shaft/state"
BRAKE = "/brake/state"
AIRPATH = "/airpath/state"
PUMP = "/fuel_pump/state"
CLOCK = "/clock"
STATUS = "/bench/status"
DIAGNOSTICS = "/diagnostics"
DAQ_CRANK = "/daq/crank"
DAQ_TIME = "/daq/time"
DAQ_CYCLE = "/daq/cycle"
ANALYSER_RATES = "/analyser/rates"
ANALYSER_CYCLE = "/analyser/cycle"
ANALYSER_PRESSURE = "/analyser/pressure"
ANALYSER_PLANT_CYCLE = "/analyser/plant_cycle"
LOAD_RAMP = "/dyno/load_ramp"
HOLD = "/dyno/hold"
STOP = "/bench/stop"
EMERGENCY_STOP = "/bench/emergency_stop"


def cylinder_state(index: int) -> str:
    return f"/cylinder_{index}/state"


CYLINDERS = tuple(cylinder_state(i) for i in range(1, 7))
ACTIONS = (LOAD_RAMP,)
ACTION_PARTS = ("send_goal", "cancel_goal", "get_result", "feedback", "status")


def bench_names() -> list[str]:
    """Every topic, service and action topic name of the bench: each absolute name defined in this module, the
    cylinder topics, and an action's five topics and services (``bench up --namespace`` remaps them all; a remap
    rule on an action's own name does not reach its parts in rcl)."""
    names = [v for k, v in globals().items() if k.isupper() and isinstance(v, str) and v.startswith("/")
             and v not in ACTIONS]
    names += list(CYLINDERS)
    names += [f"{action}/_action/{part}" for action in ACTIONS for part in ACTION_PARTS]
    return names


# the node of the bench that publishes each block topic (bench_bringup.graph agrees: test_graph_spec); a
# publisher of another name on one of them is not the bench's own (bench_nodes.strays)
BLOCK_PUBLISHER = {SHAFT: "dyno", BRAKE: "dyno", AIRPATH: "turbocharger", PUMP: "fuel_pump",
                   **{cylinder_state(i): f"cylinder_{i}" for i in range(1, 7)}}
