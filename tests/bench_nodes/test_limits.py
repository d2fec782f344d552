"""bench_nodes.limits: config/limits.yaml loads into the typed table; a bad field is refused naming it and its
value; the checks give the level crossed (alarm over warn), the side, the value and the reaction."""
import math

import numpy as np
import pytest
import yaml

from bench_nodes import limits
from sim_core.config import ConfigError


def _write(tmp_path, edit):
    data = yaml.safe_load(limits.DEFAULT_PATH.read_text())
    edit(data)
    path = tmp_path / "limits.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_the_shipped_table_loads_with_every_quantity():
    table = limits.load_limits()
    assert table.engine_overspeed_rpm.alarm_high > table.engine_overspeed_rpm.warn_high
    assert table.engine_stall_rpm.alarm_low < table.engine_stall_rpm.warn_low
    assert table.nonfinite.reaction == "stop"
    assert "speed_rpm" in table.daq_channels and table.monitoring.diagnostics_period_s == 1.0
    for name in ("main_pmax_bar", "pre_pmax_bar", "exhaust_t_k", "tc_speed_rpm", "brake_fill", "brake_lever"):
        assert getattr(table, name).reaction in limits.REACTIONS, name


@pytest.mark.parametrize("edit, named", [
    (lambda d: d["main_pmax_bar"].update(reaction="explode"), "main_pmax_bar.reaction = 'explode'"),
    (lambda d: d["engine_overspeed_rpm"].update(warn_high=2000.0), "engine_overspeed_rpm.alarm_high = 1950.0"),
    (lambda d: d["tc_speed_rpm"].update(alarm_high="fast"), "tc_speed_rpm.alarm_high = 'fast'"),
    (lambda d: d["exhaust_t_k"].update(alarm_high=math.nan), "exhaust_t_k.alarm_high = nan"),
    (lambda d: d.update(brake_fill={"reaction": "hold"}), "brake_fill: no level given"),
    (lambda d: d.pop("engine_stall_rpm"), "missing key engine_stall_rpm"),
    (lambda d: d.update(overspeed=1), "unknown key overspeed"),
    (lambda d: d["daq_channels"]["boost_bar"].update(warn_high=-1.0, warn_low=0.5),
     "daq_channels.boost_bar.warn_high = -1.0"),
    (lambda d: d["monitoring"].update(diagnostics_period_s=0.0), "monitoring.diagnostics_period_s = 0.0"),
])
def test_a_bad_field_is_refused_naming_the_field_and_the_value(tmp_path, edit, named):
    path = _write(tmp_path, edit)
    with pytest.raises(ConfigError) as err:
        limits.load_limits(path)
    assert named in str(err.value) and str(path) in str(err.value)


def test_alarm_wins_over_warn_high_and_low_sides_and_the_reaction():
    lim = limits.Limit(warn_high=10.0, alarm_high=20.0, warn_low=2.0, alarm_low=1.0, reaction="fuel_cut")
    assert limits.check("x", lim, [3.0, 9.9]) is None
    warn = limits.check("x", lim, [3.0, 15.0, 4.0], source="cylinder 2")
    assert (warn.level, warn.side, warn.value, warn.limit, warn.reaction) == ("warn", "high", 15.0, 10.0, "")
    assert "x (cylinder 2) = 15 above the warn level 10" in warn.text()
    alarm = limits.check("x", lim, np.array([25.0, 1.5]))
    assert (alarm.level, alarm.side, alarm.value, alarm.limit, alarm.reaction) == ("alarm", "high", 25.0, 20.0,
                                                                                   "fuel_cut")
    low = limits.check("x", lim, [0.5, 5.0])
    assert (low.level, low.side, low.value) == ("alarm", "low", 0.5)
    assert limits.check("x", lim, [1.5]).level == "warn"
    assert limits.check("x", lim, [math.nan, 5.0]) is None   # NaN is the nonfinite check's


def test_nonfinite_names_the_fields_and_worst_takes_the_strongest_reaction():
    table = limits.load_limits()
    arrays = {"p_pa": np.array([1.0, np.nan]), "t_k": np.array([1.0, 2.0]), "q": np.array([np.inf]),
              "cycle": np.array([1, 2])}
    found = limits.nonfinite(table, "/cylinder_1/state", arrays)
    assert found.level == "alarm" and found.source == "p_pa, q" and found.reaction == "stop"
    assert "not finite" in found.text()
    assert limits.nonfinite(table, "t", {"t_k": np.ones(3)}) is None
    hold = limits.Finding("a", "alarm", "high", 2.0, 1.0, "hold")
    cut = limits.Finding("b", "alarm", "high", 2.0, 1.0, "fuel_cut")
    warn = limits.Finding("c", "warn", "high", 2.0, 1.0, "")
    assert limits.worst([None, warn, hold, cut]) is cut
    assert limits.worst([None, warn]) is warn and limits.worst([None]) is None
