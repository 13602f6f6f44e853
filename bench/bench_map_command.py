"""Benchmark of ``twistwing map`` as a command against the same map in-process: what the command spends beside
the batch (imports, kernel loading, the figure, the tables), as the ratio of the two wall times.

Target: ``twistwing map --grid 50`` as a command within 1.15x the map in-process.

    python bench/bench_map_command.py [--grid 50] [--repeat 3] [--ref COMMIT] [--split]

The map is the documented one of docs/optimisation (``--optimum docs/optimisation/case1_optima.json
--optimum-drive kers``, its frequency, the default case and execution: this process, the threaded kernel), with
``--csv``, ``--json`` and ``--plot`` into a temporary folder. Each repeat runs, one after the other:

* command: ``python -m rom.cli map ...`` as a subprocess, wall time from start to exit (the imports, the numba
  kernels loaded from the warm disk cache, the batch, the JSON, the CSV and the figure);
* in-process: a fresh subprocess that runs the same command's function twice in one process, first on a 2 x 2
  grid (the imports and the kernels' loading), then on the full grid; the figure is the wall time of that
  second call's ``rom.optimize.maps.stiffness_map`` alone (wrapped by a timer): the batch, nothing else.

Figures are medians over the repeats, wall and CPU time (the command's: its process and children; the
in-process map's: its process, every thread, during the call); the ratio is the median of the repeats' command /
in-process. On a shared machine the wall ratio moves with the load (the batch runs on two threads, the rest on
one), the CPU ratio less. With ``--ref COMMIT`` the same two runs of that commit (``git archive`` into a folder
under the temporary directory, kept so that its numba cache stays warm; first on PYTHONPATH, the installed entry
points' module names resolving into it) are interleaved with this tree's, so that old and new see the same load.
Before timing, each tree runs the command once on a 2 x 2 grid, which fills its numba cache if it is empty (a few
minutes for a fresh ``--ref`` folder). ``--split`` adds, per tree, the CPU time of the command's phases in one more
process (imports, the kernels' loading as the map's first call minus a second, warm call, the batch, the figure,
the tables).
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ref_tree import extract  # bench/ is the script folder on sys.path

ROOT = Path(__file__).resolve().parents[1]
OPTIMUM = "docs/optimisation/case1_optima.json"

#: the in-process run: the command's function twice in one process, the second call's map timed alone
CHILD = r"""
import json, sys, time
import rom, rom.optimize.maps as maps
from rom.cli import build_parser
inner, times = maps.stiffness_map, []
def timed(*a, **kw):
    t0, c0 = time.perf_counter(), time.process_time()
    out = inner(*a, **kw)
    times.append((time.perf_counter() - t0, time.process_time() - c0))
    return out
maps.stiffness_map = timed
warm, full = json.loads(sys.argv[1]), json.loads(sys.argv[2])
for argv in (warm, full):
    a = build_parser().parse_args(argv)
    assert a.func(a) == 0
sys.stderr.write("\nCHILD " + json.dumps({"rom": rom.__file__, "map_s": times[-1][0], "map_cpu_s": times[-1][1]})
                 + "\n")
"""


#: the command's CPU time by phase, in one process: the command's function with its map, figure and tables timed
#: (the map called a second time, warm, to separate the kernels' loading from the batch)
SPLIT = r"""
import json, sys, time
c_start = time.process_time()
import rom, rom.io, rom.optimize.maps as maps
from rom.cli import build_parser
phase = {}
def timer(name, f, again=False):
    def g(*a, **kw):
        c0 = time.process_time()
        out = f(*a, **kw)
        phase[name] = phase.get(name, 0.0) + time.process_time() - c0
        if again:
            c0 = time.process_time()
            f(*a, **kw)
            phase["batch (warm call)"] = time.process_time() - c0
        return out
    return g
