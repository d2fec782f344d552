"""A tiny study for the bench_studies tests: steady points of two engine cycles each (a fraction of a second)."""
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
TINY_SET = {"min_cycles": 2, "max_cycles": 2, "converged_cycles": 1, "record_cycles": 2}


def write_tiny_spec(path: Path, grid: dict | None = None, figures=("irreversibility", "trends"), **extra) -> Path:
    """A study file at ``path``: the steady scenario, two cycles per point, swept over ``grid``."""
    data = {"name": "tiny", "title": "tiny test study", "scenario": str(ROOT / "config/scenarios/steady.yaml"),
            "set": dict(TINY_SET), "grid": grid or {"load_pct": [50, 75], "engine.prechamber_diameter_m": [0.043578,
                                                                                                          0.05]},
            "figures": list(figures), **extra}
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path
