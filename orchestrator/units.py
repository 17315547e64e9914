"""Conversion of suffixed scenario keys (``_deg``, ``_kt``, ``_ft``) to the SI values the FMUs take."""

from __future__ import annotations

import math

from enoise.constants import FOOT, KNOT

__all__ = ["SUFFIX_FACTORS", "SUFFIX_SI_UNITS", "to_si", "suffix_unit_problem"]

#: Suffix -> factor to SI: degree -> rad, knot -> m/s (1 kt = 1852 m / 3600 s), foot -> m
#: (international foot, 0.3048 m exactly).
SUFFIX_FACTORS: dict[str, float] = {
    "_deg": math.pi / 180.0,
    "_kt": KNOT,
    "_ft": FOOT,
}


#: Suffix -> the SI unit of the quantities it may be used for (a ``_deg`` key sets a variable
#: in rad, ``_kt`` one in m/s, ``_ft`` one in m).
SUFFIX_SI_UNITS: dict[str, str] = {"_deg": "rad", "_kt": "m/s", "_ft": "m"}


def suffix_unit_problem(key: str, suffix: str, si_name: str, unit: str | None) -> str | None:
    """Why the suffixed ``key`` cannot set the variable ``si_name`` declared in ``unit``, or None.

    ``("t_max_deg", "_deg", "t_max", "s")`` -> a message naming the key, the unit the suffix
    converts to (rad) and the unit the variable has (s).
    """
    expected = SUFFIX_SI_UNITS[suffix]
    if (unit or "") == expected:
        return None
    return (f"'{key}': the suffix '{suffix}' converts to {expected}, but '{si_name}' is in "
            f"{unit or 'no unit'}; give '{si_name}' in {unit or 'its own unit'} without a suffix")


def to_si(name: str, value: float) -> tuple[str, float] | None:
    """``("theta_climb_deg", 10)`` -> ``("theta_climb", 0.1745...)``; None if no known suffix."""
    for suffix, factor in SUFFIX_FACTORS.items():
        if name.endswith(suffix) and len(name) > len(suffix):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                return None
            return name[: -len(suffix)], float(value) * factor
    return None
