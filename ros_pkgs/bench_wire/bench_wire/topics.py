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


def cylinder_state(index: int) -> str:
    return f"/cylinder_{index}/state"


CYLINDERS = tuple(cylinder_state(i) for i in range(1, 7))
