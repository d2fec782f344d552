"""The one error type of lab-data handling: a ConfigError, so the CLI exits 2 with its message."""
from __future__ import annotations

from sim_core.config import ConfigError


class LabDataError(ConfigError):
    """Bad lab data or channel map; the message names the file, the channel and the position."""


class GasExchangeError(LabDataError):
    """A cycle's port and cylinder pressures the gas-exchange analysis cannot integrate (the mass falls to zero,
    the trapped mass does not converge): the cycle's own data, so the analysis falls back to the air flow."""