maps.stiffness_map = timer("map (first call)", maps.stiffness_map, again=True)
import rom.optimize.cli as ocli, rom.optimize.plots as plots
plots.plot_map = timer("figure (plot_map)", plots.plot_map)
ocli.write_json = timer("JSON", ocli.write_json)
ocli.write_csv = timer("CSV", ocli.write_csv)
a = build_parser().parse_args(json.loads(sys.argv[1]))
c_func = time.process_time()
assert a.func(a) == 0
total = time.process_time() - c_start
phase["imports (rom.cli, maps, plots: numpy, numba, matplotlib)"] = c_func - c_start
phase["total (after the interpreter's start)"] = total
sys.stderr.write("\nCHILD " + json.dumps({"rom": rom.__file__, **phase}) + "\n")
"""


def split(tree: Path, grid: int, out: Path) -> dict:
    """CPU time [s] of the command's phases in ``tree``: beside the batch = total - map + kernels' loading."""
    rec = child(SPLIT, tree, json.dumps(map_argv(grid, out, tree)))
    rec.pop("rom")
    m, warm = rec["map (first call)"], rec["batch (warm call)"]
    total = rec.pop("total (after the interpreter's start)") - warm  # without the probe's second map call
    known = sum(v for k, v in rec.items() if k not in ("map (first call)", "batch (warm call)"))
    rec["kernels' loading (first map call - warm call)"] = m - warm
    rec["the rest (the command's other imports, its problem)"] = total - known - m
    rec["the command (after the interpreter's start)"] = total
    rec["beside the batch (the command - warm call)"] = total - warm
    return rec


def map_argv(grid: int, out: Path, tree: Path) -> list[str]:
    return ["map", "--grid", str(grid), "--optimum", str(tree / OPTIMUM), "--optimum-drive", "kers", "--quiet",
            "--csv", str(out / "map.csv"), "--json", str(out / "map.json"), "--plot", str(out / "map.png")]


def env_for(tree: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree))
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    return env


def children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(argv: list[str], tree: Path) -> tuple[float, float, str]:
    """Wall and CPU time [s] of ``argv`` run in ``tree``, and its stderr."""
    t0, c0 = time.perf_counter(), children_cpu()
    r = subprocess.run(argv, cwd=tree, env=env_for(tree), capture_output=True, text=True)
    wall, cpu = time.perf_counter() - t0, children_cpu() - c0
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} exited {r.returncode}:\n{r.stderr[-3000:]}")
    return wall, cpu, r.stderr


def command(tree: Path, grid: int, out: Path) -> tuple[float, float]:
    wall, cpu, _ = run([sys.executable, "-m", "rom.cli", *map_argv(grid, out, tree)], tree)
    return wall, cpu


def child(code: str, tree: Path, *args: str) -> dict:
    _, _, err = run([sys.executable, "-c", code, *args], tree)
    rec = json.loads(err.rsplit("CHILD ", 1)[1])
    if not Path(rec["rom"]).resolve().is_relative_to(tree.resolve()):
        raise SystemExit(f"the child imported {rec['rom']}, not the tree {tree}")
    return rec


def in_process(tree: Path, grid: int, out: Path) -> tuple[float, float]:
    rec = child(CHILD, tree, json.dumps(map_argv(2, out, tree)), json.dumps(map_argv(grid, out, tree)))
    return rec["map_s"], rec["map_cpu_s"]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--grid", type=int, default=50, help="points per axis (50)")
    p.add_argument("--repeat", type=int, default=3,
                   help="repeats; the median is reported (3; 0 with --split: the split only)")
    p.add_argument("--ref", metavar="COMMIT", help="also time this commit's command, interleaved")
    p.add_argument("--split", action="store_true",
                   help="also the CPU time of the command's phases (one run per tree, after the repeats)")
    a = p.parse_args()
    trees = {"this tree": ROOT}
    if a.ref:
        trees[f"ref {a.ref}"] = extract(a.ref)
    figures = {name: {k: [] for k in ("command", "in-process", "command CPU", "in-process CPU")} for name in trees}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        for name, tree in trees.items():
            t0 = time.perf_counter()
            command(tree, 2, out)
            print(f"{name}: warm-up (2 x 2 map, fills the numba cache if empty) {time.perf_counter() - t0:.1f} s "
                  f"[{tree}]", flush=True)
        print(f"cores {os.cpu_count()}, load average at start {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
        for k in range(a.repeat):
            for name, tree in trees.items():
                c, c_cpu = command(tree, a.grid, out)
                m, m_cpu = in_process(tree, a.grid, out)
                for key, v in (("command", c), ("in-process", m), ("command CPU", c_cpu), ("in-process CPU", m_cpu)):
                    figures[name][key].append(v)
                print(f"  repeat {k + 1} {name}: command {c:.2f} s ({c_cpu:.2f} s CPU), in-process map {m:.2f} s "
                      f"({m_cpu:.2f} s CPU), ratio {c / m:.3f} (CPU {c_cpu / m_cpu:.3f}), "
                      f"load {os.getloadavg()[0]:.2f}", flush=True)
        splits = {name: split(tree, a.grid, out) for name, tree in trees.items()} if a.split else {}
    if not a.repeat:
        for name, rec in splits.items():
            print(f"CPU time of the command's phases, {name} [s]:")
            for k, v in rec.items():
                print(f"  {k:58s} {v:7.2f}")
        return 0
    print(f"map {a.grid} x {a.grid}, median of {a.repeat}; load average at end "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"{'tree':24s} {'command [s]':>11s} {'in-process [s]':>14s} {'ratio':>6s} {'beside the batch [s]':>20s} "
          f"{'command CPU [s]':>15s} {'in-process CPU [s]':>18s} {'CPU ratio':>9s}")
    for name, f in figures.items():
        c, m = statistics.median(f["command"]), statistics.median(f["in-process"])
        cc, mc = statistics.median(f["command CPU"]), statistics.median(f["in-process CPU"])
        ratio = statistics.median([x / y for x, y in zip(f["command"], f["in-process"])])
        cpu_ratio = statistics.median([x / y for x, y in zip(f["command CPU"], f["in-process CPU"])])
        print(f"{name:24s} {c:11.2f} {m:14.2f} {ratio:6.3f} {c - m:20.2f} {cc:15.2f} {mc:18.2f} {cpu_ratio:9.3f}")
    print("target: command <= 1.15 x in-process (wall)")
    for name, rec in splits.items():
        print(f"CPU time of the command's phases, {name} [s]:")
        for k, v in rec.items():
            print(f"  {k:58s} {v:7.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
