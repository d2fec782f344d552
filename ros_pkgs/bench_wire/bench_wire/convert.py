"""Block records (sim_core.records) <-> bench_msgs messages, field for field (docs/components.md).

A record field ``f`` maps onto the message field ``f`` if the message has it, else onto the nested
message field ``prefix.rest`` (``main_p_pa`` -> ``main.p_pa``, ``intake_mass_kg`` -> ``intake.mass_kg``).
Arrays travel as flat float64 sequences (species arrays K x 4 row-major); conversion copies no more than
one buffer per field.
"""
from __future__ import annotations

import array
import dataclasses

import numpy as np
from builtin_interfaces.msg import Time

from bench_wire.header import Header
from sim_core.records import N_SPECIES, BlockWindow, InjectionCommand


_SEQ_DTYPES = {"d": np.float64, "f": np.float32, "i": np.int32}


def to_seq(values: np.ndarray, typecode: str = "d") -> array.array:
    """A message sequence (array.array of ``typecode``: d float64, f float32, i int32) from ``values``, rounded
    to the nearest float32 for ``f``."""
    out = array.array(typecode)
    out.frombytes(np.ascontiguousarray(values, dtype=_SEQ_DTYPES[typecode]).tobytes())
    return out


def time_msg(seconds: float) -> Time:
    ns = int(round(seconds * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def time_seconds(stamp: Time) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def _target(msg, name: str):
    """(object, attribute) of the message that carries record field ``name``, or None."""
    if hasattr(msg, name) and not name.startswith("_"):
        return msg, name
    prefix, _, rest = name.partition("_")
    nested = getattr(msg, prefix, None) if rest else None
    if nested is not None and hasattr(nested, "get_fields_and_field_types") and hasattr(nested, rest):
        return nested, rest
    return None


def set_header(msg, header: Header) -> None:
    """Write the BlockHeader values ``header`` (bench_wire.header.Header) into ``msg.header``."""
    h = msg.header
    h.block_index, h.start_deg, h.n_deg = header.block_index, header.start_deg, header.n_deg
    h.stamp.sec, h.stamp.nanosec = header.sec, header.nanosec


def fill_header(msg, window: BlockWindow | None, start_time_s: float) -> None:
    """Header of sim_core block ``window`` (published index = window.index + 1), or of the initial state
    (``window`` None: index 0, n_deg 0, one sample at start_deg 0)."""
    set_header(msg, Header.of_window(window, start_time_s))


def window_of(msg) -> BlockWindow | None:
    """The sim_core block window of a block message (None for the initial state)."""
    h = msg.header
    if h.block_index == 0:
        return None
    return BlockWindow(index=h.block_index - 1, start_deg=h.start_deg, n_deg=h.n_deg)


def record_to_msgs(record, *msgs) -> None:
    """Copy every array field of ``record`` into whichever of ``msgs`` carries it (all must be placed)."""
    for f in dataclasses.fields(record):
        value = getattr(record, f.name)
        if not isinstance(value, np.ndarray):
            continue
        for msg in msgs:
            target = _target(msg, f.name)
            if target is not None:
                typecode = "i" if value.dtype.kind in "iu" else "d"
                setattr(target[0], target[1], to_seq(value.reshape(-1), typecode))
                break
        else:
            raise KeyError(f"record field {type(record).__name__}.{f.name} has no message field")


def msgs_to_record(cls, *msgs, partial: bool = False, **scalars):
    """Build record ``cls`` from ``msgs`` (zero-copy views where possible); ``scalars`` fill non-array fields.
    With ``partial``, fields no message carries are None (for a consumer that reads only some of them)."""
    kwargs = dict(scalars)
    for f in dataclasses.fields(cls):
        if f.name in kwargs or f.name == "commands":
            continue
        for msg in msgs:
            target = _target(msg, f.name)
            if target is not None:
                seq = getattr(target[0], target[1])
                dtype = np.int32 if seq.typecode in "il" else np.float64
                arr = np.frombuffer(seq, dtype=dtype) if len(seq) else np.zeros(0, dtype)
                if f.metadata.get("shape") == (N_SPECIES,):
                    arr = arr.reshape(-1, N_SPECIES)
                kwargs[f.name] = arr
                break
        else:
            if partial:
                kwargs[f.name] = None
    return cls(**kwargs)


def command_to_msg(cmd: InjectionCommand, msg_cls):
    return msg_cls(**dataclasses.asdict(cmd))


def msg_to_command(msg) -> InjectionCommand:
    return InjectionCommand(**{f.name: getattr(msg, f.name) for f in dataclasses.fields(InjectionCommand)})


def ramp_goal(cmd, goal_cls):
    """The LoadRamp goal of a sim_core.run.scenarios.RampCommand: the same fields, by name."""
    return goal_cls(**{f.name: float(getattr(cmd, f.name)) for f in dataclasses.fields(cmd)})


def ramp_command(goal):
    """The sim_core.run.scenarios.RampCommand a LoadRamp goal asks for."""
    from sim_core.run.scenarios import RampCommand

    return RampCommand(**{f.name: float(getattr(goal, f.name)) for f in dataclasses.fields(RampCommand)})
