"""EngineConfig: sections from config/engine.yaml, validation errors that name the key, a stable hash."""
import pytest
import yaml

from sim_core.config import ConfigError
from sim_core.run.engine_config import EngineConfig, config_hash, section_classes

ENGINE = "config/engine.yaml"


def test_loads_every_section_with_its_dataclass():
    from sim_core.config import CONFIG_DIR
    cfg = EngineConfig.load(CONFIG_DIR / "engine.yaml")
    classes = section_classes(CONFIG_DIR / "engine.yaml")
    assert set(cfg.sections) == set(classes)
    for name, dotted in classes.items():
        assert dotted is not None, f"section {name} names no dataclass"
        assert type(cfg[name]).__name__ == dotted.rsplit(".", 1)[1]
    assert cfg.engine.bore_m == pytest.approx(0.140)
    assert cfg.engine.swept_volume_m3 == pytest.approx(2.7709e-3, rel=1e-4)


def test_hash_is_stable_and_sensitive():
    a = EngineConfig.load()
    b = EngineConfig.load()
    assert a.hash == b.hash and len(a.hash) == 64
    c = EngineConfig.load(overrides=["engine.prechamber_diameter_m=0.045"])
    assert c.hash != a.hash
    # key order does not matter, float spelling does not matter
    assert config_hash({"a": 1.0, "b": [1, 2]}) == config_hash({"b": [1, 2], "a": 1.0})


@pytest.mark.parametrize("override, fragment", [
    ("engine.bore_m=-0.1", "engine.bore_m = -0.1"),
    ("engine.bore_m=abc", "engine.bore_m = 'abc'"),
    ("engine.throat_hole_count=0", "engine.throat_hole_count = 0"),
    ("engine.firing_order=[1,2,3,4,5,5]", "engine.firing_order"),
    ("engine.bore=0.1", "engine.bore"),
    ("nosuchsection.x=1", "nosuchsection"),
])
def test_errors_name_the_key_and_value(override, fragment):
    with pytest.raises(ConfigError) as exc:
        EngineConfig.load(overrides=[override])
    assert fragment in str(exc.value)


def test_unknown_and_missing_keys_in_file(tmp_path):
    from sim_core.config import CONFIG_DIR
    src = (CONFIG_DIR / "engine.yaml").read_text()
    p = tmp_path / "engine.yaml"
    p.write_text(src.replace("  bore_m: 0.140", "  bore_mm: 140"))
    with pytest.raises(ConfigError, match=r"unknown key engine\.bore_mm"):
        EngineConfig.load(p)
    p.write_text(src.replace("  bore_m: 0.140", ""))
    with pytest.raises(ConfigError, match=r"missing key engine\.bore_m"):
        EngineConfig.load(p)
    p.write_text(src + "\nmystery:\n  a: 1\n")
    with pytest.raises(ConfigError, match="unknown section mystery"):
        EngineConfig.load(p)
    p.write_text(src + "\nmystery:   # sim_core.nomodule.Params\n  a: 1\n")
    with pytest.raises(ConfigError, match="section mystery: cannot import sim_core.nomodule"):
        EngineConfig.load(p)


def test_round_trip_to_dict():
    cfg = EngineConfig.load()
    tree = cfg.to_dict()
    yaml.safe_dump(tree)      # plain data
    again = EngineConfig.from_tree(tree, section_classes())
    assert again.hash == cfg.hash
    assert cfg.replace("engine", bore_m=0.141).engine.bore_m == 0.141
