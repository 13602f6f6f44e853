"""The one place that chooses how physics kernels are compiled.

numba compiles the scalar kernels to machine code (cached on disk next to the sources, so only the first
run pays the compile time). ``NUMBA_DISABLE_JIT=1`` runs the very same code as plain Python, for debugging.
"""
import numba

njit = numba.njit(cache=True, fastmath=False, error_model="numpy")
