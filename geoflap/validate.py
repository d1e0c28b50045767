"""Checks of user-supplied options, with errors that name the value and what is allowed."""

from __future__ import annotations

import numbers


def check_int(value: object, name: str, low: int) -> int:
    """``value`` as an ``int`` if it is an integer (not a bool) ``>= low``; else a
    ``ValueError`` naming ``name``, the bound and the value."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    return int(value)
