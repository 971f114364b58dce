"""Benchmark: LCO amplitudes by periodic orbits vs time marching (aerojax and scipy).

Case 1 wing, modes 4-2-2, quasi-steady aerodynamics, the 16 speeds of
``benchmarks/lco.py`` (1.0-1.15 U_F), the tip flap / twist / lag amplitudes (half
peak-to-peak) of the stable limit cycle computed three ways in the same run, each in its
own fresh process (launched by this script, persistent compilation cache off):

* ``orbits``: :func:`aerojax.lco_branch` (H = 12) from the Hopf point, then ONE
  ``jax.vmap`` of :func:`aerojax.periodic_orbit` (H = 8, ``--harmonics``; every orbit is
  still certified by its closure) over the 16 speeds, each started
  from the stable branch interpolated to its speed (:meth:`aerojax.LCOBranch.guess_at`:
  linear in U between the two stable branch points around it; docs/theory.md §12).
* ``march``: ONE ``jax.vmap`` of :func:`aerojax.lco` over the speeds, windows of 0.1 s
  sampled every 1e-4 s, settled when the tip amplitudes change by less than ``lco_rtol``
  (default 1e-5) between windows, ``t_max`` 20 s, from ``--disturbance`` (default 5 mm)
  of tip flap in flap mode 1 at rest, which reaches the large upper-branch cycle near U_F
  (the Hopf is subcritical: docs/theory.md §12.3). Under vmap every member runs until the
  slowest one stops.
* ``scipy``: a Python loop over the speeds of ``scipy.integrate.solve_ivp(DOP853)`` on
  ``benchmarks/baseline_numpy.py``'s ``nonlinear_rhs`` (numpy, written without aerojax),
  marching in the same windows with the same settle criterion (amplitudes by
  :func:`half_peak_to_peak`, parabolic peak refinement, as :func:`aerojax.lco` does), same
  disturbance, rtol 1e-8, atol 1e-12.

Timings: "first call" is trace + compile + run; "steady" the median of ``--repeats``
further calls in the same process; "whole process" the wall time from launching the
process to its first answer (for ``orbits`` that includes the branch). Amplitudes are
compared only where each method reached the stable cycle (marching: ``LCO`` within 1 % of
the orbit; orbits: ``converged`` with every non-trivial Floquet multiplier inside the unit
circle).

What to expect. ``lco_rtol = 1e-5`` already puts the settled amplitudes within ~1e-5 of
the orbits'; 1e-6 (``--lco-rtol 1e-6``) costs more windows and sits at the noise floor of
the windowed lag amplitude (~1e-6 window to window, the lag being ~20 µm), so a march can
fail to settle on a cycle it has reached. At 1.00 U_F (the Hopf point: linear growth rate
0) the march from 5 mm does not reach the upper-branch cycle within 20 s: with 1e-6 it
ends ``NOT_CONVERGED``, with 1e-5 it reports ``LCO`` on the slowly changing neutral
oscillation (amplitude ~1 % of the cycle's); that speed is not compared.

    python benchmarks/periodic_orbits.py [--quick] [--repeats 3] [--lco-rtol 1e-6]

``--quick`` runs 2 speeds (1.05, 1.10 U_F) with 1 repeat. Timings on a shared machine are
inflated by whatever else runs on it; the three processes run one after another.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import statistics
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # 24x24 matrices: BLAS threads only spin

import numpy as np  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import fresh_process  # noqa: E402
from fresh_process import emit, ratio  # noqa: E402

MODES = (4, 2, 2)
HARMONICS = 12  #: of the branch (it must resolve the orbits up to the upper fold)
#: of the 16 orbit solves: H = 8 certifies them (closure <= 4e-7) and agrees with H = 12
#: to 2e-6, inside the 1e-4 the comparison asks for; ``--harmonics 12`` for the default
ORBIT_HARMONICS = 8
RTOL, ATOL = 1e-8, 1e-12  #: marching tolerances (aerojax.lco's defaults)
SEGMENT, SAMPLE_DT, T_MAX, DECAY_RATIO = 0.1, 1e-4, 20.0, 1e-3  #: aerojax.lco's defaults
ACCURACY = 1e-4  #: relative agreement asked of the tip amplitudes
OTHER_STATE = 1e-2  #: a settled march further than this from the orbit found another state
DEFAULT_LCO_RTOL = 1e-5  #: the loosest settle criterion whose amplitudes meet ACCURACY
METHODS = ("orbits", "march", "scipy")


def speed_ratios(quick: bool) -> np.ndarray:
    return np.array([1.05, 1.10]) if quick else np.linspace(1.0, 1.15, 16)


# --- scipy baseline (no aerojax, no JAX) ------------------------------------------------------

def _peak(s: np.ndarray) -> np.ndarray:
    """Maximum along axis 0 refined by a parabola through the largest sample and its
    neighbours (the raw maximum at the window ends), as in :func:`aerojax.lco`."""
    p = s.shape[0]
    i = np.argmax(s, axis=0)
    j = np.clip(i, 1, p - 2)
    take = lambda k: np.take_along_axis(s, k[None], 0)[0]  # noqa: E731
    y0, ym, yp = take(j), take(j - 1), take(j + 1)
    curv = ym - 2 * y0 + yp
    refined = y0 - (ym - yp) ** 2 / (8 * np.where(curv < 0, curv, -1.0))
    return np.where((i > 0) & (i < p - 1) & (curv < 0), refined, np.max(s, axis=0))


def half_peak_to_peak(s: np.ndarray) -> np.ndarray:
    """``(max − min)/2`` along axis 0 with refined extrema."""
    return 0.5 * (_peak(s) + _peak(-s))


def scipy_lco(bl, params, speed, disturbance, t_max, lco_rtol):
    """One speed: windows of solve_ivp(DOP853) until the tip amplitudes settle (the
    criteria of :func:`aerojax.lco`); returns (status, tip amplitude (3,), t_end)."""
    import scipy.integrate

    nf, nt, nl = MODES
    n = nf + nt + nl
    shapes = np.zeros((3, n))
    shapes[0, :nf] = bl.bending_modes(np.ones(1), nf)[0]
    shapes[1, nf:nf + nt] = bl.torsion_modes(np.ones(1), nt)[0]
    shapes[2, nf + nt:] = bl.bending_modes(np.ones(1), nl)[0]
    y = np.zeros(2 * n)
    y[0] = disturbance / shapes[0, 0]  # the baseline's flap mode 1 is not normalized
    rhs = bl.nonlinear_rhs(params, float(speed), MODES)
    offsets = np.linspace(0.0, SEGMENT, int(round(SEGMENT / SAMPLE_DT)) + 1)
    span = params["span"]
    t, amp_prev, measure0 = 0.0, np.full(3, np.inf), None
    for _ in range(int(np.ceil(t_max / SEGMENT - 1e-9))):
        sol = scipy.integrate.solve_ivp(rhs, (t, t + SEGMENT), y, method="DOP853",
                                        t_eval=t + offsets, rtol=RTOL, atol=ATOL)
        t += SEGMENT
        tip = (shapes @ sol.y[:n]).T  # (p, 3)
        if sol.status != 0 or not np.all(np.isfinite(tip)) or np.max(
                np.abs(tip) / np.array([span, 1.0, span])) > 1.0:
            return "runaway", np.full(3, np.inf), t
        amp = half_peak_to_peak(tip)
        measure = amp[0] / span + amp[1]
        measure0 = measure if measure0 is None else measure0
        if measure < DECAY_RATIO * measure0:
            return "decayed", amp, t
        if np.max(np.abs(amp - amp_prev) / np.maximum(amp, 1e-300)) < lco_rtol:
            return "lco", amp, t
        y, amp_prev = sol.y[:, -1], amp
    return "not_converged", amp, t


def child_scipy(speeds, args) -> None:
    t0 = time.perf_counter()
    sys.path.insert(0, str(HERE))
    import baseline_numpy as bl
    import scipy.integrate  # noqa: F401

    t_import = time.perf_counter() - t0
    params = bl.paper_case(1)
    t0 = time.perf_counter()
    out = [scipy_lco(bl, params, u, args.disturbance, args.t_max, args.lco_rtol)
           for u in speeds]
    loop = time.perf_counter() - t0
    emit(dict(method="scipy", import_s=t_import, first_s=loop, steady_s=[loop],
               status=[o[0] for o in out], amplitude=[o[1].tolist() for o in out],
               t_end=[o[2] for o in out]))


# --- aerojax ---------------------------------------------------------------------------------

def _timed(fn, repeats):
    """(first call [s], steady-state times [s], last result)."""
    import jax

    t0 = time.perf_counter()
    res = jax.block_until_ready(fn())
    first = time.perf_counter() - t0
    emit({"answered": True})  # the parent's launch-to-answer clock stops here
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = jax.block_until_ready(fn())
        times.append(time.perf_counter() - t0)
    return first, times, res


def child_orbits(speeds, args) -> None:
    t0 = time.perf_counter()
    import jax
    import jax.numpy as jnp

    import aerojax

    t_import = time.perf_counter() - t0
    wing = aerojax.paper_wing(1)
    t0 = time.perf_counter()
    branch = aerojax.lco_branch(wing, MODES, harmonics=HARMONICS)
    t_branch = time.perf_counter() - t0
    guesses = [branch.guess_at(u) for u in speeds]  # interpolated on the stable branch
    states = jnp.stack([jnp.asarray(g[0]) for g in guesses])
    periods = jnp.asarray([float(g[1]) for g in guesses])
    run = jax.jit(jax.vmap(lambda u, s, p: aerojax.periodic_orbit(
        wing, u, MODES, guess=(s, p), harmonics=args.harmonics)))
    speeds_j = jnp.asarray(speeds)
    first, times, orb = _timed(lambda: run(speeds_j, states, periods), args.repeats)
    status = [aerojax.OrbitStatus.label_of(int(s)) for s in np.asarray(orb.status)]
    emit(dict(method="orbits", import_s=t_import, branch_s=t_branch, first_s=first,
               steady_s=times, status=status, stable=np.asarray(orb.stable).tolist(),
               amplitude=np.asarray(orb.tip_amplitude).tolist(),
               newton_steps=np.asarray(orb.newton_steps).tolist(),
               closure=np.asarray(orb.closure).tolist(),
               max_multiplier=np.asarray(orb.max_multiplier).tolist(),
               frequency_hz=np.asarray(orb.frequency_hz).tolist(),
               branch_points=len(branch.speed),
               branch_folds=branch.fold_speeds.tolist(), branch_stop=branch.stop,
               hopf_speed=branch.hopf_speed))


def child_march(speeds, args) -> None:
    t0 = time.perf_counter()
    import jax
    import jax.numpy as jnp

    import aerojax

    t_import = time.perf_counter() - t0
    wing = aerojax.paper_wing(1)
    y0 = aerojax.tip_flap_state(MODES, args.disturbance)
    run = jax.jit(jax.vmap(lambda u: aerojax.lco(
        wing, u, MODES, y0=y0, lco_rtol=args.lco_rtol, t_max=args.t_max, segment=SEGMENT,
        sample_dt=SAMPLE_DT, rtol=RTOL, atol=ATOL, n_stations=2)))
    speeds_j = jnp.asarray(speeds)
    first, times, res = _timed(lambda: run(speeds_j), args.repeats)
    status = [aerojax.LCOStatus.label_of(int(s)).lower() for s in np.asarray(res.status)]
    emit(dict(method="march", import_s=t_import, first_s=first, steady_s=times,
               status=status, amplitude=np.asarray(res.tip_amplitude).tolist(),
               t_end=np.asarray(res.t_end).tolist()))


# --- driver ----------------------------------------------------------------------------------

def run_child(method: str, speeds, args) -> dict:
    """Run one method in a fresh process; adds ``process_s`` (launch to answer)."""
    return fresh_process.run_child(__file__, method, [
        "--speeds", json.dumps([float(u) for u in speeds]), "--repeats",
        str(args.repeats), "--lco-rtol", repr(args.lco_rtol), "--t-max", repr(args.t_max),
        "--disturbance", repr(args.disturbance), "--harmonics", str(args.harmonics)])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="2 speeds, 1 repeat")
    ap.add_argument("--repeats", type=int, default=None, help="timed repeats (median)")
    ap.add_argument("--lco-rtol", type=float, default=DEFAULT_LCO_RTOL,
                    help="marching settle criterion")
    ap.add_argument("--t-max", type=float, default=T_MAX, help="marching limit [s]")
    ap.add_argument("--disturbance", type=float, default=5e-3,
                    help="marching start: tip flap in flap mode 1 [m]")
    ap.add_argument("--harmonics", type=int, default=ORBIT_HARMONICS,
                    help=f"H of the 16 orbit solves (default {ORBIT_HARMONICS}; the branch "
                    f"uses {HARMONICS})")
    ap.add_argument("--child", choices=METHODS, help=argparse.SUPPRESS)
    ap.add_argument("--speeds", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.repeats is None:
        args.repeats = 1 if args.quick else 3
    if args.child:
        {"orbits": child_orbits, "march": child_march, "scipy": child_scipy}[args.child](
            json.loads(args.speeds), args)
        return 0

    import jax

    import aerojax

    print(f"jax {jax.__version__} on {jax.devices()[0].platform}; {os.cpu_count()} CPUs; "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')!r}")
    u_f = float(aerojax.flutter(aerojax.paper_wing(1), MODES).speed)
    ratios = speed_ratios(args.quick)
    speeds = ratios * u_f
    print(f"case 1, modes 4-2-2, quasi-steady, U_F = {u_f:.4f} m/s; {len(speeds)} speeds "
          f"{ratios[0]:.2f}-{ratios[-1]:.2f} U_F; branch H = {HARMONICS}, orbits H = "
          f"{args.harmonics}; marching "
          f"lco_rtol {args.lco_rtol:g}, t_max {args.t_max:g} s, windows {SEGMENT} s, "
          f"start {args.disturbance * 1e3:g} mm tip flap, rtol {RTOL:g}, atol {ATOL:g}")
    res = {}
    for method in METHODS:
        res[method] = run_child(method, speeds, args)
        r = res[method]
        steady = statistics.median(r["steady_s"])
        extra = (f"lco_branch {r['branch_s']:.2f} s ({r['branch_points']} points, folds at "
                 + ", ".join(f"{u / u_f:.4f}" for u in r["branch_folds"]) + " U_F); "
                 if method == "orbits" else "")
        timing = (f"loop {steady:.2f} s" if method == "scipy" else
                  f"first call {r['first_s']:.2f} s, compile ≈ {r['first_s'] - steady:.2f} s, "
                  f"steady {steady:.3f} s (median of {len(r['steady_s'])}: "
                  + ", ".join(f"{t:.3f}" for t in r["steady_s"]) + ")")
        print(f"{method:6s}: import {r['import_s']:.2f} s; {extra}{timing}; whole process "
              f"{r['process_s']:.2f} s")
    o, m, s = res["orbits"], res["march"], res["scipy"]
    print(f"orbits: Newton steps {min(o['newton_steps'])}-{max(o['newton_steps'])}, closure "
          f"<= {max(o['closure']):.1e}, max |multiplier| {min(o['max_multiplier']):.3f}-"
          f"{max(o['max_multiplier']):.3f}")
    for name, r in (("march", m), ("scipy", s)):
        print(f"{name}: settled after " + ", ".join(
            f"{t:.1f}" for t in r["t_end"]) + " s of simulated time (sum "
            f"{sum(r['t_end']):.1f} s)")

    amp = {k: np.asarray(res[k]["amplitude"]) for k in METHODS}
    same = {"orbits": np.array([st == "converged" and sb for st, sb in
                                zip(o["status"], o["stable"], strict=True)]),
            "march": np.array([st == "lco" for st in m["status"]]),
            "scipy": np.array([st == "lco" for st in s["status"]])}
    ref = np.where(np.abs(amp["orbits"]) > 0, np.abs(amp["orbits"]), np.inf)
    rel_m = np.abs(amp["march"] - amp["orbits"]) / ref
    rel_s = np.abs(amp["scipy"] - amp["orbits"]) / ref
    for name, rel in (("march", rel_m), ("scipy", rel_s)):
        # "lco" more than OTHER_STATE away from the orbit: a march that settled on another
        # state (at U_F, the neutral Hopf-point oscillation of the disturbance)
        other = same[name] & same["orbits"] & np.any(rel > OTHER_STATE, axis=1)
        for i in np.flatnonzero(other):
            print(f"{name} at {ratios[i]:.3f} U_F: 'lco' on another state (tip twist "
                  f"{np.degrees(amp[name][i, 1]):.3g} deg, the orbit's "
                  f"{np.degrees(amp['orbits'][i, 1]):.3g} deg): not compared")
        same[name] &= ~other
    print("U/U_F  Newton  orbit: flap [mm] twist [deg] lag [um]  status  | "
          "march rel. diff (f, t, l)  status | scipy rel. diff (f, t, l)  status")
    for i, r in enumerate(ratios):
        a = amp["orbits"][i]
        print(f"{r:.3f}  {o['newton_steps'][i]:6d}  {a[0] * 1e3:9.5f} "
              f"{np.degrees(a[1]):10.5f} {a[2] * 1e6:9.4f}  {o['status'][i][:9]:9s}"
              f"{'' if o['stable'][i] else ' (unst.)'} | "
              + " ".join(f"{v:.1e}" for v in rel_m[i]) + f"  {m['status'][i]:13s} | "
              + " ".join(f"{v:.1e}" for v in rel_s[i]) + f"  {s['status'][i]}")
    for name, rel in (("march", rel_m), ("scipy", rel_s)):
        both = same["orbits"] & same[name]
        left = [f"{r:.3f}" for r, b in zip(ratios, both, strict=True) if not b]
        worst = float(np.max(rel[both])) if both.any() else float("nan")
        print(f"orbits vs {name}: max relative amplitude difference {worst:.2e} over "
              f"{int(both.sum())} speeds where both reached the stable cycle "
              f"({'within' if worst <= ACCURACY else 'OUTSIDE'} {ACCURACY:g})"
              + (f"; not compared: {', '.join(left)} U_F" if left else ""))
    both = same["march"] & same["scipy"]
    if both.any():
        rel = np.abs(amp["march"] - amp["scipy"])[both] / np.abs(amp["scipy"][both])
        print(f"march vs scipy: max relative amplitude difference {rel.max():.2e}")

    o_st, m_st, s_loop = (statistics.median(r["steady_s"]) for r in (o, m, s))
    print("speed-up of the periodic orbits (vmapped periodic_orbit, guesses from the branch):")
    print(f"  vs scipy loop: steady {ratio(s_loop, o_st)}; including compile "
          f"{ratio(s_loop, o['first_s'])}; including compile and lco_branch "
          f"{ratio(s_loop, o['first_s'] + o['branch_s'])}; whole process "
          f"{ratio(s['process_s'], o['process_s'])}")
    print(f"  vs aerojax marching: steady {ratio(m_st, o_st)}; including compile "
          f"{ratio(m['first_s'], o['first_s'])}; including compile and lco_branch "
          f"{ratio(m['first_s'], o['first_s'] + o['branch_s'])}; whole process "
          f"{ratio(m['process_s'], o['process_s'])}")
    print(f"aerojax marching vs scipy loop: steady {ratio(s_loop, m_st)}; including compile "
          f"{ratio(s_loop, m['first_s'])}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
