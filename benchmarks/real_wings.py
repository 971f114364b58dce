"""Benchmark: Pazy-wing flutter and its spanwise gradient, aerojax vs numpy/scipy.

Both solve the same model — ``aerojax.pazy_wing()`` (15-element station table, 16 lumped
masses, finite-element in-vacuo modes as the Ritz basis, docs/theory.md §11), modes
(8, 4, 1), strip aerodynamics (§5.1) — in the same run:

* aerojax: ``aerojax.flutter(wing, (8, 4, 1), aero=...)`` and
  ``aerojax.flutter_sensitivity(wing, (8, 4, 1), aero=...)`` (U_F and dU_F with respect to
  every element's GJ, EI_flap, EI_lag, mass, inertia and cg offset and every concentrated
  mass's mass, chordwise offset and station — 138 entries — in one reverse pass). Quasi-
  steady: the eigenvalue grid search (24 states: above the Routh search's 16); Theodorsen:
  the Wagner continuation, which on this wing cannot certify and falls back to the search
  driven by the count of unstable roots (docs/theory.md §6.9, §11.4); every Theodorsen
  answer is certified by that count. Timed in fresh processes
  (``python -c "import aerojax; ..."``, launched by this script): the first calls (trace +
  compile + run) with the persistent compilation cache off (``AEROJAX_CACHE_DIR=off``:
  cold), with an empty cache folder (cold, and filling it) and with that folder filled
  (warm: compilation read from disk; tracing still runs); the steady state is the median
  of repeated calls in the cold process after its first calls.
* baseline: ``benchmarks/baseline_spanwise.py`` (numpy/scipy only, written from the
  equations: closed-form element matrices, ``scipy.linalg.eigh`` for the basis,
  ``scipy.linalg.eigvals`` + ``brentq``; Theodorsen by the p-k method on 75 speeds to
  150 m/s). Its gradient is central finite differences over the same entries, each
  perturbed search started from the nominal bracket (which favours the baseline; the 15
  EI_lag entries, exactly 0 for linear flutter, are not solved for; mass stations at
  interior nodes are differenced one-sided outboard, as aerojax's derivative is — see
  :func:`baseline_spanwise.flutter_gradient`). Steady state in this process; the whole
  process is ``python benchmarks/baseline_spanwise.py --aero ... --json``.

"whole process" is the wall time from launching the process to its printed answer (one
flutter and one gradient). The ratio column is baseline / aerojax (> 1: aerojax faster).

    python benchmarks/real_wings.py [--repeats 3] [--budget 20] [--full]

By default the Theodorsen rows time the flutter speed only, with the cache off (aerojax's
Theodorsen gradient compiles for ~2 minutes on a 2-core machine; ~3 minutes in all);
``--full`` adds the Theodorsen gradient and the cache runs (~10 minutes in all). Timings
on a shared machine are inflated by whatever else runs on it; jobs run one after another,
never concurrently.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # see benchmarks/flutter_speed.py

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import baseline_spanwise as bs  # noqa: E402

MODES = (8, 4, 1)
AEROS = ("quasi_steady", "theodorsen")

#: The aerojax job, run as ``python -c CHILD aero grad repeats budget``: one flutter and one
#: sensitivity (first calls), one JSON line; then the steady state, a second JSON line.
CHILD = r"""
import json, sys, time
t0 = time.perf_counter()
import numpy as np
import aerojax
from aerojax.cli.program_cache import enable_compilation_cache
cache = enable_compilation_cache()
t1 = time.perf_counter()
aero, grad, repeats, budget = sys.argv[1], sys.argv[2] == "1", int(sys.argv[3]), float(sys.argv[4])
wing, modes = aerojax.pazy_wing(), (8, 4, 1)
def flutter():
    res = aerojax.flutter(wing, modes, aero=aero)
    res.speed.block_until_ready()
    return res
def sensitivity():
    sens = aerojax.flutter_sensitivity(wing, modes, aero=aero)
    sens.speed.block_until_ready()
    return sens
res = flutter()
t2 = time.perf_counter()
out = dict(cache=cache, import_s=t1 - t0, flutter_s=t2 - t1, speed=float(res.speed),
           frequency_hz=float(res.frequency_hz), status=int(res.status))
