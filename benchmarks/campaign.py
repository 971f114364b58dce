"""Random-wing campaign: aerojax's default flutter search against the independent reference.

Samples wings (or typical sections) from the distribution of ``tests/reference.py``,
solves them with aerojax batched (``jax.vmap`` over chunks, as a user would), runs the
numpy/scipy reference on each, adjudicates every disagreement on a fine grid, and prints
the counts. Examples::

    python benchmarks/campaign.py --wings 600 --aero quasi_steady --modes 4 2 2 --seed 0
    python benchmarks/campaign.py --wings 100 --aero wagner --modes 3 3 1
    python benchmarks/campaign.py --wings 50 --aero theodorsen --section --dump bad.jsonl
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # small matrices: no BLAS threads

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

import aerojax  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests"))
import reference as ref  # noqa: E402

KINDS = ("wrong_status", "speed_off", "not_converged", "not_converged_other")


def solve_batched(wings, modes, aero, chunk):
    """aerojax.flutter over ``wings`` (same pitch_rate_moment), vmapped in chunks of
    ``chunk`` (the last one padded). Returns (per-wing results, seconds of the first call
    beyond a warm one (compilation), warm seconds per wing)."""
    fn = jax.vmap(lambda w: aerojax.flutter(w, modes, aero=aero))
    out, first, warm, solved = [], 0.0, 0.0, 0
    for i in range(0, len(wings), chunk):
        part = wings[i:i + chunk]
        padded = part + [part[-1]] * (chunk - len(part))
        stacked = jax.tree_util.tree_map(lambda *x: jnp.stack(x), *padded)
        t0 = time.perf_counter()
        res = jax.block_until_ready(fn(stacked))
        dt = time.perf_counter() - t0
        if i == 0:  # time the first chunk again, warm
            t0 = time.perf_counter()
            jax.block_until_ready(fn(stacked))
            first, dt = dt - (time.perf_counter() - t0), time.perf_counter() - t0
        warm += dt
        solved += chunk
        out += [jax.tree_util.tree_map(lambda x, j=j: x[j], res) for j in range(len(part))]
    return out, first, warm / solved


def same_result(a, b, speed_rtol=1e-10, frequency_rtol=1e-9):
    """Equal statuses, and speeds and frequencies within the tolerances."""
    if int(a.status) != int(b.status):
        return False
    for x, y, tol in ((a.speed, b.speed, speed_rtol),
                      (a.frequency, b.frequency, frequency_rtol)):
        x, y = float(x), float(y)
        if not (x == y or (np.isnan(x) and np.isnan(y)) or abs(x / y - 1) <= tol):
            return False
    return True


def run(args):
    rng = np.random.default_rng(args.seed)
    kind = "section" if args.section else "wing"
    prm = {"random": None, "on": True, "off": False}[args.pitch_rate_moment]
    params = [ref.sample(rng, kind, prm) for _ in range(args.wings)]
    modes = tuple(args.modes)
    results = [None] * len(params)
    t_compile, per_wing = 0.0, []
    for flag in (False, True):
        idx = [i for i, p in enumerate(params) if p["pitch_rate_moment"] == flag]
        if not idx:
            continue
        res, first, warm = solve_batched([ref.build(params[i]) for i in idx], modes,
                                         args.aero, args.chunk)
        for i, r in zip(idx, res):
            results[i] = r
        t_compile += first
        per_wing += [warm] * len(idx)

    counts = dict.fromkeys(("agree", "reference_wrong", "ambiguous", "unresolved") + KINDS, 0)
    worst_speed = worst_freq = 0.0
    worst_ok = (0.0, 0.0)
    bad, t_ref, t_adj, mismatches = [], 0.0, 0.0, []
    for i, (p, r) in enumerate(zip(params, results)):
        wing = ref.build(p)
        t0 = time.perf_counter()
        coarse = ref.reference_flutter(wing, modes, args.aero, float(r.u_max),
                                       start=args.start, n=args.n_ref)
        t_ref += time.perf_counter() - t0
        cmp = ref.compare(r, coarse)
        truth = coarse
        if cmp.kind == "ambiguous":
            counts["ambiguous"] += 1
            verdict = None
        elif cmp.kind == "agree":
            counts["agree"] += 1
            verdict = None
        else:
            t0 = time.perf_counter()
            verdict = ref.adjudicate(wing, modes, args.aero, r, coarse=coarse,
                                     n=args.n_ref, n_fine=args.n_fine)
            t_adj += time.perf_counter() - t0
            truth = verdict.truth
            if verdict.outcome == "aerojax_wrong":
                other = verdict.kind == "not_converged" and truth.status != ref.FOUND
                counts["not_converged_other" if other else verdict.kind] += 1
            else:
                counts[verdict.outcome] += 1
        if int(r.status) == 0 and truth.status == 0 and not truth.ambiguous:
            errors = (abs(float(r.speed) / truth.speed - 1),
                      abs(float(r.frequency) / truth.frequency - 1))
            worst_speed, worst_freq = max(worst_speed, errors[0]), max(worst_freq, errors[1])
            if verdict is None or verdict.outcome == "reference_wrong":
                worst_ok = (max(worst_ok[0], errors[0]), max(worst_ok[1], errors[1]))
        if verdict is not None and verdict.outcome in ("aerojax_wrong", "unresolved"):
            bad.append(dict(index=i, params=p, constructor=ref.constructor(p),
                            outcome=verdict.outcome, kind=verdict.kind,
                            aerojax=dict(status=int(r.status), speed=float(r.speed),
                                         frequency=float(r.frequency)),
                            truth=dict(status=truth.status, speed=truth.speed,
                                       frequency=truth.frequency, ambiguous=truth.ambiguous),
                            detail=verdict.detail))
        if args.single:
            single = aerojax.flutter(wing, modes, aero=args.aero)
            if not same_result(r, single):
                mismatches.append((i, int(single.status), float(single.speed),
                                   ref.compare(single, truth).kind))
        if args.verbose and (i + 1) % 25 == 0:
            print(f"  ... {i + 1} wings, reference {t_ref:.1f} s", flush=True)
        if args.verbose and verdict is not None:
            print(f"  [{i}] {verdict.outcome}/{verdict.kind}: {ref.describe(r, truth)}",
                  flush=True)

    n = len(params)
    wrong = sum(counts[k] for k in KINDS)
    label = "typical section" if args.section else f"modes {'-'.join(map(str, modes))}"
    print(f"campaign: {args.aero}, {label}, seed {args.seed}, "
          f"pitch_rate_moment {args.pitch_rate_moment}, aerojax {aerojax.__version__}")
    print(f"  wings {n}: agree {counts['agree'] + counts['reference_wrong']} "
          f"(of which the coarse reference erred {counts['reference_wrong']}), "
          f"disagree {wrong} [wrong confident status {counts['wrong_status']}, "
          f"speed off {counts['speed_off']}, not_converged on a clean crossing "
          f"{counts['not_converged']}, not_converged elsewhere "
          f"{counts['not_converged_other']}], ambiguous {counts['ambiguous']}, "
          f"unresolved {counts['unresolved']}")
    print(f"  worst relative error where both found: speed {worst_speed:.3e}, "
          f"frequency {worst_freq:.3e} (among the agreeing: {worst_ok[0]:.3e}, "
          f"{worst_ok[1]:.3e})")
    print(f"  time per wing: aerojax batched {np.mean(per_wing) * 1e3:.3f} ms (vmap of "
          f"{args.chunk}, warm; compilation {t_compile:.1f} s), reference "
          f"{t_ref / n * 1e3:.1f} ms, adjudication {t_adj:.1f} s in all")
    if args.single:
        print(f"  batched != single call: {len(mismatches)} of {n}")
        for i, status, speed, kind in mismatches:
            r = results[i]
            print(f"  - [{i}] batched {ref.STATUS_NAMES[int(r.status)]} {float(r.speed):.10g}, "
                  f"single {ref.STATUS_NAMES[status]} {speed:.10g} (single vs truth: {kind})"
                  f"\n      {ref.constructor(params[i])}")
    for b in bad:
        a, t = b["aerojax"], b["truth"]
        print(f"  - [{b['index']}] {b['outcome']}/{b['kind']}: aerojax "
              f"{ref.STATUS_NAMES[a['status']]} {a['speed']:.10g} m/s {a['frequency']:.10g} "
              f"rad/s; truth {ref.STATUS_NAMES[t['status']]} {t['speed']:.10g} m/s "
              f"{t['frequency']:.10g} rad/s; {b['detail']}\n      {b['constructor']}")
    if args.dump:
        with open(args.dump, "a") as fh:
            for b in bad:
                fh.write(json.dumps(dict(b, aero=args.aero, modes=list(modes),
                                         seed=args.seed)) + "\n")
    return counts


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--wings", type=int, default=600)
    parser.add_argument("--aero", default="quasi_steady",
                        choices=("quasi_steady", "wagner", "theodorsen"))
    parser.add_argument("--modes", type=int, nargs=3, default=(4, 2, 2))
    parser.add_argument("--section", action="store_true", help="typical sections")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--chunk", type=int, default=32, help="wings per vmapped call")
    parser.add_argument("--pitch-rate-moment", default="random", choices=("random", "on", "off"))
    parser.add_argument("--start", type=float, default=None,
                        help="lowest searched speed / u_max (default: aerojax's)")
    parser.add_argument("--n-ref", type=int, default=3000, help="reference grid speeds")
    parser.add_argument("--n-fine", type=int, default=50000, help="adjudication grid speeds")
    parser.add_argument("--dump", help="append the disagreeing wings to this JSON-lines file")
    parser.add_argument("--single", action="store_true",
                        help="also solve each wing alone and count batched != single")
    parser.add_argument("--verbose", action="store_true")
    run(parser.parse_args(argv))


if __name__ == "__main__":
    main()
