"""Reference runs as cached, resumable tasks on an executor (local processes, this process, or a Dask cluster).

No physics here. A :class:`ReferenceTask` is one run of the Exudyn plate (``reference.dynamic``) of one case on
one mesh. Its result is stored as one JSON file in a :class:`ResultCache` directory, written atomically
(``rom.io``), under a key that hashes everything the run depends on:

* the case as the reference reads it: ``wing``, ``kinematics``, ``fluid`` and the solver's ``strips``,
  ``steps_per_cycle`` and ``cycles`` (rom's Newmark and Newton settings and ``model`` are not read by the
  reference and are left out, so that every rom model shares one plate run);
* the mesh and the :class:`reference.dynamic.DynamicSettings` that differ from their defaults (a task's
  ``load_coupling``, if given, is one of them);
* what is stored: the run's metrics, and with ``states=True`` also the analysed cycle's recorded states and
  loads (:data:`STATE_NAMES`; a study's run, ``comparison.studies.enriched_gap``): a few kB per run, or with
  the states about 20 MB for an 8x4 plate of 500 steps per cycle;
* the code: twistwing's and Exudyn's versions and :data:`CACHE_VERSION` (bump it when a change of the
  reference changes its results; speed-ups that keep the results keep the cache).

:func:`run_tasks` looks every task up in the cache, runs the missing ones on the executor
(:func:`rom.executors.open_executor`; one task per run: a run takes 10-60 s, so per-task overhead does not
matter), writes each result the moment it arrives (an interrupted sweep resumes where it stopped), shows a tqdm
progress bar with an ETA, and records a failed run (the reference did not converge, a parameter out of range)
with its error instead of stopping the sweep. Ctrl-C stops at once: the local worker processes are killed, what
is cached stays.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import signal
import sys
import time
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

from rom.executors import TaskExecutor
from rom.io import atomic_write_bytes, write_json
from rom.motion_laws import FourierLaw, SampledLaw
from rom.params import OMITTED_WHEN_NONE, Case, Harmonic, ParameterError

#: bump when a change of the reference (physics, loads, solver defaults) changes its results
CACHE_VERSION = 2
#: the prescribed-angle laws a task can key by their parameters: Harmonic keyed by its fields alone (the keys of
#: the sine cases), the others with their type's name beside them
CACHEABLE_LAWS = (Harmonic, FourierLaw, SampledLaw)
#: CycleMetrics fields stored per run (SI units, radians)
_METRIC_FIELDS = ("lift_mean_N", "drag_mean_N", "power_kers_W", "power_nonkers_W", "power_aero_W",
                  "power_inertial_W", "power_elastic_W", "pitch_amplitude", "twist_amplitude", "tip_pitch_amplitude",
                  "lift_first_half_N", "lift_second_half_N")
#: what a task with ``states=True`` stores besides the metrics: of the analysed cycle the time [s], the frame's
#: sweep, heave and pitch and their rates (n, 3), the plate's nodal coordinates Q and their rates (n, 3 n_nodes, 3),
#: the recorded lift, drag [N], aerodynamic and total power [W] and tip twist [rad]; Q_before, Q_t_before: the
#: state of the step before the cycle (the loads its first step was integrated with)
STATE_NAMES = ("Q_before", "Q_t_before", "t", "frame", "frame_t", "frame_tt", "Q", "Q_t", "Q_tt", "lift", "drag",
               "power_aero", "power_total", "tip_twist")


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "unknown"


def _canonical(x):
    """JSON-able canonical form: dataclasses as dicts, floats by repr (exact), laws by their parameters; a field
    marked rom.params.OMITTED_WHEN_NONE is left out when None (a field added so keeps the keys)."""
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        out = {f.name: _canonical(getattr(x, f.name)) for f in dataclasses.fields(x)
               if not (getattr(x, f.name) is None and f.metadata.get(OMITTED_WHEN_NONE))}
        return {"law": type(x).__name__, **out} if isinstance(x, CACHEABLE_LAWS[1:]) else out
    if isinstance(x, bool) or x is None or isinstance(x, (int, str)):
        return x
    if isinstance(x, float):
        return repr(x)
    if isinstance(x, (tuple, list)):
        return [_canonical(v) for v in x]
    raise ParameterError(f"reference task: cannot key a case holding {type(x).__name__} {x!r} "
                         f"(only numbers and {', '.join(t.__name__ for t in CACHEABLE_LAWS)} laws are cacheable)")


def _non_default(settings) -> dict:
    """The DynamicSettings fields that differ from their defaults, and the mesh (a field added later with a
    default then keeps the cache; a changed default is a change of the code: bump CACHE_VERSION)."""
    default = type(settings)()
    out = {f.name: _canonical(getattr(settings, f.name)) for f in dataclasses.fields(settings)
           if f.name == "mesh" or getattr(settings, f.name) != getattr(default, f.name)}
    return out


@dataclass(frozen=True)
class ReferenceTask:
    """One run of the reference plate: ``case`` on ``mesh`` ('NXxNY', spanwise x chordwise elements);
    ``load_coupling``: DynamicSettings.load_coupling (None: its default); ``states``: store the analysed cycle's
    recorded states too (:data:`STATE_NAMES`)."""

    case: Case
    mesh: str = "8x4"
    load_coupling: str | None = None
    states: bool = False

    def __post_init__(self):
        if not isinstance(self.case, Case):
            raise ParameterError(f"ReferenceTask.case must be a rom.params.Case, got {self.case!r}")
        from reference.dynamic import parse_mesh

        m = parse_mesh(self.mesh)  # refuses a malformed mesh by name
        object.__setattr__(self, "mesh", f"{m.spanwise}x{m.chordwise}")
        if not isinstance(self.states, bool):
            raise ParameterError(f"ReferenceTask.states must be True or False, got {self.states!r}")
        self.settings()  # refuses an unknown load coupling by name
        if self.case.model.prescribed_pitch is not None:
            raise ParameterError("ReferenceTask: a prescribed pitch law is not cacheable")
        if self.case.wing.planform is not None:
            raise ParameterError("ReferenceTask: the plate reference takes rectangular wings (WingParams.planform="
                                 "None); planforms: the paper model")
        for name in ("sweep_law", "heave_law"):
            law = getattr(self.case.kinematics, name)
            if law is not None and not isinstance(law, CACHEABLE_LAWS):
                raise ParameterError(f"ReferenceTask: Kinematics.{name} {law!r} is not cacheable (use one of "
                                     f"{', '.join(t.__name__ for t in CACHEABLE_LAWS)})")

    def settings(self):
        from reference.dynamic import DynamicSettings

        kw = {} if self.load_coupling is None else {"load_coupling": self.load_coupling}
        return DynamicSettings.with_mesh(self.mesh, **kw)

    def describe(self) -> dict:
        """Everything the run depends on and what is stored (the key is its hash; a metrics-only task has no
        'record' entry, which keeps its key that of the metrics-only caches already written)."""
        c, s = self.case, self.case.solver
        out = {"cache_version": CACHE_VERSION, "twistwing": _version("twistwing"), "exudyn": _version("exudyn"),
               "wing": _canonical(c.wing), "kinematics": _canonical(c.kinematics), "fluid": _canonical(c.fluid),
               "solver": {"strips": s.strips, "steps_per_cycle": s.steps_per_cycle, "cycles": s.cycles},
               "mesh": self.mesh, "settings": _non_default(self.settings())}
        if self.states:
            out["record"] = "states"
        return out

    @property
    def key(self) -> str:
        text = json.dumps(self.describe(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:32]


def run_task(task: ReferenceTask) -> dict:
    """Run one reference task (in a worker): {'status': 'ok', 'metrics', 'wall_time_s'} or {'status': 'failed',
    'error'} when the run fails for a reason of the design (no convergence, parameter out of range)."""
    from reference.dynamic import DynamicModel

    t0 = time.perf_counter()
    try:
        model = DynamicModel(task.case, task.settings())
        res = model.run()
        m = res.metrics()
    except (RuntimeError, ArithmeticError, ValueError) as exc:  # ParameterError is a ValueError
        return {"status": "failed", "error": f"{type(exc).__name__}: {exc}", "wall_time_s": time.perf_counter() - t0}
    metrics = {k: float(getattr(m, k)) for k in _METRIC_FIELDS}
    if not all(math.isfinite(v) for v in metrics.values()):
        return {"status": "failed", "error": "non-finite metrics", "wall_time_s": time.perf_counter() - t0}
    out = {"status": "ok", "metrics": metrics}
    if task.states:
        out["states"] = _recorded_states(model, res)
    out["wall_time_s"] = time.perf_counter() - t0
    return out


def _recorded_states(model, res) -> dict:
    """:data:`STATE_NAMES` of a finished run (``DynamicModel.recorded`` and its result), as nested lists."""
    rs, sl = model.recorded, res.analysed
    k0 = sl.start - 1  # the step before the cycle
    st = {"Q_before": rs.Q[k0], "Q_t_before": rs.Q_t[k0], "t": rs.t[sl], "frame": rs.frame[sl],
          "frame_t": rs.frame_t[sl], "frame_tt": rs.frame_tt[sl], "Q": rs.Q[sl], "Q_t": rs.Q_t[sl],
          "Q_tt": rs.Q_tt[sl], "lift": res.lift[sl], "drag": res.drag[sl], "power_aero": res.power_aero[sl],
          "power_total": res.power_total[sl], "tip_twist": res.tip_twist[sl]}
    return {k: st[k].tolist() for k in STATE_NAMES}


# --------------------------------------------------------------------------------------------------
# the cache
# --------------------------------------------------------------------------------------------------
class ResultCache:
    """One JSON file per task key in ``path`` (created if missing), written atomically."""

    def __init__(self, path):
        self.path = Path(path)

    def check_writable(self) -> None:
        """Create the folder and write/remove a probe file: ParameterError naming the folder if that fails."""
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            probe = atomic_write_bytes(self.path / f".probe-{os.getpid()}", b"ok")
            probe.unlink()
        except OSError as exc:
            raise ParameterError(f"--cache {str(self.path)!r} is not a writable folder ({exc.strerror or exc})") \
                from None

    def file(self, key: str) -> Path:
        return self.path / f"{key}.json"

    def get(self, key: str) -> dict | None:
        """The stored record of ``key``, or None (missing or unreadable: then it is run again)."""
        try:
            rec = json.loads(self.file(key).read_text())
        except (OSError, ValueError):
            return None
        if not isinstance(rec, dict) or rec.get("key") != key or rec.get("status") not in ("ok", "failed"):
            return None
        return rec

    def put(self, task: ReferenceTask, result: dict) -> dict:
        rec = {"key": task.key, **result, "task": task.describe(),
               "finished_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
        write_json(self.file(task.key), rec)
        return rec


# --------------------------------------------------------------------------------------------------
# running a batch
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TaskOutcome:
    """The result of one task: metrics (CycleMetrics fields, SI) if ok, else the error; cached or run now."""

    task: ReferenceTask
    key: str
    status: str  # 'ok', 'failed' (stored), 'lost' (worker lost, not stored) or 'missing' (cached_only)
    metrics: dict | None
    error: str
    cached: bool
    wall_time_s: float  # of the run itself (also when it was cached)
    states: dict | None = None  # a states task's STATE_NAMES as nested lists, if ok


    @property
    def ok(self) -> bool:
        return self.status == "ok"


def _outcome(task, rec, cached) -> TaskOutcome:
    return TaskOutcome(task=task, key=task.key, status=rec["status"], metrics=rec.get("metrics"),
                       error=rec.get("error", ""), cached=cached, wall_time_s=float(rec.get("wall_time_s", math.nan)),
                       states=rec.get("states"))


class _Interrupt:
    """SIGINT during an inline run: Exudyn turns an exception in a user function into a solver error, so the
    signal is remembered and re-raised as KeyboardInterrupt after the run instead of recording a failure."""

    def __init__(self):
        self.hit = False

    def __enter__(self):
        def handler(signum, frame):
            self.hit = True
            raise KeyboardInterrupt

        self._old = signal.signal(signal.SIGINT, handler)
        return self

    def __exit__(self, *exc):
        signal.signal(signal.SIGINT, self._old)
        return False


def run_tasks(tasks, executor: TaskExecutor, cache: ResultCache, *, quiet: bool = False, desc: str = "reference",
              cached_only: bool = False) -> list[TaskOutcome]:
    """Outcomes of ``tasks`` in input order: from the cache, else run on ``executor`` and stored at once.

    Equal tasks (same key) run once. A failed run is stored with its error (it is a property of the design, so
    a rerun does not repeat it; delete its file to retry); a lost worker is reported and not stored.
    ``cached_only``: run nothing; a task not in the cache gets status 'missing' (a report of a sweep under way).
    """
    from tqdm.auto import tqdm

    tasks = list(tasks)
    unique: dict[str, ReferenceTask] = {}
    for t in tasks:
        unique.setdefault(t.key, t)
    done: dict[str, TaskOutcome] = {}
    for k, t in unique.items():
        rec = cache.get(k)
        if rec is not None:
            done[k] = _outcome(t, rec, True)
    todo = [t for k, t in unique.items() if k not in done]
    if cached_only:
        for t in todo:
            done[t.key] = TaskOutcome(task=t, key=t.key, status="missing", metrics=None, cached=False,
                                      error="not in the cache (--cached-only)", wall_time_s=math.nan)
        todo = []
    bar = tqdm(total=len(unique), initial=len(done), desc=desc, unit="run", disable=quiet or not unique,
               file=sys.stderr, dynamic_ncols=True, smoothing=0.1)

    def postfix():
        st = [o.status for o in done.values()]
        extra = {"missing": st.count("missing")} if cached_only else {}
        bar.set_postfix(cached=sum(1 for o in done.values() if o.cached),
                        failed=st.count("failed") + st.count("lost"), **extra)

    postfix()

    def finish(t, result):
        rec = cache.put(t, result) if result.get("status") in ("ok", "failed") else result
        done[t.key] = _outcome(t, rec, False)
        bar.update(1)
        postfix()

    try:
        if executor.kind == "inline":
            for t in todo:
                with _Interrupt() as intr:
                    result = run_task(t)
                if intr.hit:
                    raise KeyboardInterrupt
                finish(t, result)
        elif todo:
            futs = {executor.submit(run_task, t): t for t in todo}
            for fut in executor.as_completed(list(futs)):
                t = futs[fut]
                try:
                    result = fut.result()
                except (KeyboardInterrupt, SystemExit):
                    raise
                except Exception as exc:  # a worker died or the cluster lost the task: not a property of the design
                    result = {"status": "lost", "error": f"{type(exc).__name__}: {exc}"}
                finish(t, result)
    except BaseException:
        bar.close()
        executor.kill()
        raise
    bar.close()
    return [done[t.key] for t in tasks]
