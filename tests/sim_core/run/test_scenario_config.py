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


def test_every_engine_section_reachable_by_set():
    base = load_scenario(STEADY).engine.to_dict()
    for section, fields in base.items():
        for key, value in fields.items():
            if isinstance(value, float):
                ls = load_scenario(STEADY, [f"{section}.{key}={value!r}"])
                assert getattr(ls.engine[section], key) == value
                break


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


def test_set_reaches_fields_left_at_their_default():
    import dataclasses
    ls = load_scenario(STEADY)
    for section in ls.engine.sections:
        obj = ls.engine[section]
        for f in dataclasses.fields(obj):
            if f.default is not dataclasses.MISSING and isinstance(getattr(obj, f.name), float):
                v = getattr(obj, f.name)
                again = load_scenario(STEADY, [f"{section}.{f.name}={v!r}"])
                assert getattr(again.engine[section], f.name) == v
                return
    pytest.skip("no defaulted float field")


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