if grad:
    sens = sensitivity()
    out.update(grad_s=time.perf_counter() - t2, grad_speed=float(sens.speed),
               element={k: np.asarray(v).tolist() for k, v in sens.element.items()},
               masses={k: np.asarray(v).tolist() for k, v in sens.masses.items()})
print(json.dumps(out), flush=True)
steady = {}
for name, fn in [("flutter", flutter)] + ([("grad", sensitivity)] if grad else []):
    times = []
    while len(times) < repeats and (not times or sum(times) + times[-1] <= budget):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    steady[name] = times
print(json.dumps(steady), flush=True)
"""


def _env(cache) -> dict:
    env = dict(os.environ)
    env.pop("JAX_COMPILATION_CACHE_DIR", None)
    env["AEROJAX_CACHE_DIR"] = "off" if cache is None else str(cache)
    return env


def aerojax_process(aero: str, grad: bool, cache, repeats: int = 0, budget: float = 0.0):
    """Run the aerojax job in a fresh process; returns (first-call JSON with ``process_s``,
    the wall time to its answer, and the steady-state JSON or None)."""
    cmd = [sys.executable, "-c", CHILD, aero, "1" if grad else "0", str(repeats), str(budget)]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=_env(cache), cwd=HERE)
    first_line = proc.stdout.readline()
    process_s = time.perf_counter() - t0
    rest, err = proc.communicate()
    if proc.returncode != 0 or not first_line:
        raise SystemExit(f"aerojax job ({aero}) failed:\n{err[-3000:]}")
    first = json.loads(first_line)
    first["process_s"] = process_s
    lines = [ln for ln in rest.splitlines() if ln.strip()]
    return first, (json.loads(lines[-1]) if lines else None)


def baseline_process(aero: str, grad: bool):
    """``python benchmarks/baseline_spanwise.py --aero AERO --json``: (wall time, JSON)."""
    cmd = [sys.executable, str(HERE / "baseline_spanwise.py"), "--aero", aero, "--json"]
    if not grad:
        cmd.append("--no-grad")
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=HERE)
    seconds = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"baseline process ({aero}) failed:\n{proc.stderr[-3000:]}")
    return seconds, json.loads(proc.stdout.splitlines()[-1])


def _repeat(fn, repeats: int, budget: float) -> tuple[list[float], object]:
    """Times of up to ``repeats`` calls, stopping before the total would pass ``budget``
    (at least one), and the last call's value."""
    times, value = [], None
    while len(times) < repeats and (not times or sum(times) + times[-1] <= budget):
        t = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - t)
    return times, value


def gradient_difference(aj: dict, fd: dict) -> tuple[float, float]:
    """(max over columns of max|Δ| / max|g_aerojax| of the column, max entrywise relative
    difference over the entries above 1 % of their column's largest), columns that are 0 in
    both left out."""
    scaled, entry = 0.0, 0.0
    for table, columns in (("element", bs.GRAD_ELEMENT), ("masses", bs.GRAD_MASSES)):
        for c in columns:
            x, y = np.asarray(aj[table][c]), np.asarray(fd[table][c])
            top = np.max(np.abs(x))
            if top == 0 and np.max(np.abs(y)) == 0:
                continue
            scaled = max(scaled, float(np.max(np.abs(x - y)) / top))
            big = np.abs(x) >= 1e-2 * top
            entry = max(entry, float(np.max(np.abs(x - y)[big] / np.abs(x[big]))))
    return scaled, entry


