"""A node's limit reporting on /diagnostics (the table and its checks: bench_nodes.limits).

``LimitMonitor.report`` takes the findings of one block and returns the DiagnosticArray messages to publish
with that block: a WARN when a quantity enters its warn level, an ERROR (with its reaction) when it enters its
alarm level, and every ``monitoring.diagnostics_period_s`` of simulated time (at the first block that ends at
or past a multiple of it, and at the first and the last block) a summary: OK, or the worst level still crossed.
Everything in them comes from the block (sim-time stamp, values): the same run gives the same messages, so the
bag stays deterministic.

An alarm carries ``apply_at_block``: the block from which the reacting nodes (the dyno: hold, stop; the fuel
pump: fuel cut) apply it. A warning carries it too, and so does the OK that ends it: from that block the dyno
shows the warning in /bench/status. ``ReactionListener`` hands them the alarms and warnings of the other nodes.
"""
from __future__ import annotations

import math

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from bench_nodes import parameters
from bench_nodes.limits import DEFAULT_PATH, Finding, load_limits
from bench_wire import convert, topics
from bench_wire.qos import DIAGNOSTICS_QOS

HARDWARE_ID = "virtual-bench"
LEVELS = {"": DiagnosticStatus.OK, "warn": DiagnosticStatus.WARN, "alarm": DiagnosticStatus.ERROR}


def declare_limits(node):
    """Parameter ``limits`` (the table's file) of ``node``, loaded and validated (a ConfigError names the field)."""
    path = parameters.declare(node, "limits", str(DEFAULT_PATH), "limit table (config/limits.yaml form): warn and "
                              "alarm levels and the reactions of the alarms; per run", read_only=True)
    return load_limits(path)


def _values(finding: Finding, apply_at_block: int) -> list[KeyValue]:
    kv = [("quantity", finding.quantity), ("source", finding.source), ("level", finding.level),
          ("side", finding.side), ("value", repr(finding.value)), ("limit", repr(finding.limit))]
    if finding.level == "alarm":
        kv.append(("reaction", finding.reaction))
    kv.append(("apply_at_block", str(apply_at_block)))
    return [KeyValue(key=k, value=v) for k, v in kv]


