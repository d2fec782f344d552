"""Load one component section of config/engine.yaml into its dataclass (without the other sections)."""
from sim_core.config import CONFIG_DIR, from_dict, read_yaml


def section(name, cls):
    return from_dict(cls, read_yaml(CONFIG_DIR / "engine.yaml")[name], name)


def read_yaml_section(name):
    """The raw mapping of one section of config/engine.yaml (to build variants of it)."""
    return dict(read_yaml(CONFIG_DIR / "engine.yaml")[name])
