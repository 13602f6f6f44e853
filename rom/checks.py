"""Validation of parameter values, shared by rom and the packages built on it.

Each helper checks one value before any computation and raises :class:`ParameterError` naming the owner
(dataclass or function), the parameter, the value and the allowed range; it returns the value converted
(``float`` or ``int``).
"""
from __future__ import annotations

import math

import numpy as np


class ParameterError(ValueError):
    """A parameter has a non-physical or unsupported value."""


def finite(owner: str, name: str, value) -> float:
    """``value`` as a finite float."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{owner}.{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ParameterError(f"{owner}.{name} must be finite, got {value!r}")
    return v


def positive(owner: str, name: str, value) -> float:
    """``value`` as a finite float > 0."""
    v = finite(owner, name, value)
    if v <= 0.0:
        raise ParameterError(f"{owner}.{name} must be > 0, got {value!r}")
    return v


def nonnegative(owner: str, name: str, value) -> float:
    """``value`` as a finite float >= 0."""
    v = finite(owner, name, value)
    if v < 0.0:
        raise ParameterError(f"{owner}.{name} must be >= 0, got {value!r}")
    return v


def integer(owner: str, name: str, value, lo: int, hi: int | None = None) -> int:
    """``value`` as an int in lo..hi (``hi`` None: no upper bound); bools are refused."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ParameterError(f"{owner}.{name} must be an integer, got {value!r}")
    if value < lo or (hi is not None and value > hi):
        rng = f">= {lo}" if hi is None else f"in {lo}..{hi}"
        raise ParameterError(f"{owner}.{name} must be {rng}, got {value!r}")
    return int(value)
