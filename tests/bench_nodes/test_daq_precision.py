"""The DAQ channels travel as float32: docs/interfaces.md states, per channel of the sim driver, its full scale,
the float32 step there and a 16-bit ADC's step over that range. The table must name every channel with its
unit, its steps must be what float32 and 16 bits give, and the sim driver's channels of a full-load run must
stay inside the full scales, where the float32 rounding error is at most half the stated step."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from sim_core.measures import daq_channels

ROOT = Path(__file__).resolve().parents[2]


def precision_table() -> dict[str, tuple[str, float, str, str]]:
    """channel name -> (unit, full scale, float32 step text, 16-bit step text) from docs/interfaces.md."""
    text = (ROOT / "docs" / "interfaces.md").read_text()
    section = text.split("## DAQ channel precision", 1)[1].split("\n## ", 1)[0]
    out = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 5 or not cells[0].startswith("`"):
            continue
        for name in re.findall(r"`([^`]+)`", cells[0]):
            names = [name.replace("<i>", str(i)) for i in range(1, 7)] if "<i>" in name else [name]
            for n in names:
                out[n] = (cells[1], float(cells[2]), cells[3], cells[4])
    return out


def test_the_table_names_every_channel_with_its_unit_and_the_steps_of_float32_and_16_bits():
    table = precision_table()
    units = {**{n: "bar" for n in daq_channels.CRANK_NAMES}, **dict(zip(daq_channels.TIME_NAMES, daq_channels.TIME_UNITS))}
    assert set(table) == set(units)
    for name, (unit, full_scale, f32, adc16) in table.items():
        assert unit == units[name], name
        step = float(np.spacing(np.float32(full_scale)))
        assert f32 == f"{step:.2g}", name
        assert adc16 == f"{full_scale / 65536:.2g}", name
        assert step < full_scale / 65536 / 100, name      # float32 resolves 100x finer than 16 bits


def test_a_full_load_run_stays_inside_the_full_scales_and_float32_keeps_the_stated_step():
    from sim_core.run.scenario_config import load_scenario
    from sim_core.run.scenarios import build_plant

    loaded = load_scenario(ROOT / "config/scenarios/steady.yaml",
                           ["speed_rpm=1180", "load_pct=100", "block_deg=60", "record_cycles=1"])
    plant = build_plant(loaded.engine, loaded.scenario)
    plant.c.dyno.hold_speed(1180.0 * np.pi / 30.0)
    table = precision_table()
    prev_t = None
    n_blocks = 0
    for _ in range(2 * 12):                   # two engine cycles of 60-degree blocks
        b = plant.step()
        t0 = float(b.shaft.time_s[0]) if prev_t is None else prev_t
        for ch in (daq_channels.crank_channels(b.shaft, b.cylinders, b.air),
                   daq_channels.time_channels(b.shaft, b.pump, b.air, b.cylinders, t0)):
            for name, values in zip(ch.names, ch.values):
                full_scale = table[name][1]
                assert np.all(np.abs(values) <= full_scale), (name, float(np.abs(values).max()))
                err = np.abs(values.astype(np.float32).astype(np.float64) - values)
                assert np.all(err <= 0.5 * float(np.spacing(np.float32(full_scale)))), name
        prev_t = float(b.shaft.time_s[-1])
        n_blocks += 1
    assert n_blocks == 24
