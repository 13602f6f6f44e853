"""The one place that chooses how physics kernels are compiled.

numba compiles the scalar kernels to machine code (cached on disk, so only the first run pays the compile
time). ``NUMBA_DISABLE_JIT=1`` runs the very same code as plain Python, for debugging.

fastmath: only the flags that reorder or fuse arithmetic (reassociation, fused multiply-add, no signed zeros,
reciprocal instead of division): they change results by round-off only. ``nnan``/``ninf`` stay off, so that
``math.isfinite`` and the NaN checks of the Newton loops keep working.

numba's cache checks only the source file of the cached function, not of the functions it calls or inlines:
after editing a kernel, delete ``rom/__pycache__/*.nbi`` and ``*.nbc``, and those of ``rom/enriched/`` (or set
``TWISTWING_NO_CACHE=1``, which also lets ``inspect_asm`` show the generated code).

Where the cache goes: numba's own choice first (``NUMBA_CACHE_DIR`` if set, else ``__pycache__`` next to the
sources, else the user's cache folder). In a read-only installation with no writable home, numba finds no
place ("no locator available") and would refuse to import the kernels; then the cache goes to a per-user
folder under the temporary directory, and if even that is not writable the kernels are compiled in memory on
every run. Either fallback is said once on stderr.
"""
import os
import sys
import tempfile

import numba

FASTMATH = {"reassoc", "contract", "nsz", "arcp"}

# numba's own thread pool for the prange kernels: fork-safe (the batch's process pools fork after threaded runs;
# GNU OpenMP aborts a forked child), not thread-safe, so rom.threaded lets one kernel run at a time per process
numba.config.THREADING_LAYER = "workqueue"
_CACHE = not os.environ.get("TWISTWING_NO_CACHE")

_noted = []


def _note(text: str) -> None:
    if not _noted:
        _noted.append(text)
        sys.stderr.write(f"twistwing: note: {text}\n")


def _fallback_cache_dir() -> str | None:
    """A writable per-user cache folder under the temporary directory, or None."""
    uid = os.getuid() if hasattr(os, "getuid") else os.getpid()
    try:
        path = os.path.join(tempfile.gettempdir(), f"twistwing-numba-cache-{uid}")  # raises if none is usable
        os.makedirs(path, mode=0o700, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=path)
        os.close(fd)
        os.unlink(probe)
    except OSError:
        return None
    return path


def _use_cache_dir(path: str) -> None:
    os.environ["NUMBA_CACHE_DIR"] = path  # also for worker processes started from here
    numba.config.CACHE_DIR = path  # numba read the environment at import


def _compile(fn, opts: dict):
    """``numba.njit(cache=True, **opts)(fn)``, falling back to another cache folder, or to no cache, instead of
    failing when numba finds no place for the cache."""
    if not _CACHE:
        return numba.njit(cache=False, **opts)(fn)
    try:
        return numba.njit(cache=True, **opts)(fn)
    except RuntimeError as exc:
        if "cannot cache" not in str(exc):
            raise
    path = _fallback_cache_dir()
    if path is not None and getattr(numba.config, "CACHE_DIR", "") != path:
        _use_cache_dir(path)
        try:
            compiled = numba.njit(cache=True, **opts)(fn)
            _note(f"the package folder is not writable, so numba caches the compiled kernels in {path} "
                  "(set NUMBA_CACHE_DIR to choose the folder)")
            return compiled
        except RuntimeError as exc:
            if "cannot cache" not in str(exc):
                raise
    _note("no writable folder for numba's cache: the kernels are compiled in memory on every run (about 20 s); "
          "set NUMBA_CACHE_DIR to a writable folder to keep them")
    return numba.njit(cache=False, **opts)(fn)


def jit_decorator(**opts):
    """A decorator like ``numba.njit(cache=True, **opts)`` with the cache fallback of the module docstring; use
    as ``@dec`` or ``@dec(...)`` (more numba options)."""
    def dec(fn=None, **kw):
        if fn is None:
            return lambda f: _compile(f, {**opts, **kw})
        return _compile(fn, {**opts, **kw})

    return dec


njit = jit_decorator(fastmath=FASTMATH, error_model="numpy")

#: for the small per-point kernels called in the inner loops: inlined into the caller (numba IR), so that the
#: compiler sees the whole loop body (no calls: vectorisable, no tuples passed through memory). numba types and
#: lowers every inlined copy anew, so the first run's compile time grows with the copies: a large kernel called
#: from several kernels (rom.model.assemble_frame) is a plain ``njit`` one, compiled once and called
njit_inline = jit_decorator(fastmath=FASTMATH, error_model="numpy", inline="always")

#: for kernels that run a ``numba.prange`` loop over independent designs on threads
njit_parallel = jit_decorator(fastmath=FASTMATH, error_model="numpy", parallel=True)

#: without fastmath: for sums whose order must not depend on how the compiler vectorises (the cycle metrics are
#: computed by one such kernel for rom.simulate and rom.simulate_many, so that both agree bitwise)
njit_strict = jit_decorator(error_model="numpy")
