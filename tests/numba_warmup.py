"""Compile (and cache on disk) the numba kernels most tests use, before the test workers start.

``tests/conftest.py`` runs this in two processes at once, on the pytest-xdist controller, when the suite runs on
two or more workers: without it every worker compiled the same kernels itself, at the same time (on a clean
checkout: the enriched loop ~100 s, the paper model's serial loop ~35 s, its threaded kernel ~20 s). With the
cache warm it takes a few seconds.

    python -m tests.numba_warmup paper|enriched
"""
from __future__ import annotations

import dataclasses
import sys


def paper() -> None:
    """The paper model's serial and threaded loops, and the plate reference's compiled load kernels."""
    import rom
    from rom.params import Case, SolverSettings
    from rom.threaded import simulate_many

    case = Case(solver=SolverSettings(steps_per_cycle=100, cycles=1, strips=10))
    rom.simulate(case)
    simulate_many([case])
    from reference.dynamic import DynamicModel, DynamicSettings

    m = DynamicModel(case, DynamicSettings.with_mesh("2x1"))
    Q, Qd, _ = m.plate_state()
    m.strips.rest_forces(Q, Qd)


def enriched() -> None:
    """The enriched model's compiled loop (both bending measures' energy kernels)."""
    import rom
    from rom.cases import fig4_case
    from rom.enriched import DEFAULT_ENRICHED

    case = fig4_case(1e6)
    rom.simulate(dataclasses.replace(case, model=DEFAULT_ENRICHED,
                                     solver=dataclasses.replace(case.solver, steps_per_cycle=50, cycles=1)))


if __name__ == "__main__":
    {"paper": paper, "enriched": enriched}[sys.argv[1]]()
