"""Records <-> messages: every record field has a message field and survives the round trip exactly."""
import dataclasses

import numpy as np
import pytest
from bench_msgs.msg import AirPathState, BrakeState, CylinderState, InjectionCommand, PumpState, ShaftState
from rclpy.serialization import deserialize_message, serialize_message

from bench_wire import convert
from sim_core.records import N_SPECIES, AirPathOutput, BlockWindow, CylinderOutput, PumpOutput, ShaftOutput
from sim_core.records import InjectionCommand as Cmd

CASES = [
    (CylinderOutput, (CylinderState,), {"cylinder": 3}),
    (AirPathOutput, (AirPathState,), {}),
    (ShaftOutput, (ShaftState, BrakeState), {}),
    (PumpOutput, (PumpState,), {}),
]


def _random_record(cls, k, rng, scalars):
    kwargs = dict(scalars)
    for f in dataclasses.fields(cls):
        if f.name in kwargs or f.name == "commands":
            continue
        if f.name == "cycle":
            kwargs[f.name] = rng.integers(0, 100, k).astype(np.int32)
        elif f.metadata.get("shape") == (N_SPECIES,):
            kwargs[f.name] = rng.normal(size=(k, N_SPECIES))
        else:
            kwargs[f.name] = rng.normal(size=k)
    return cls(**kwargs)


@pytest.mark.parametrize("cls, msg_classes, scalars", CASES)
@pytest.mark.parametrize("k", [1, 10])
def test_round_trip_through_serialized_messages(cls, msg_classes, scalars, k):
    rng = np.random.default_rng(k)
    record = _random_record(cls, k, rng, scalars)
    msgs = [m() for m in msg_classes]
    convert.record_to_msgs(record, *msgs)
    for m in msgs:
        convert.fill_header(m, BlockWindow(7, 70, k), 1.25) if hasattr(m, "header") else None
    wire = [deserialize_message(serialize_message(m), type(m)) for m in msgs]
    back = convert.msgs_to_record(cls, *wire, **scalars)
    for f in dataclasses.fields(cls):
        value = getattr(record, f.name)
        if isinstance(value, np.ndarray):
            np.testing.assert_array_equal(getattr(back, f.name), value, err_msg=f.name)
    if hasattr(wire[0], "header"):
        assert convert.window_of(wire[0]) == BlockWindow(7, 70, k)
        assert wire[0].header.block_index == 8
        assert convert.time_seconds(wire[0].header.stamp) == 1.25


def test_record_field_without_message_field_is_an_error():
    @dataclasses.dataclass
    class Odd:
        not_in_any_message_x: np.ndarray

    with pytest.raises(KeyError, match="not_in_any_message_x"):
        convert.record_to_msgs(Odd(np.zeros(2)), ShaftState())


def test_injection_command_round_trip():
    cmd = Cmd(cylinder=5, cycle=12, start_deg=157.5, duration_deg=18.0, mass_kg=1.5e-4, mean_dp_pa=3.2e7,
              rack_mm=9.5, speed_rpm=1180.0)
    msg = deserialize_message(serialize_message(convert.command_to_msg(cmd, InjectionCommand)), InjectionCommand)
    assert convert.msg_to_command(msg) == cmd
