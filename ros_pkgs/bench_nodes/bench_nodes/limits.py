"""The bench's limit table (config/limits.yaml) and its checks; no ROS import, no physics: a check compares
a block's samples that a node already has with the warn and alarm levels of the table.

Each quantity has a high side (overspeed, pmax, temperature: the block maximum is compared) or a low side (stall:
the block minimum), or both (a range: brake fill and lever, DAQ channels). A level crossed gives a ``Finding``;
the alarm level wins over the warn level. What an alarm does is its ``reaction``:

* ``hold``: the brake lever is held where it is (a ramp is cancelled), the bench state becomes ALARM;
* ``fuel_cut``: the same, and the fuel pump sets its governor speed lever to 0 (the rack goes to the idle stop);
* ``stop``: a controlled stop: every node finishes its block and exits, the recorder closes the bag.

A sample that is NaN or infinite in any published state is the ``nonfinite`` alarm (its own reaction).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sim_core.config import CONFIG_DIR, ConfigError, from_dict, read_yaml

REACTIONS = ("hold", "fuel_cut", "stop")
# escalation order: a later alarm only ever makes the reaction stronger
SEVERITY = {"": 0, "hold": 1, "fuel_cut": 2, "stop": 3}
DEFAULT_PATH = CONFIG_DIR / "limits.yaml"


@dataclass(frozen=True)
class Limit:
    """Warn and alarm levels of one quantity (any side may be left out) and the reaction to its alarm.

    The levels are ordered ``alarm_low <= warn_low <= warn_high <= alarm_high`` (those given)."""

    warn_high: float | None = None
    alarm_high: float | None = None
    warn_low: float | None = None
    alarm_low: float | None = None
    reaction: str = field(default="stop", metadata={"choices": REACTIONS})

    def validate(self, where: str) -> None:
        levels = [(n, getattr(self, n)) for n in ("alarm_low", "warn_low", "warn_high", "alarm_high")]
        given = [(n, v) for n, v in levels if v is not None]
        if not given:
            raise ConfigError(f"{where}: no level given (warn_high, alarm_high, warn_low or alarm_low)")
        for (n1, v1), (n2, v2) in zip(given, given[1:]):
            if v1 > v2:
                raise ConfigError(f"{where}.{n2} = {v2!r}: must be >= {where}.{n1} = {v1!r}")


@dataclass(frozen=True)
class NonFinite:
    """NaN or inf in any sample a node publishes: always an alarm."""

    reaction: str = field(default="stop", metadata={"choices": REACTIONS})


@dataclass(frozen=True)
class Monitoring:
    """How the nodes report: the period of their /diagnostics summary in simulated time."""

    diagnostics_period_s: float = field(default=1.0, metadata={"gt": 0.0})


@dataclass(frozen=True)
class Limits:
    """config/limits.yaml: every limit of the bench (docs/reliability.md)."""

    engine_overspeed_rpm: Limit
    engine_stall_rpm: Limit
    main_pmax_bar: Limit
    pre_pmax_bar: Limit
    exhaust_t_k: Limit                  # exhaust manifold gas temperature
    tc_speed_rpm: Limit
    brake_fill: Limit
    brake_lever: Limit
    nonfinite: NonFinite = NonFinite()
    daq_channels: dict[str, Limit] = field(default_factory=dict)   # DaqTimeChannels name -> its range
    monitoring: Monitoring = Monitoring()


def load_limits(path: str | Path = DEFAULT_PATH) -> Limits:
    """Read and validate a limits file (ConfigError naming the file, the field and the value)."""
    path = Path(path)
    try:
        return from_dict(Limits, read_yaml(path))
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


@dataclass(frozen=True)
class Finding:
    """A level crossed in one block: which quantity, where (node, cylinder), the value and the level."""

    quantity: str
    level: str           # "warn" | "alarm"
    side: str            # "high" | "low" | "nonfinite"
    value: float
    limit: float
    reaction: str        # what the alarm does ("" for a warning)
    source: str = ""     # e.g. "cylinder 3" or a field name

    @property
    def key(self) -> str:
        """Identity of the monitored quantity (a warning is reported once per entry into it)."""
        return f"{self.quantity}[{self.source}]" if self.source else self.quantity

    def text(self) -> str:
        where = f" ({self.source})" if self.source else ""
        if self.side == "nonfinite":
            return f"{self.level.upper()}: {self.quantity}{where} is not finite"
        rel = "above" if self.side == "high" else "below"
        text = (f"{self.level.upper()}: {self.quantity}{where} = {self.value:.6g} {rel} the {self.level} level "
                f"{self.limit:g}")
        return text + (f"; reaction {self.reaction}" if self.reaction else "")


def check(quantity: str, limit: Limit, values, source: str = "") -> Finding | None:
    """The worst level the samples ``values`` cross (None: within the limits). NaN samples are left to
    ``nonfinite_fields``."""
    arr = np.asarray(values, dtype=np.float64)
    if arr.size == 0:
        return None
    hi, lo = float(arr.max()), float(arr.min())
    if not (math.isfinite(hi) and math.isfinite(lo)):
        arr = arr[np.isfinite(arr)]
        if arr.size == 0:
            return None
        hi, lo = float(arr.max()), float(arr.min())
    return check_extremes(quantity, limit, hi, lo, source)


def check_extremes(quantity: str, limit: Limit, hi: float, lo: float, source: str = "") -> Finding | None:
    """``check`` of a block given its largest and smallest sample (NaN: nothing to compare)."""
    for level, side, bound, value in (("alarm", "high", limit.alarm_high, hi), ("alarm", "low", limit.alarm_low, lo),
                                      ("warn", "high", limit.warn_high, hi), ("warn", "low", limit.warn_low, lo)):
        if bound is not None and (value > bound if side == "high" else value < bound):
            return Finding(quantity, level, side, value, float(bound), limit.reaction if level == "alarm" else "",
                           source)
    return None


def nonfinite_fields(arrays: dict) -> list[str]:
    """Names of the float numpy arrays among ``arrays`` (name -> value, e.g. a record's ``vars``; other values are
    skipped) holding a NaN or an inf.

    One test over all of them first (a concatenation: ~10 us for a cylinder block against ~100 us array by
    array, on a block cost of ~0.45 ms); the names only when it fails."""
    floats = {n: a for n, a in arrays.items() if isinstance(a, np.ndarray) and a.dtype.kind == "f"}
    if not floats or np.isfinite(np.concatenate([a.ravel() for a in floats.values()])).all():
        return []
    return [n for n, a in floats.items() if not np.isfinite(a).all()]


def nonfinite(limits: Limits, quantity: str, arrays: dict) -> Finding | None:
    """The nonfinite alarm of ``quantity`` (a topic) when any of ``arrays`` holds NaN or inf."""
    bad = nonfinite_fields(arrays)
    if not bad:
        return None
    return Finding(quantity, "alarm", "nonfinite", math.nan, math.nan, limits.nonfinite.reaction, ", ".join(bad))


def worst(findings) -> Finding | None:
    """The alarm with the strongest reaction, else the first warning, else None."""
    found = [f for f in findings if f is not None]
    alarms = [f for f in found if f.level == "alarm"]
    if alarms:
        return max(alarms, key=lambda f: SEVERITY[f.reaction])
    return found[0] if found else None
