"""ROS parameters of the bench nodes, declared the ROS way (``ros2 param describe`` shows them).

Every parameter is declared with a ParameterDescriptor: a description, its type (from the default), an
integer or floating-point range where one applies, further constraints in words, and ``read_only`` for
the per-run values the launcher gives at start (snapshot, index, block_deg, expected_subscribers, ...).
rclpy itself refuses a change of a read-only parameter, a value of the wrong type or out of range.

A writable parameter is declared with the function that applies a new value at run time, and optionally
one that refuses it with a reason (``SetParametersResult(successful=False, reason=...)``): a ``ros2 param
set`` is either applied (the node uses the new value from then on, and logs it) or refused, never
silently ignored. Declaring a writable parameter without an ``apply`` is a programming error.

A value given at start (``-p name:=value``, a params file) of the wrong type or out of range raises
ParameterError, a ConfigError naming the parameter and the value: the executables exit with code 2.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException

from sim_core.config import ConfigError


class ParameterError(ConfigError):
    """A node parameter given at start is of the wrong type, out of range or contradicts the run."""


@dataclass
class _Writable:
    apply: Callable[[Any], None]
    refuse: Callable[[Any], str] | None


class NodeParameters:
    """The declared parameters of one node and the appliers of the writable ones (see the module doc)."""

    def __init__(self, node) -> None:
        self.node = node
        self._writable: dict[str, _Writable] = {}
        node.add_on_set_parameters_callback(self._check)
        node.add_post_set_parameters_callback(self._apply)

    def declare(self, name: str, default, description: str, *, read_only: bool = False,
                min_value: float | int | None = None, max_value: float | int | None = None, step=None,
                constraints: str = "", apply: Callable[[Any], None] | None = None,
                refuse: Callable[[Any], str] | None = None):
        """Declare ``name`` with its descriptor and return its value (the one given at start, or ``default``)."""
        if not description:
            raise TypeError(f"parameter {name}: a description is required")
        if read_only and (apply or refuse):
            raise TypeError(f"parameter {name}: read-only, so nothing to apply")
        if not read_only and apply is None:
            raise TypeError(f"parameter {name}: writable, so it needs an apply (or declare it read_only)")
        descriptor = ParameterDescriptor(description=description, read_only=read_only,
                                         additional_constraints=constraints)
        if min_value is not None or max_value is not None:
            if isinstance(default, bool) or not isinstance(default, (int, float)):
                raise TypeError(f"parameter {name}: a range needs a number default, not {default!r}")
            if isinstance(default, int):
                descriptor.integer_range = [IntegerRange(
                    from_value=int(min_value if min_value is not None else -(2 ** 63)),
                    to_value=int(max_value if max_value is not None else 2 ** 63 - 1), step=int(step or 1))]
            else:
                descriptor.floating_point_range = [FloatingPointRange(
                    from_value=float(min_value if min_value is not None else float("-inf")),
                    to_value=float(max_value if max_value is not None else float("inf")), step=float(step or 0.0))]
        try:
            value = self.node.declare_parameter(name, default, descriptor).value
        except (InvalidParameterTypeException, InvalidParameterValueException) as exc:
            text = str(exc.args[0]).removesuffix(f": {name}")
            raise ParameterError(f"parameter {name} of node {self.node.get_name()}: {text}") from None
        if not read_only:
            self._writable[name] = _Writable(apply, refuse)
        return value

    def _check(self, params) -> SetParametersResult:
        for p in params:
            writable = self._writable.get(p.name)
            reason = writable.refuse(p.value) if writable and writable.refuse else ""
            if reason:
                self.node.get_logger().warning(f"parameter {p.name} = {p.value!r} refused: {reason}")
                return SetParametersResult(successful=False, reason=f"{p.name} = {p.value!r}: {reason}")
        return SetParametersResult(successful=True)

    def _apply(self, params) -> None:
        for p in params:
            writable = self._writable.get(p.name)
            if writable is not None:
                writable.apply(p.value)
                self.node.get_logger().info(f"parameter {p.name} = {p.value!r}: applied")


def of(node) -> NodeParameters:
    """The NodeParameters of ``node`` (made on first use)."""
    params = getattr(node, "_bench_parameters", None)
    if params is None:
        params = node._bench_parameters = NodeParameters(node)
    return params


def declare(node, name: str, default, description: str, **kwargs):
    """``of(node).declare(...)``: declare one parameter of ``node`` with its descriptor; returns its value."""
    return of(node).declare(name, default, description, **kwargs)


def parse_counts(name: str, entries) -> dict[str, int]:
    """'topic=count' entries (parameter ``name``; empty entries are skipped) -> {topic: count}."""
    out = {}
    for item in entries:
        if not item:
            continue
        topic, sep, count = item.rpartition("=")
        if not sep or not topic or not count.isdigit():
            raise ParameterError(f"parameter {name}: entry {item!r} is not 'topic=count' with a count >= 0")
        out[topic] = int(count)
    return out
