import os
import subprocess
import sys
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")


def pytest_sessionstart(session):
    """On the pytest-xdist controller of a run with two or more workers: compile the numba kernels once, in two
    processes at once (tests/numba_warmup.py), so that the workers find them cached instead of each compiling
    them. A failure here is only reported: the tests then compile (and fail) as they would have."""
    config = session.config
    if hasattr(config, "workerinput") or not isinstance(getattr(config.option, "numprocesses", None), int) \
            or config.option.numprocesses < 2:
        return
    root = Path(__file__).resolve().parent.parent
    procs = [subprocess.Popen([sys.executable, "-m", "tests.numba_warmup", part], cwd=root,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for part in ("enriched", "paper")]
    for part, p in zip(("enriched", "paper"), procs):
        err = p.communicate()[1]
        if p.returncode:
            sys.stderr.write(f"conftest: the numba warm-up ({part}) failed:\n{err[-2000:]}\n")
