"""``example_sine``: a synthetic test-bed sensor, to show the DAQ driver contract end to end (docs/daq.md).

Time channel ``example_p_bar`` [bar]: offset + amplitude sin(2 pi f t), sampled at ``rate_hz`` on the sim
clock; crank channel ``example_tdc_marker`` [-]: 1 at each engine-cycle start, else 0, one sample per
degree of the block the daq node hands over. Parameters (optional YAML ``file``): offset_bar, amplitude_bar,
frequency_hz, rate_hz. The driver keeps no thread: read() is called on the daq node's executor once per
block, with the sim time at the end of the block, and returns every sample due since the last call.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

# the bench's channel block type (the daq node publishes what read() returns)
from sim_core.measures.daq_channels import Channels

DEFAULTS = {"offset_bar": 1.0, "amplitude_bar": 0.25, "frequency_hz": 7.0, "rate_hz": 1000.0}


class SineDriver:
    name = "example_sine"

    def __init__(self) -> None:
        self.params = dict(DEFAULTS)
        self._t_next = None

    def configure(self, params: dict) -> None:
        """Called by the daq node at start (``file``) and again at the initial block (``start_time_s``)."""
        file = params.get("file") or ""
        if file:
            import yaml

            path = Path(file)
            if not path.is_file():
                raise ValueError(f"daq driver example_sine: parameter file = {file!r}: no such file")
            data = yaml.safe_load(path.read_text()) or {}
            unknown = sorted(set(data) - set(DEFAULTS))
            if unknown:
                raise ValueError(f"daq driver example_sine: {path}: {unknown[0]}: unknown key (known: {', '.join(DEFAULTS)})")
            self.params.update({k: float(v) for k, v in data.items()})
        if "start_time_s" in params:
            rate = self.params["rate_hz"]
            self._t_next = math.ceil(float(params["start_time_s"]) * rate) / rate

    def start(self) -> None:
        pass

    def read(self, sim_time_s: float, physical: dict | None) -> list[tuple[str, Channels]]:
        out = []
        rate = self.params["rate_hz"]
        if self._t_next is not None and sim_time_s >= self._t_next:
            n = int(math.floor((sim_time_s - self._t_next) * rate + 1e-9)) + 1
            t = self._t_next + np.arange(n) / rate
            p = self.params["offset_bar"] + self.params["amplitude_bar"] * np.sin(2 * math.pi * self.params["frequency_hz"] * t)
            out.append(("time", Channels(("example_p_bar",), ("bar",), t, p[None, :])))
            self._t_next = t[-1] + 1.0 / rate
        if physical is not None:
            theta = physical["shaft"].crank_angle_deg
            marker = (np.mod(theta, 720.0) == 0.0).astype(float)
            out.append(("crank", Channels(("example_tdc_marker",), ("",), theta, marker[None, :])))
        return out

    def stop(self) -> None:
        pass
