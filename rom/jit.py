"""The one place that chooses how physics kernels are compiled.

numba compiles the scalar kernels to machine code (cached on disk next to the sources, so only the first
run pays the compile time). ``NUMBA_DISABLE_JIT=1`` runs the very same code as plain Python, for debugging.

fastmath: only the flags that reorder or fuse arithmetic (reassociation, fused multiply-add, no signed zeros,
reciprocal instead of division): they change results by round-off only. ``nnan``/``ninf`` stay off, so that
``math.isfinite`` and the NaN checks of the Newton loops keep working.

numba's cache checks only the source file of the cached function, not of the functions it calls or inlines:
after editing a kernel, delete ``rom/__pycache__/*.nbi`` and ``*.nbc`` (or set ``TWISTWING_NO_CACHE=1``, which
also lets ``inspect_asm`` show the generated code).
"""
import os

import numba

FASTMATH = {"reassoc", "contract", "nsz", "arcp"}

# numba's own thread pool for the prange kernels: fork-safe (the batch's process pools fork after threaded runs;
# GNU OpenMP aborts a forked child), not thread-safe, so rom.threaded lets one kernel run at a time per process
numba.config.THREADING_LAYER = "workqueue"
_CACHE = not os.environ.get("TWISTWING_NO_CACHE")

njit = numba.njit(cache=_CACHE, fastmath=FASTMATH, error_model="numpy")

#: for the small per-point kernels called in the inner loops: inlined into the caller (numba IR), so that the
#: compiler sees the whole loop body (no calls: vectorisable, no tuples passed through memory)
njit_inline = numba.njit(cache=_CACHE, fastmath=FASTMATH, error_model="numpy", inline="always")

#: for kernels that run a ``numba.prange`` loop over independent designs on threads
njit_parallel = numba.njit(cache=_CACHE, fastmath=FASTMATH, error_model="numpy", parallel=True)

#: without fastmath: for sums whose order must not depend on how the compiler vectorises (the cycle metrics are
#: computed by one such kernel for rom.simulate and rom.simulate_many, so that both agree bitwise)
njit_strict = numba.njit(cache=_CACHE, error_model="numpy")
