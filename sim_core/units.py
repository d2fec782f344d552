"""Unit conversions used across the components (one definition each)."""
from __future__ import annotations

import math

RPM_PER_RAD_S = 30.0 / math.pi  # engine or turbocharger speed: rpm per rad/s
