"""``twistwing optimize --fidelity``: the options, their checks and the levels they open (no physics here).

``paper`` (default) is the paper's procedure on the paper model alone. Any other fidelity first optimises on the
paper model, then climbs the levels up to the chosen one by trust-region model management
(:mod:`rom.optimize.multifidelity`): ``enriched`` (rom's enriched model), and every level registered in the
entry-point group ``twistwing.fidelity_levels`` (a twistable wing climbs through the enriched model first).
"""
from __future__ import annotations

import contextlib
import os
from importlib import metadata

from ..params import ParameterError

#: the fidelity of the paper's procedure
PAPER = "paper"
ENRICHED = "enriched"
#: the levels rom itself provides (the paper model is the low-fidelity model of every stage)
BUILTIN_LEVELS = (PAPER, ENRICHED)
#: the optimality the enriched level certifies [scaled J per unit box]: near its optimum the corrected model's
#: merit predictions err by about 2e-5 at steps of 1e-4 (the enriched model's lift moves by 1e-7 between
#: neighbouring designs, its sub-steps), and the central-difference optimality measured at the last centres of
#: three runs from one start was 1.4e-3, 1.8e-3 and 4.0e-3: 5e-3 is what its resolution certifies, i.e. a step of
#: 0.01 of the unit box changes the power by less than 5e-5 of itself
ENRICHED_STATIONARITY = 5e-3
#: entry-point group of the levels provided from outside rom: name = "module:open_level", open_level(LevelOptions)
#: a context manager yielding a :class:`rom.optimize.multifidelity.Level`
LEVEL_GROUP = "twistwing.fidelity_levels"


def _entry_points() -> dict:
    return {ep.name: ep for ep in metadata.entry_points(group=LEVEL_GROUP)}


def fidelity_names() -> tuple[str, ...]:
    """The fidelities: rom's own, then the registered levels (names from the installed metadata)."""
    return BUILTIN_LEVELS + tuple(sorted(n for n in _entry_points() if n not in BUILTIN_LEVELS))


def add_fidelity_arguments(p) -> None:
    names = fidelity_names()
    g = p.add_argument_group("fidelity (beyond the paper)")
    g.add_argument("--fidelity", choices=names, default=PAPER,
                   help="paper: optimise on the paper model (the paper's procedure, default); enriched: then correct "
                        "it to the enriched model by trust-region model management until the enriched model's own "
                        "optimum; " + ", ".join(names[2:]) + (": the same one level higher, through the enriched "
                                                              "model (rigid wings: directly)" if names[2:] else ""))
    g.add_argument("--cache", metavar="DIR", default=None,
                   help="folder where a registered level keeps its runs, so that a rerun resumes (default: "
                        "OUT/cache with --out, else ./twistwing-cache)")


def check_fidelity_args(a) -> None:
    """Refuse combinations the levels cannot honour, by name, before any run."""
    fid = a.fidelity
    if fid == PAPER:
        if a.cache is not None:
            raise ParameterError("--cache is for --fidelity " + "|".join(fidelity_names()[2:] or ("<registered>",))
                                 + " (levels that store their runs); --fidelity paper stores none")
        return
    if a.model != "paper":
        raise ParameterError(f"--fidelity {fid} corrects the paper model to the higher levels; --model {a.model} "
                             "optimises on one model directly: give one of the two")
    if a.wing != "twistable" and fid == ENRICHED:
        raise ParameterError(f"--fidelity enriched needs --wing twistable (the enriched model has no rigid wing), "
                             f"got --wing {a.wing}")
    shape = [f"--{n.replace('_', '-')} {getattr(a, n)!r}" for n in ("planform", "thickness_file")
             if getattr(a, n, None) is not None]
    if shape:
        raise ParameterError(f"--fidelity {fid} climbs to the enriched model and the plate, which take rectangular "
                             f"wings of uniform thickness; {' and '.join(shape)} {'is' if len(shape) == 1 else 'are'} for --fidelity "
                             "paper")
    if a.cache is not None and fid == ENRICHED:
        raise ParameterError("--cache is for registered levels that store their runs; the enriched model's runs "
                             "are not stored")


def level_chain(fidelity: str, rigid: bool) -> tuple[str, ...]:
    """The levels climbed for ``fidelity``: the enriched model, then a registered level (rigid wings skip the
    enriched model, which has none)."""
    if fidelity == PAPER:
        return ()
    if fidelity == ENRICHED:
        return (ENRICHED,)
    return (fidelity,) if rigid else (ENRICHED, fidelity)


def enriched_level(executor):
    """The enriched model as a level, as ``--fidelity enriched`` climbs it: forward differences, its own
    stationarity tolerance, its runs on ``executor``."""
    from ..structures import get_model
    from .multifidelity import ModelLevel

    return ModelLevel(ENRICHED, get_model(ENRICHED).default_params, executor, fd_scheme="forward",
                      stationarity_tol=ENRICHED_STATIONARITY)


@contextlib.contextmanager
def open_levels(a, names: tuple[str, ...], workers: int):
    """The level objects of ``names``, their executors open for the duration."""
    from ..executors import dask_executor, local_executor
    from .multifidelity import LevelOptions

    levels = {}
    with contextlib.ExitStack() as stack:
        for name in names:
            if name == ENRICHED:
                ex = stack.enter_context(dask_executor(a.scheduler) if a.scheduler else local_executor(workers))
                levels[name] = enriched_level(ex)
                continue
            ep = _entry_points()[name]
            try:
                opener = ep.load()
            except Exception as exc:  # a broken plug-in: say which and why
                raise ParameterError(f"--fidelity {name}: its level {ep.value!r} failed to load "
                                     f"({type(exc).__name__}: {exc})") from None
            cache = a.cache or (os.path.join(a.out, "cache") if a.out else "twistwing-cache")
            levels[name] = stack.enter_context(opener(LevelOptions(cache=cache, workers=workers,
                                                                   scheduler=a.scheduler, quiet=a.quiet)))
        yield levels


def runs_text(n_evaluations) -> str:
    """'paper 6588, enriched 37' from a per-level count (or the count itself)."""
    if isinstance(n_evaluations, dict):
        return ", ".join(f"{k} {v}" for k, v in n_evaluations.items())
    return f"{n_evaluations}"
