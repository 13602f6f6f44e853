"""Benchmark of the first run on a fresh machine: ``twistwing validate --quick`` with an empty numba cache (cold)
and again with the cache it filled (warm), and what each numba kernel costs to compile.

Target: the cold run at most 2.5x the warm run; the warm run not slower than the reference commit's.

    python bench/bench_first_run.py [--repeat 1] [--warm-repeat 0] [--ref COMMIT] [--kernels 25] [--no-reference]

Each repeat, per tree, runs in subprocesses with a fresh ``NUMBA_CACHE_DIR`` (a new temporary folder, so the
cache is empty whatever ``__pycache__`` holds):

* cold: ``python -m rom.cli validate --quick --out TMP`` with the empty cache; wall time from start to exit, CPU
  time of the process and its children (``RUSAGE_CHILDREN``);
* warm: the same command again on the cache the cold run filled (and ``--warm-repeat`` more warm runs per tree
  after the repeats, the trees in alternating order).

The cold run records every compilation through numba's ``numba:compile`` events (a listener installed by this
script's ``--child`` mode before the command runs): per kernel (module.qualname) its signatures compiled and its
seconds, inclusive (with the kernels it calls, which numba compiles while typing the caller) and exclusive
(minus those nested compilations); the table lists the ``--kernels`` costliest by exclusive time, and the sum of
the exclusive times is the whole compile time. With ``--ref COMMIT`` the same runs of that commit (``git
archive`` into a folder under the temporary directory, first on PYTHONPATH) are interleaved with this tree's, so
that old and new see the same load. Figures are medians over the repeats; the ratios cold/warm per tree and
this tree / ref, wall and CPU. On a shared machine wall times move with the load; CPU times less (the compile
is single-threaded).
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

ROOT = Path(__file__).resolve().parent.parent
PY = sys.executable


def child(log: str, argv: list[str]) -> int:
    """Run ``rom.cli`` with ``argv`` in this process, recording numba's compilations into the JSON file ``log``."""
    from numba.core import event

    stack, records = [], []

    class Recorder(event.Listener):
        def on_start(self, ev):
            stack.append([time.perf_counter(), time.process_time(), 0.0, 0.0])

        def on_end(self, ev):
            t0, c0, kids, kids_cpu = stack.pop()
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            disp = ev.data["dispatcher"]
            py = disp.py_func
            records.append({"kernel": f"{py.__module__}.{py.__qualname__}",
                            "signature": ", ".join(str(a) for a in ev.data["args"]),
                            "wall": wall, "cpu": cpu, "excl_wall": wall - kids, "excl_cpu": cpu - kids_cpu,
                            "depth": len(stack)})
            if stack:
                stack[-1][2] += wall
                stack[-1][3] += cpu

    event.register("numba:compile", Recorder())
    from rom.cli import main as cli_main

    try:
        rc = cli_main(argv)
    finally:
        Path(log).write_text(json.dumps(records))
    return int(rc or 0)


