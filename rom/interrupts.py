"""Ctrl-C is never a failure: helpers that keep a KeyboardInterrupt a KeyboardInterrupt.

No physics here. A foreign solver that calls back into Python (Exudyn's user functions, its solvers checking
for signals) turns a Ctrl-C into its own error, which a caller catching "solver failed" would swallow.
:func:`foreign_call` records the SIGINT itself and raises KeyboardInterrupt after the foreign call, whatever
the call raised or returned. Process-pool workers use :func:`worker_initializer`: they ignore SIGINT (the
parent handles it and stops the pool) and die with their parent (Linux: ``PR_SET_PDEATHSIG``; elsewhere a
watchdog thread polling the parent's pid).
"""
from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading


@contextlib.contextmanager
def foreign_call():
    """``with foreign_call(): solver.Solve(...)``: a Ctrl-C during the call raises KeyboardInterrupt after it.

    The SIGINT handler is installed only in the main thread (elsewhere Python cannot install one); the previous
    handler is restored on exit.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    hit = []
    previous = signal.getsignal(signal.SIGINT)

    def handler(signum, frame):
        hit.append(signum)
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, handler)
    try:
        yield
    except BaseException:
        if hit:
            raise KeyboardInterrupt from None
        raise
    finally:
        signal.signal(signal.SIGINT, previous)
    if hit:
        raise KeyboardInterrupt


def interrupted(exc: BaseException) -> bool:
    """True if ``exc`` is, or was caused by, a KeyboardInterrupt (a foreign error wrapping Ctrl-C)."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


_PR_SET_PDEATHSIG = 1


def _die_with_parent(parent: int) -> None:
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            if libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0:
                if os.getppid() != parent:  # the parent died before prctl: nobody will send the signal
                    os._exit(1)
                return
        except (OSError, AttributeError):
            pass

    def watch():  # elsewhere: poll the parent's pid
        import time

        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True, name="parent-watchdog").start()


def worker_initializer(parent: int) -> None:
    """Initializer of pool workers: ignore SIGINT (the parent stops the pool) and die with the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent(parent)
