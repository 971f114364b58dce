"""Benchmark: whole-process latency of the ``aerojax`` command line and the compile times of
aerojax's main programs, against the numpy/scipy baseline (``baseline_numpy.py``).

Every job runs as a fresh process (``subprocess``), ``--repeats`` times, interleaved; the
median is reported. "cold": the compilation cache is an empty folder
(``AEROJAX_CACHE_DIR`` and ``JAX_COMPILATION_CACHE_DIR``); "warm": the same folder again.
Jobs: ``python -c "import jax"``; ``aerojax flutter --case 1``; ``aerojax sweep --case 1
--param mu=20:60:41 --param a_h=-0.5:0.5:41 --out DIR``; ``aerojax lco --case 1
--speed-ratio 1.05``; ``aerojax flutter --wing pazy --aero theodorsen``; the baseline's
flutter and divergence of case 1 and its loop over the
same 1681 wings (flutter speed only, as ``benchmarks/sweep.py``). Compile times: each
program lowered and compiled (``jax.jit(f).lower(...).compile()``) in a fresh process
without a persistent cache: one wing's flutter speed, its value and gradient, the
1681-wing vmapped flutter speed, the LCO at 1.05 U_F, the deformed wing's flutter speed at
0.2° root angle and its derivative in the root angle — with each program's size (jaxpr
equations, sub-jaxprs counted, and optimised HLO lines).

    python benchmarks/latency.py [--repeats 3] [--quick]

Needs ``pip install ".[bench]"`` (scipy for the baseline). Timings on a shared machine
are inflated by whatever else runs on it.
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

HERE = Path(__file__).resolve().parent
MODES = (4, 2, 2)
SPEED_RATIO = 1.05
ROOT_ANGLE_DEG = 0.2
#: The project's latency goals (seconds, or speed-up factors; issue "Fast from the first
#: call", docs/architecture.md).
GOALS = {"cli cold": 1.5, "cli warm": 0.3, "sweep cold": 5.0, "sweep warm": 10.0,
         "flutter": 1.0, "flutter+grad": 2.0, "vmap": 2.0, "lco": 1.5, "deformed": 3.0,
         "deformed+grad": 5.0, "pazy theodorsen": 5.0}
COMPILED = {"flutter": "one wing's flutter speed", "flutter+grad": "flutter value and gradient",
            "vmap": "flutter speed of 1681 wings (vmap)", "lco": f"LCO at {SPEED_RATIO} U_F",
            "deformed": f"deformed-wing flutter ({ROOT_ANGLE_DEG} deg)",
            "deformed+grad": "deformed flutter, d/d(root angle)"}


# Children: the jobs that run inside the timed processes -------------------------------

def _grid(n):
    import numpy as np

    mus, ahs = np.linspace(20, 60, n), np.linspace(-0.5, 0.5, n)
    return (x.ravel() for x in np.meshgrid(mus, ahs, indexing="ij"))


def child_baseline(job: str, n: int) -> None:
    sys.path.insert(0, str(HERE))
    import baseline_numpy as base

    params = base.paper_case(1)
    if job == "flutter":
        speed, _ = base.flutter_speed(params, MODES)
        print(json.dumps({"flutter_speed": speed,
                          "divergence_speed": base.divergence_speed(params, MODES)}))
    else:
        mus, ahs = _grid(n)
        speeds = [base.flutter_speed({**params, "mu": m, "a_h": a}, MODES)[0]
                  for m, a in zip(mus, ahs)]
        print(json.dumps({"wings": len(speeds)}))


def child_compile(program: str, n: int) -> None:
    """Print trace+lower and compile seconds of one program (no persistent cache)."""
    import jax
    import jax.numpy as jnp

    import aerojax as aj

    # the profile aerojax's own jit gives the program (aerojax/core/compile.py): one wing's
    # search and its derivative run once (latency); the batched sweep and the time
    # integration run long (throughput). Asked before the clock starts (it compiles a
    # trivial program once).
    profile = "throughput" if program in ("vmap", "lco") else "latency"
    options = aj.compiler_options(profile)
    nd = aj.paper_wing_parameters(1)
    wing = nd.to_wing()
    if program == "flutter":
        fun, args = (lambda w: aj.flutter(w, MODES).speed), (wing,)
    elif program == "flutter+grad":
        fun, args = jax.value_and_grad(lambda w: aj.flutter(w, MODES).speed), (nd,)
    elif program == "vmap":
        mus, ahs = _grid(n)
        P = jnp.stack([jnp.asarray(mus), jnp.asarray(ahs)], -1)

        def speed(p):
            return aj.flutter(nd.replace(mu=p[0], a_h=p[1]), MODES).speed

        fun, args = jax.vmap(speed), (P,)
    elif program in ("deformed", "deformed+grad"):
        import math

        def deformed(angle):
            return aj.flutter(wing, MODES, loads=aj.StaticLoads(root_angle=angle)).speed

        fun = deformed if program == "deformed" else jax.value_and_grad(deformed)
        args = (jnp.asarray(math.radians(ROOT_ANGLE_DEG)),)
    else:
        speed = SPEED_RATIO * float(aj.flutter(wing, MODES).speed)
        fun, args = (lambda w, u: aj.lco(w, u, MODES).tip_amplitude), (wing, speed)
    from aerojax.core.program_size import equation_count

    jitted = jax.jit(fun, compiler_options=options)
    t0 = time.perf_counter()
    lowered = jitted.lower(*args)
    t1 = time.perf_counter()
    compiled = lowered.compile()
    t2 = time.perf_counter()
    print(json.dumps({"lower": t1 - t0, "compile": t2 - t1,
                      "equations": equation_count(jax.make_jaxpr(fun)(*args)),
                      "hlo lines": compiled.as_text().count("\n")}))


# The parent: runs and times the children -----------------------------------------------

def _aerojax() -> list[str]:
    script = Path(sys.executable).with_name("aerojax")
    return [str(script)] if script.exists() else [sys.executable, "-m", "aerojax.cli"]


def _timed(cmd, cache=None) -> tuple[float, str]:
    env = dict(os.environ)
    for name in ("AEROJAX_CACHE_DIR", "JAX_COMPILATION_CACHE_DIR"):
        env.pop(name, None)
        if cache is not None:
            env[name] = str(cache)
    env.setdefault("AEROJAX_CACHE_DIR", "off")
    t = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=HERE)
    seconds = time.perf_counter() - t
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(map(str, cmd))} failed:\n{proc.stderr[-3000:]}")
    return seconds, proc.stdout


def _cold_warm(cmd, out: Path) -> tuple[float, float, str]:
    """A run in an empty cache folder, then one in the same folder."""
    cache = Path(tempfile.mkdtemp(prefix="aerojax-cache-"))
    try:
        cold, _ = _timed(cmd, cache)
        warm, stdout = _timed(cmd, cache)
    finally:
        shutil.rmtree(cache, ignore_errors=True)
        shutil.rmtree(out, ignore_errors=True)
    return cold, warm, stdout


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="runs of every job (median)")
    ap.add_argument("--quick", action="store_true",
                    help="one run of each job and an 11 x 11 sweep (the goals need 41 x 41)")
    ap.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    ap.add_argument("--n", type=int, default=41, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.repeats < 1:
        ap.error("--repeats must be at least 1")
    if args.quick:
        args.repeats, args.n = 1, 11
    if args.child:
        kind, job = args.child
        (child_baseline if kind == "baseline" else child_compile)(job, args.n)
        return
    # numpy's OpenBLAS threads spin after each call and steal time from XLA's on a small
    # machine (see flutter_speed.py); the matrices are 12 x 12: one thread loses nothing
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    n, wings = args.n, args.n**2
    me = [sys.executable, str(Path(__file__).resolve()), "--n", str(n), "--child"]
    out = Path(tempfile.gettempdir()) / f"aerojax-latency-{os.getpid()}"
    flutter = [*_aerojax(), "flutter", "--case", "1"]
    sweep = [*_aerojax(), "sweep", "--case", "1", "--param", f"mu=20:60:{n}",
             "--param", f"a_h=-0.5:0.5:{n}", "--out", str(out)]
    lco = [*_aerojax(), "lco", "--case", "1", "--speed-ratio", str(SPEED_RATIO)]
    pazy = [*_aerojax(), "flutter", "--wing", "pazy", "--aero", "theodorsen"]
    samples: dict[str, list[float]] = {}

    def add(key, value):
        samples.setdefault(key, []).append(value)

    print(f"aerojax latency: {args.repeats} run(s) of each job, fresh processes, "
          f"interleaved; {n} x {n} = {wings} wings in the sweeps", flush=True)
    for r in range(args.repeats):
        add("import jax", _timed([sys.executable, "-c", "import jax"])[0])
        for key, cmd in (("flutter", flutter), ("sweep", sweep), ("lco", lco),
                         ("pazy theodorsen", pazy)):
            cold, warm, stdout = _cold_warm(cmd, out)
            add(f"{key} cold", cold)
            add(f"{key} warm", warm)
            if key == "flutter":
                cli_line = next(ln for ln in stdout.splitlines() if "U_F =" in ln).strip()
        seconds, stdout = _timed([*me, "baseline", "flutter"])
        add("baseline flutter", seconds)
        base = json.loads(stdout)
        add("baseline sweep", _timed([*me, "baseline", "sweep"])[0])
        for program in COMPILED:
            timing = json.loads(_timed([*me, "compile", program])[1])
            add(f"{program} lower", timing["lower"])
            add(f"{program} compile", timing["compile"])
            add(f"{program} equations", timing["equations"])
            add(f"{program} hlo lines", timing["hlo lines"])
        print(f"  run {r + 1}/{args.repeats} done", flush=True)
    med = {k: statistics.median(v) for k, v in samples.items()}

    def runs(key):
        return " ".join(f"{x:.2f}" for x in samples[key])

    def verdict(ok):
        return "ok" if ok else "MISSED"

    print(f"\nwhole processes, median of {args.repeats} [s] (cold = empty compilation cache; "
          "runs in brackets)")
    def row(label, key, warm=True):
        cold_runs = runs(f"{key} cold" if warm else key)
        cold = med[f"{key} cold" if warm else key]
        second = f"{med[key + ' warm']:8.2f}" if warm else " " * 8
        brackets = f"{cold_runs} / {runs(key + ' warm')}" if warm else cold_runs
        print(f"  {label:44s} {cold:8.2f} {second}  [{brackets}]")

    print(f"  {'job':44s} {'cold':>8s} {'warm':>8s}")
    row('python -c "import jax"', "import jax", warm=False)
    row("aerojax flutter --case 1", "flutter")
    row(f"aerojax sweep --case 1 ({n} x {n})", "sweep")
    row(f"aerojax lco --case 1 --speed-ratio {SPEED_RATIO}", "lco")
    row("aerojax flutter --wing pazy --aero theodorsen", "pazy theodorsen")
    row("numpy/scipy flutter + divergence, case 1", "baseline flutter", warm=False)
    row(f"numpy/scipy loop over {wings} wings (U_F)", "baseline sweep", warm=False)
    print(f"  aerojax: {cli_line}; baseline: U_F = {base['flutter_speed']:.6f} m/s, "
          f"U_D = {base['divergence_speed']:.6f} m/s")

    jax_s = med["import jax"]
    print("\nratios")
    for key in ("cold", "warm"):
        above = med[f"flutter {key}"] - jax_s
        print(f"  aerojax flutter {key} - import jax: {above:6.2f} s   "
              f"(goal <= {GOALS['cli ' + key]} s: {verdict(above <= GOALS['cli ' + key])})")
    for key in ("cold", "warm"):
        above = med[f"lco {key}"] - jax_s
        print(f"  aerojax lco {key} - import jax:     {above:6.2f} s")
    pazy_cold, pazy_goal = med["pazy theodorsen cold"], GOALS["pazy theodorsen"]
    print(f"  Pazy Theodorsen flutter, whole process cold: {pazy_cold:6.2f} s   "
          f"(goal <= {pazy_goal} s: {verdict(pazy_cold <= pazy_goal)})")
    for key in ("cold", "warm"):
        ratio = med["baseline sweep"] / med[f"sweep {key}"]
        goal = GOALS[f"sweep {key}"]
        note = f"(goal >= {goal:g}x: {verdict(ratio >= goal)})" if n == 41 else "(goal: 41 x 41)"
        print(f"  sweep {key}: numpy loop / aerojax sweep process: {ratio:6.2f}x   {note}")

    print(f"\nfirst-call compile times, median of {args.repeats} [s] (fresh process each, no "
          "persistent cache; lower = trace + lower to StableHLO)")
    print(f"  {'program':40s} {'lower':>7s} {'compile':>8s} {'total':>7s} {'eqns':>6s} "
          f"{'HLO':>6s}  goal")
    for program, label in COMPILED.items():
        if program == "vmap":
            label = f"flutter speed of {wings} wings (vmap)"
        lower, comp = med[f"{program} lower"], med[f"{program} compile"]
        goal = GOALS[program]
        check = (f"<= {goal} s: compile {verdict(comp <= goal)}, "
                 f"total {verdict(lower + comp <= goal)}")
        if program == "vmap" and n != 41:
            check = f"(goal: 41 x 41) {check}"
        size = (f"{int(med[program + ' equations']):6d} {int(med[program + ' hlo lines']):6d}")
        print(f"  {label:40s} {lower:7.2f} {comp:8.2f} {lower + comp:7.2f} {size}  {check}")


if __name__ == "__main__":
    main()
