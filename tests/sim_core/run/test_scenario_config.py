"""Scenario files and the --set naming scheme (scenario keys bare, engine parameters as section.key)."""
import pytest

from sim_core.config import CONFIG_DIR, ConfigError
from sim_core.run.engine_config import section_classes
from sim_core.run.scenario_config import SCENARIO_KEYS, load_scenario

STEADY = CONFIG_DIR / "scenarios" / "steady.yaml"
RAMP = CONFIG_DIR / "scenarios" / "load_ramp.yaml"


def test_defaults_of_the_shipped_scenarios():
    s = load_scenario(STEADY).scenario
    assert (s.kind, s.speed_rpm, s.load_pct) == ("steady", 1180.0, 75.0)
    r = load_scenario(RAMP).scenario
    assert (r.kind, r.speed_rpm, r.load_pct, r.target_load_pct, r.ramp_time_s) == ("load_ramp", 1180, 10, 75, 0.2)
    assert r.transient_cycles >= 65


def test_set_reaches_scenario_and_nested_engine_keys():
    ls = load_scenario(STEADY, ["speed_rpm=1250", "load_pct=100", "engine.prechamber_diameter_m=0.045",
                                "block_deg=1"])
    assert ls.scenario.speed_rpm == 1250 and ls.scenario.load_pct == 100 and ls.scenario.block_deg == 1
    assert ls.engine.engine.prechamber_diameter_m == 0.045
    base = load_scenario(STEADY)
    assert ls.hash != base.hash and ls.engine_hash != base.engine_hash
    assert load_scenario(STEADY).hash == base.hash


def _float_leaves(tree, prefix=""):
    """(dotted key, value) of every float in a resolved engine tree, nested sections included."""
    for key, value in tree.items():
        if isinstance(value, dict):
            yield from _float_leaves(value, f"{prefix}{key}.")
        elif isinstance(value, float):
            yield f"{prefix}{key}", value


def _get(engine, dotted):
    section, *rest = dotted.split(".")
    obj = engine[section]
    for part in rest:
        obj = getattr(obj, part)
    return obj


def _changed_value(value):
    """A value near ``value`` but different from it (a no-op --set would leave the old one)."""
    return value * 1.01 if value != 0.0 else 1.0e-3


def test_set_changes_every_float_engine_key():
    """Every float of every engine section (nested ones and those left at their dataclass default too)
    takes a value different from the one it has: a --set that did nothing would leave the old value."""
    base = load_scenario(STEADY)
    leaves = list(_float_leaves(base.engine.to_dict()))
    assert len(leaves) > 100
    for key, value in leaves:
        new = _changed_value(value)
        try:
            ls = load_scenario(STEADY, [f"{key}={new!r}"])
        except ConfigError:        # outside the field's bounds: the other side must be accepted
            new = value * 0.99
            ls = load_scenario(STEADY, [f"{key}={new!r}"])
        assert _get(ls.engine, key) == new != value, key
        assert ls.engine_hash != base.engine_hash, key
    # nothing else moved: the overridden tree differs from the base in exactly that key
    ls = load_scenario(STEADY, ["friction.c_skirt=7.6"])
    diff = [k for (k, v), (_, w) in zip(_float_leaves(base.engine.to_dict()), _float_leaves(ls.engine.to_dict()))
            if v != w]
    assert diff == ["friction.c_skirt"]


def test_set_changes_every_scenario_key():
    """Every scenario key of both shipped scenarios, including the ramp keys, takes a new value by --set."""
    new_values = {"kind": "load_ramp", "speed_rpm": 1250.0, "load_pct": 50.0, "block_deg": 5, "min_cycles": 7,
                  "max_cycles": 150, "tolerance": 2.0e-3, "converged_cycles": 4, "torque_gain": 0.5,
                  "torque_control_every": 3, "target_load_pct": 60.0, "target_load_speed_rpm": 1300.0,
                  "ramp_time_s": 0.5, "ramp_start_cycle": 3, "transient_cycles": 12, "record_cycles": 1,
                  "engine_file": str(CONFIG_DIR / "engine.yaml")}
    assert set(new_values) == set(SCENARIO_KEYS)
    for path in (STEADY, RAMP):
        base = load_scenario(path).scenario
        for key, value in new_values.items():
            if key == "kind" and base.kind == "load_ramp":
                value = "steady"
            assert getattr(base, key) != value, (path.name, key)
            got = load_scenario(path, [f"{key}={value}"]).scenario
            assert getattr(got, key) == value, (path.name, key)


