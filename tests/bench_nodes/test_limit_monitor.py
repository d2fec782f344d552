"""bench_nodes.limit_monitor without a graph: a warning is reported once per entry into its level, an alarm
carries its reaction and the block it applies from, the summary follows simulated time (never the wall clock)
and keeps an alarm latched; alarm_of reads an alarm back from a DiagnosticStatus and ignores the rest."""
from diagnostic_msgs.msg import DiagnosticStatus

from bench_nodes import limits
from bench_nodes.limit_monitor import LimitMonitor, alarm_of


class _Node:
    def get_fully_qualified_name(self):
        return "/cylinder_2"


def _statuses(msgs):
    return [s for m in msgs for s in m.status]


def test_warn_once_alarm_with_reaction_and_summaries_on_sim_time():
    table = limits.load_limits()
    mon = LimitMonitor(_Node(), table, reaction_delay_blocks=2)
    lim = limits.Limit(warn_high=10.0, alarm_high=20.0, reaction="fuel_cut")
    first = _statuses(mon.report(1, 0.10, [limits.check("q", lim, [1.0])]))
    assert [(s.level, s.message) for s in first] == [(DiagnosticStatus.OK, "ok: every limit kept")]
    # within the period: nothing; then a warning, reported once while it lasts
    assert mon.report(2, 0.20, [None]) == []
    warn = _statuses(mon.report(3, 0.30, [limits.check("q", lim, [12.0])]))
    assert [s.level for s in warn] == [DiagnosticStatus.WARN] and "q = 12 above the warn level 10" in warn[0].message
    assert mon.report(4, 0.40, [limits.check("q", lim, [13.0])]) == []
    # the period boundary (1 s of sim time) brings the summary, WARN while the warning lasts
    summary = _statuses(mon.report(5, 1.02, [limits.check("q", lim, [13.0])]))
    assert [s.level for s in summary] == [DiagnosticStatus.WARN]
    alarm = _statuses(mon.report(6, 1.10, [limits.check("q", lim, [25.0])]))
    assert [s.level for s in alarm] == [DiagnosticStatus.ERROR] and alarm[0].name == "/cylinder_2"
    kv = {v.key: v.value for v in alarm[0].values}
    assert (kv["reaction"], kv["apply_at_block"], kv["block"], kv["value"]) == ("fuel_cut", "8", "6", "25.0")
    assert alarm_of(alarm[0]) == ("fuel_cut", 8, "/cylinder_2: " + alarm[0].message)
    assert [f.quantity for f in mon.alarms] == ["q"]
    # back within the levels: the alarm stays latched in the summary (the last block sends one)
    last = _statuses(mon.report(7, 1.20, [None], last=True))
    assert [s.level for s in last] == [DiagnosticStatus.ERROR]
    assert alarm_of(last[0]) is None and alarm_of(summary[0]) is None and alarm_of(first[0]) is None
    # the same blocks give the same messages (nothing from the wall clock)
    again = LimitMonitor(_Node(), table, reaction_delay_blocks=2)
    assert _statuses(again.report(1, 0.10, [None])) == first


def test_a_warning_and_its_end_are_reported_for_the_bench_status():
    from bench_nodes.limit_monitor import warning_of

    mon = LimitMonitor(_Node(), limits.load_limits(), reaction_delay_blocks=2)
    lim = limits.Limit(warn_high=10.0, alarm_high=20.0)
    mon.report(1, 0.1, [None])
    warn = _statuses(mon.report(2, 0.2, [limits.check("q", lim, [11.0], "cylinder 2")]))
    assert mon.warning_changes == [("q[cylinder 2]", warn[0].message)]
    key, text, at = warning_of(warn[0])
    assert (key, at) == ("/cylinder_2 q[cylinder 2]", 4) and text == "/cylinder_2: " + warn[0].message
    ended = _statuses(mon.report(3, 0.3, [limits.check("q", lim, [9.0], "cylinder 2")]))
    assert [s.level for s in ended] == [DiagnosticStatus.OK] and "back within its levels" in ended[0].message
    assert warning_of(ended[0]) == ("/cylinder_2 q[cylinder 2]", "", 5)
    assert mon.warning_changes == [("q[cylinder 2]", "")]
    assert mon.report(4, 0.4, [None]) == [] and mon.warning_changes == []
    assert warning_of(_statuses(mon.report(5, 1.0, [None]))[0]) is None   # a summary is no warning
