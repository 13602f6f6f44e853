"""The former private name of :mod:`rom.jit`, kept for code written before the move."""
from .jit import FASTMATH, njit, njit_inline, njit_parallel, njit_strict  # noqa: F401
