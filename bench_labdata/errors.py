"""The one error type of lab-data handling: a ConfigError, so the CLI exits 2 with its message."""
from __future__ import annotations

from sim_core.config import ConfigError


class LabDataError(ConfigError):
    """Bad lab data or channel map; the message names the file, the channel and the position."""