class LimitMonitor:
    """The limit reports of one node (see the module doc); ``reaction_delay_blocks``: how many blocks after the
    one it was found in an alarm takes effect (1 for the dyno's own checks, 2 for the others: the block their
    report precedes on the way to the dyno and the fuel pump)."""

    def __init__(self, node, table, reaction_delay_blocks: int) -> None:
        self.node = node
        self.table = table
        self.name = node.get_fully_qualified_name()
        self.delay = int(reaction_delay_blocks)
        self.period_s = table.monitoring.diagnostics_period_s
        self._next_summary_s = -math.inf
        self._active: dict[str, Finding] = {}     # key -> the level crossed in the latest block
        self.alarms: list[Finding] = []           # every alarm entered, in order
        self.warning_changes: list[tuple[str, str]] = []   # of the last report: (key, text; '' = it ended)

    def _array(self, t_s: float, status: DiagnosticStatus) -> DiagnosticArray:
        arr = DiagnosticArray(status=[status])
        arr.header.stamp = convert.time_msg(t_s)
        return arr

    def report(self, block_index: int, t_end_s: float, findings, last: bool = False) -> list[DiagnosticArray]:
        """Messages for block ``block_index`` ending at sim time ``t_end_s`` with these findings (None = ok)."""
        out = []
        self.warning_changes = []
        apply_at = block_index + self.delay
        now = {f.key: f for f in findings if f is not None}
        for key, f in now.items():
            before = self._active.get(key)
            if before is not None and (before.level == f.level or before.level == "alarm"):
                continue
            if f.level == "alarm":
                self.alarms.append(f)
            else:
                self.warning_changes.append((key, f.text()))
            status = DiagnosticStatus(level=LEVELS[f.level], name=self.name, message=f.text(),
                                      hardware_id=HARDWARE_ID)
            status.values = [*_values(f, apply_at), KeyValue(key="block", value=str(block_index))]
            out.append(self._array(t_end_s, status))
        for key, f in self._active.items():
            if f.level == "warn" and key not in now:    # back within its levels
                self.warning_changes.append((key, ""))
                status = DiagnosticStatus(level=DiagnosticStatus.OK, name=self.name, hardware_id=HARDWARE_ID,
                                          message=f"OK: {key} back within its levels")
                status.values = [KeyValue(key="quantity", value=f.quantity), KeyValue(key="source", value=f.source),
                                 KeyValue(key="level", value="ok"), KeyValue(key="apply_at_block", value=str(apply_at)),
                                 KeyValue(key="block", value=str(block_index))]
                out.append(self._array(t_end_s, status))
        # an alarm stays latched in the summary; a warning clears when the quantity is back within its levels
        self._active = {**{k: f for k, f in self._active.items() if f.level == "alarm"}, **now}
        if block_index <= 1 or last or t_end_s >= self._next_summary_s:
            self._next_summary_s = (math.floor(t_end_s / self.period_s) + 1) * self.period_s
            out.append(self._array(t_end_s, self.summary(block_index)))
        return out

    def event(self, block_index: int, t_s: float, text: str) -> DiagnosticArray:
        """An ERROR of this node that is no limit (the emergency stop)."""
        status = DiagnosticStatus(level=DiagnosticStatus.ERROR, name=self.name, message=text, hardware_id=HARDWARE_ID,
                                  values=[KeyValue(key="block", value=str(block_index))])
        return self._array(t_s, status)

    def summary(self, block_index: int) -> DiagnosticStatus:
        worst = max(self._active.values(), key=lambda f: LEVELS[f.level], default=None)
        level = LEVELS[worst.level] if worst else DiagnosticStatus.OK
        status = DiagnosticStatus(level=level, name=self.name, hardware_id=HARDWARE_ID,
                                  message=worst.text() if worst else "ok: every limit kept")
        status.values = [KeyValue(key="block", value=str(block_index))] + [
            KeyValue(key=f.key, value=f"{f.level} {f.value!r}") for f in self._active.values()]
        return status


def warning_of(status: DiagnosticStatus) -> tuple[str, str, int] | None:
    """(key, text or '' when it ended, apply_at_block) of a limit warning or its end, None for anything else."""
    kv = {v.key: v.value for v in status.values}
    if kv.get("level") not in ("warn", "ok") or not kv.get("apply_at_block", "").isdigit():
        return None
    key = f"{status.name} {kv.get('quantity', '')}[{kv.get('source', '')}]"
    return key, (f"{status.name}: {status.message}" if kv["level"] == "warn" else ""), int(kv["apply_at_block"])


def alarm_of(status: DiagnosticStatus) -> tuple[str, int, str] | None:
    """(reaction, apply_at_block, text) of a limit alarm on /diagnostics, None for anything else."""
    if status.level != DiagnosticStatus.ERROR:
        return None
    kv = {v.key: v.value for v in status.values}
    if "reaction" not in kv or not kv.get("apply_at_block", "").isdigit():
        return None
    return kv["reaction"], int(kv["apply_at_block"]), f"{status.name}: {status.message}"


class ReactionListener:
    """Subscribes to /diagnostics and calls ``on_alarm(reaction, apply_at_block, text)`` for the limit alarms
    of the other nodes and ``on_warning(key, text, apply_at_block)`` for their warnings (text '' when one ended);
    its own node's are handled where they are found."""

    def __init__(self, node, on_alarm, on_warning=None) -> None:
        own = node.get_fully_qualified_name()

        def on_diagnostics(msg):
            for status in msg.status:
                if status.name == own:
                    continue
                alarm = alarm_of(status)
                if alarm is not None:
                    on_alarm(*alarm)
                warning = warning_of(status) if on_warning is not None else None
                if warning is not None:
                    on_warning(*warning)

        self.sub = node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, on_diagnostics, DIAGNOSTICS_QOS)
