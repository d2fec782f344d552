"""Physical units through pint: one registry, conversions refused with the channel named.

Unit strings are what files carry (``bar``, ``kPa``, ``N m``, ``rpm``, ``kg/h``, ``degC``). Note that pint
treats a revolution as 2 pi rad, so ``rpm`` and ``1/min`` are *not* the same unit: write speeds as ``rpm``.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from bench_labdata.errors import LabDataError

DIMENSIONLESS = ("", "-", "1")


@lru_cache(maxsize=1)
def registry():
    import pint

    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def parse(unit: str, where: str):
    """The pint unit of ``unit``; ``where`` names the channel for the error."""
    if unit is None:
        raise LabDataError(f"{where}: no unit given")
    text = unit.strip()
    if text in DIMENSIONLESS:
        return registry().dimensionless
    try:
        return registry().Unit(text)
    except Exception as exc:  # pint raises several types (UndefinedUnitError, DefinitionSyntaxError, ...)
        raise LabDataError(f"{where}: unit {unit!r} is not a known unit ({exc.__class__.__name__})") from None


def same_unit(a: str, b: str, where: str) -> bool:
    """True when ``a`` and ``b`` name the same unit (``N m`` == ``N*m``), after parsing both."""
    ua, ub = parse(a, where), parse(b, where)
    if ua == ub:
        return True
    q = registry().Quantity
    try:
        return q(1.0, ua).to(ub).magnitude == 1.0 and q(0.0, ua).to(ub).magnitude == 0.0
    except Exception:
        return False


def convert(values: np.ndarray, from_unit: str, to_unit: str, where: str) -> np.ndarray:
    """``values`` in ``from_unit`` expressed in ``to_unit``; incompatible units are refused naming ``where``."""
    ua, ub = parse(from_unit, where), parse(to_unit, where)
    if ua == ub:
        return np.asarray(values, dtype=float)
    q = registry().Quantity
    try:
        return np.asarray(q(np.asarray(values, dtype=float), ua).to(ub).magnitude, dtype=float)
    except Exception:
        raise LabDataError(f"{where}: unit {from_unit!r} cannot be converted to {to_unit!r} "
                           f"(dimensions {ua.dimensionality} vs {ub.dimensionality})") from None