def run_once(tree: Path, cache: Path, out: Path, extra: list[str], log: Path | None) -> dict:
    """One ``validate --quick`` in a subprocess: wall and CPU time (the process and its children)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), OPENBLAS_NUM_THREADS="1", PYTHONPATH=str(tree))
    env.pop("TWISTWING_NO_CACHE", None)
    args = ["validate", "--quick", "--out", str(out), *extra]
    cmd = [PY, str(Path(__file__).resolve()), "--child", str(log), "--", *args] if log else \
        [PY, "-m", "rom.cli", *args]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, cwd=str(out.parent), capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if proc.returncode not in (0, 3):  # 3: incomplete (e.g. the reference not installed): still timed
        sys.stderr.write(proc.stdout[-2000:] + proc.stderr[-4000:])
        raise SystemExit(f"validate --quick failed in {tree} (exit {proc.returncode})")
    return {"wall": wall, "cpu": cpu}


def kernel_table(records: list[dict]) -> list[dict]:
    """Per kernel: signatures compiled, inclusive and exclusive seconds (wall, CPU), costliest first."""
    by = {}
    for r in records:
        k = by.setdefault(r["kernel"], {"kernel": r["kernel"], "signatures": [], "wall": 0.0, "cpu": 0.0,
                                        "excl_wall": 0.0, "excl_cpu": 0.0})
        k["signatures"].append(r["signature"])
        for f in ("wall", "cpu", "excl_wall", "excl_cpu"):
            k[f] += r[f]
    return sorted(by.values(), key=lambda k: -k["excl_cpu"])


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=1, help="repeats; medians reported (1)")
    p.add_argument("--ref", metavar="COMMIT", help="also time this commit, interleaved")
    p.add_argument("--kernels", type=int, default=25, help="rows of the per-kernel table (25)")
    p.add_argument("--no-reference", action="store_true", help="validate --no-reference (rom only)")
    p.add_argument("--warm-repeat", type=int, default=0,
                   help="more warm runs per tree after the repeats, interleaved in alternating order (0)")
    p.add_argument("--json", metavar="FILE", help="also write every figure to FILE")
    p.add_argument("--child", metavar="LOG", help=argparse.SUPPRESS)
    p.add_argument("rest", nargs="*", help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.child:
        return child(a.child, a.rest)
    trees = {"this tree": ROOT}
    if a.ref:
        trees[f"ref {a.ref}"] = extract(a.ref)
    extra = ["--no-reference"] if a.no_reference else []
    runs = {name: {"cold": [], "warm": [], "kernels": []} for name in trees}
    with tempfile.TemporaryDirectory(prefix="twistwing-first-run-") as tmp:
        for rep in range(a.repeat):
            for name, tree in trees.items():
                base = Path(tmp) / f"{rep}-{name.replace(' ', '_')}"
                cache = base / "numba-cache"
                cache.mkdir(parents=True)
                log = base / "compile.json"
                cold = run_once(tree, cache, base / "out-cold", extra, log)
                warm = run_once(tree, cache, base / "out-warm", extra, None)
                runs[name]["cold"].append(cold)
                runs[name]["warm"].append(warm)
                runs[name]["kernels"].append(json.loads(log.read_text()))
                print(f"repeat {rep + 1}, {name}: cold {cold['wall']:.1f} s wall, {cold['cpu']:.1f} s CPU; "
                      f"warm {warm['wall']:.1f} s wall, {warm['cpu']:.1f} s CPU; "
                      f"load {os.getloadavg()[0]:.1f}", flush=True)
        names = list(trees)
        for k in range(a.warm_repeat):
            for name in (names if k % 2 == 0 else names[::-1]):
                base = Path(tmp) / f"{a.repeat - 1}-{name.replace(' ', '_')}"
                warm = run_once(trees[name], base / "numba-cache", base / f"out-warm{k}", extra, None)
                runs[name]["warm"].append(warm)
                print(f"extra warm {k + 1}, {name}: {warm['wall']:.1f} s wall, {warm['cpu']:.1f} s CPU; "
                      f"load {os.getloadavg()[0]:.1f}", flush=True)
    med = {name: {kind: {f: statistics.median(r[f] for r in runs[name][kind]) for f in ("wall", "cpu")}
                  for kind in ("cold", "warm")} for name in trees}
    print(f"\nvalidate --quick{' --no-reference' if a.no_reference else ''}, median of {a.repeat} cold, "
          f"{a.repeat + a.warm_repeat} warm "
          f"(load {os.getloadavg()[0]:.1f} at the end)")
    print(f"{'tree':<22}{'cold wall':>11}{'warm wall':>11}{'ratio':>8}{'cold CPU':>11}{'warm CPU':>11}{'ratio':>8}"
          f"{'compile CPU':>13}")
    tables = {}
    for name in trees:
        m = med[name]
        tables[name] = kernel_table(runs[name]["kernels"][-1])
        compile_cpu = statistics.median(sum(r["excl_cpu"] for r in recs) for recs in runs[name]["kernels"])
        print(f"{name:<22}{m['cold']['wall']:>10.1f}s{m['warm']['wall']:>10.1f}s"
              f"{m['cold']['wall'] / m['warm']['wall']:>7.2f}x{m['cold']['cpu']:>10.1f}s{m['warm']['cpu']:>10.1f}s"
              f"{m['cold']['cpu'] / m['warm']['cpu']:>7.2f}x{compile_cpu:>12.1f}s")
    if a.ref:
        new, old = med["this tree"], med[f"ref {a.ref}"]
        for kind in ("cold", "warm"):
            print(f"this tree / ref, {kind}: wall {new[kind]['wall'] / old[kind]['wall']:.3f}, "
                  f"CPU {new[kind]['cpu'] / old[kind]['cpu']:.3f}")
    for name, table in tables.items():
        total = sum(k["excl_cpu"] for k in table)
        print(f"\n{name}: compile time per kernel (cold run of the last repeat; {len(table)} kernels, "
              f"{sum(len(k['signatures']) for k in table)} signatures, {total:.1f} s CPU in all)")
        print(f"{'excl CPU':>9}{'incl CPU':>9}{'excl wall':>10}  sig  kernel")
        for k in table[:a.kernels]:
            print(f"{k['excl_cpu']:>8.2f}s{k['cpu']:>8.2f}s{k['excl_wall']:>9.2f}s  {len(k['signatures']):>3}  "
                  f"{k['kernel']}")
    if a.json:
        Path(a.json).write_text(json.dumps({"runs": runs, "median": med,
                                            "tables": {n: t for n, t in tables.items()}}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