def _fmt(seconds) -> str:
    return "" if seconds is None else f"{seconds:.3g} s" if seconds >= 1e-3 else f"{seconds:.2e} s"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="steady-state calls (median)")
    ap.add_argument("--budget", type=float, default=20.0,
                    help="at most this many seconds of steady-state calls per job (>= 1 call)")
    ap.add_argument("--full", action="store_true",
                    help="also the Theodorsen gradient (aerojax's compiles for minutes)")
    ap.add_argument("--aero", nargs="+", choices=AEROS, default=list(AEROS))
    args = ap.parse_args(argv)
    if args.repeats < 1:
        ap.error("--repeats must be at least 1")

    print(f"Pazy wing, modes {MODES}: aerojax vs numpy/scipy (benchmarks/baseline_spanwise.py); "
          f"{os.cpu_count()} CPUs, OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}",
          flush=True)
    tables = bs.pazy_tables()
    report = {}
    for aero in args.aero:
        grad = aero == "quasi_steady" or args.full
        r = report[aero] = {"grad": grad, "fill": None, "warm": None}
        r["cold"], r["steady"] = aerojax_process(aero, grad, None, args.repeats, args.budget)
        print(f"  {aero}: aerojax cold process done ({r['cold']['process_s']:.1f} s)",
              flush=True)
        if grad:  # the cache runs (for Theodorsen: with --full)
            folder = Path(tempfile.mkdtemp(prefix="aerojax-cache-"))
            try:
                r["fill"], _ = aerojax_process(aero, grad, folder)
                r["warm"], _ = aerojax_process(aero, grad, folder)
            finally:
                shutil.rmtree(folder, ignore_errors=True)
            print(f"  {aero}: aerojax cache runs done ({r['fill']['process_s']:.1f} s, "
                  f"{r['warm']['process_s']:.1f} s)", flush=True)
        r["base_process_s"], r["base_process"] = baseline_process(aero, grad)
        r["base_flutter_times"], (ub, fb, _) = _repeat(
            lambda a=aero: bs.flutter(tables, MODES, a), args.repeats, args.budget)
        r["base_speed"], r["base_frequency"] = ub, fb
        if grad:
            r["base_grad_times"], (_, fd, solves) = _repeat(
                lambda a=aero: bs.flutter_gradient(tables, MODES, a), args.repeats, args.budget)
            r["fd"], r["solves"] = fd, solves
        print(f"  {aero}: baseline done", flush=True)

    med = statistics.median
    print()
    print(f"{'':52s}{'aerojax':>12s}{'baseline':>12s}{'baseline/aerojax':>18s}")
    for aero, r in report.items():
        cold, fill, warm, steady = r["cold"], r["fill"], r["warm"], r["steady"]
        uj, ub = cold["speed"], r["base_speed"]
        print(f"{aero} (aerojax status {cold['status']})")
        print(f"  flutter speed: aerojax {uj:.10f} m/s, baseline {ub:.10f} m/s, relative "
              f"difference {abs(uj / ub - 1):.1e}; frequency {cold['frequency_hz']:.6f} / "
              f"{r['base_frequency']:.6f} Hz")

        def row(label, aj=None, base=None, runs=""):
            ratio = f"{base / aj:17.3g}x" if aj and base else ""
            print(f"  {label + runs:50s}{_fmt(aj):>12s}{_fmt(base):>12s}{ratio:>18s}")

        row("import aerojax (cold process)", cold["import_s"])
        row("flutter: first call, cache off", cold["flutter_s"])
        if fill:
            row("flutter: first call, empty cache", fill["flutter_s"])
            row("flutter: first call, warm cache", warm["flutter_s"])
        row("flutter: steady state", med(steady["flutter"]), med(r["base_flutter_times"]),
            f" [{len(steady['flutter'])}/{len(r['base_flutter_times'])}]")
        if r["grad"]:
            n_entries = sum(len(v) for t in ("element", "masses") for v in cold[t].values())
            row(f"gradient ({n_entries} entries): first call, cache off", cold["grad_s"])
            row("gradient: first call, empty cache", fill["grad_s"])
            row("gradient: first call, warm cache", warm["grad_s"])
            row(f"gradient: steady state (baseline: {r['solves']} solves)",
                med(steady["grad"]), med(r["base_grad_times"]),
                f" [{len(steady['grad'])}/{len(r['base_grad_times'])}]")
            scaled, entry = gradient_difference(cold, r["fd"])
            what = "flutter + gradient"
        else:
            what = "flutter"
        row(f"whole process, {what}: cache off", cold["process_s"], r["base_process_s"])
        if warm:
            row(f"whole process, {what}: warm cache", warm["process_s"], r["base_process_s"])
        if r["grad"]:
            print(f"  gradient, aerojax (reverse mode) vs baseline (finite differences): "
                  f"max |difference| / column max {scaled:.1e}; max relative difference of "
                  f"the entries above 1 % of their column's max {entry:.1e}")
    print("  [n/m]: steady-state calls of aerojax / baseline (median; capped by --budget)")
    if not args.full and "theodorsen" in report:
        print("  theodorsen: flutter speed only, cache off (--full adds its gradient and "
              "the cache runs)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
