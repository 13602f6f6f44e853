"""The one place that chooses how physics kernels are compiled.

numba compiles the scalar kernels to machine code, cached on disk so that only the first run pays the compile
time. ``NUMBA_DISABLE_JIT=1`` runs the very same code as plain Python, for debugging.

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

_OPTIONS = dict(fastmath=False, error_model="numpy")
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


#: the kernels' decorator: ``@njit``
njit = jit_decorator(**_OPTIONS)