def test_set_of_the_ramp_keys_reaches_the_ramp():
    """--set of the ramp keys changes the load ramp the plant runs: its brake setting and timing."""
    from sim_core.run import scenarios
    base = load_scenario(RAMP)
    ls = load_scenario(RAMP, ["target_load_pct=50", "target_load_speed_rpm=1300", "ramp_time_s=0.5",
                              "ramp_start_cycle=2", "transient_cycles=3"])
    s = ls.scenario
    assert (s.target_load_pct, s.load_speed_rpm, s.ramp_time_s, s.ramp_start_cycle, s.transient_cycles) == \
        (50.0, 1300.0, 0.5, 2, 3)
    assert ls.hash != base.hash and ls.engine_hash == base.engine_hash
    # the command the plant (and bench up, through the LoadRamp action) ramps with, after a steady state
    # at 1200 rpm that ended at sim time 3 s: starts 2 cycles of 0.1 s later, lasts 0.5 s, refers to 1300 rpm
    from types import SimpleNamespace
    plant = SimpleNamespace(cycles=[{"speed_rpm": 1200.0}], c=SimpleNamespace(dyno=SimpleNamespace(time=3.0)))
    cmd = scenarios.ramp_command(plant, s)
    assert cmd == scenarios.RampCommand(50.0, 0.5, pytest.approx(3.0 + 2 * 0.1), 1300.0)
    default = scenarios.ramp_command(plant, base.scenario)
    assert (default.target_load_pct, default.duration_s, default.reference_speed_rpm) == (75.0, 0.2, 1180.0)
    assert default.start_time_s == pytest.approx(3.0 + 1 * 0.1)


@pytest.mark.parametrize("override, fragment", [
    ("speed_rpm=fast", "speed_rpm = 'fast'"),
    ("speed_rpm=99999", "speed_rpm = 99999"),
    ("load_pct=-5", "load_pct = -5"),
    ("block_deg=7", "block_deg = 7"),
    ("kind=sweep", "kind = 'sweep'"),
    ("sped_rpm=1000", "sped_rpm"),
    ("engine.prechamber_diameter=0.04", "engine.prechamber_diameter"),
    ("engine.prechamber_diameter_m=-1", "engine.prechamber_diameter_m = -1"),
    ("dyno.inertia_kg_m2=0", "dyno.inertia_kg_m2 = 0"),
    ("novalue", "expected key=value"),
])
def test_bad_overrides_name_the_key(override, fragment):
    with pytest.raises(ConfigError) as exc:
        load_scenario(STEADY, [override])
    assert fragment in str(exc.value)


def test_scenario_keys_and_engine_sections_cannot_collide():
    assert not set(SCENARIO_KEYS) & set(section_classes())


def test_scenario_file_may_carry_engine_sections(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("kind: steady\nspeed_rpm: 1000\nload_pct: 50\nengine:\n  prechamber_diameter_m: 0.04\n")
    ls = load_scenario(p)
    assert ls.engine.engine.prechamber_diameter_m == 0.04 and ls.engine.engine.bore_m == 0.14
    p.write_text("kind: steady\nspeed_rpm: 1000\nload_pct: 50\nengine:\n  prechamber_diam: 0.04\n")
    with pytest.raises(ConfigError, match=r"unknown key engine\.prechamber_diam"):
        load_scenario(p)
    p.write_text("kind: steady\nspeed_rpm: 1000\nload_pct: 50\nbogus: 1\n")
    with pytest.raises(ConfigError, match="unknown key bogus"):
        load_scenario(p)
    p.write_text("kind: steady\nload_pct: 50\n")
    with pytest.raises(ConfigError, match="missing key speed_rpm"):
        load_scenario(p)


def test_exponent_floats_are_numbers():
    ls = load_scenario(STEADY, ["combustion.main_k2=1e7", "heat_transfer.c_radiation=1e-8"])
    assert ls.engine.combustion.main_k2 == 1e7 and ls.engine.heat_transfer.c_radiation == 1e-8


def test_set_reaches_doubly_nested_keys_and_rejects_unknown_ones():
    ls = load_scenario(STEADY, ["turbocharger.compressor.eta_max=0.75"])
    assert ls.engine.turbocharger.compressor.eta_max == 0.75
    with pytest.raises(ConfigError, match=r"turbocharger\.compressor\.eta_maxx"):
        load_scenario(STEADY, ["turbocharger.compressor.eta_maxx=0.75"])
    with pytest.raises(ConfigError, match=r"turbocharger\.compressor\.eta_max = 'high'"):
        load_scenario(STEADY, ["turbocharger.compressor.eta_max=high"])
