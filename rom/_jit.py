"""The former private name of :mod:`rom.jit`, kept for code written before the move."""
from .jit import njit  # noqa: F401
