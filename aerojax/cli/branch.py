"""``aerojax branch``: the branch of limit cycles born at the flutter speed.

    aerojax branch --case 1 --out DIR
    aerojax branch --case 2 --no-march --json --out DIR

Follows the LCO branch from the Hopf point at U_F by pseudo-arclength continuation of
periodic orbits (:func:`aerojax.lco_branch`, docs/theory.md §12.3), through its folds,
with the Floquet stability of every orbit; then, unless ``--no-march``, integrates
:func:`aerojax.lco` at ``--march-ratios`` (vmapped, :func:`aerojax.cli.bifurcation.sweep`)
to overlay what time marching finds. Writes ``DIR/branch.csv`` (one row per branch point,
:meth:`aerojax.LCOBranch.rows`), ``DIR/branch.json`` (the summary and the rows, and the
marching rows) and ``DIR/branch.png`` (:func:`aerojax.plots.branch.branch_figure`), only
once everything has been computed. Prints the Hopf point, its criticality, the folds
(m/s and U/U_F) and why the continuation stopped; one progress line per branch point on
stderr. ``--json`` prints ONE object instead: the summary keys of
:meth:`aerojax.LCOBranch.summary` plus ``fold_speed_ratios``, ``wing``, ``modes``,
``aero``, ``harmonics``, ``marching`` (null with ``--no-march``) and ``rows`` (exactly the
keys of :meth:`~aerojax.LCOBranch.rows`).
"""

from __future__ import annotations

import functools
import math
import sys

from aerojax.cli import _common

#: ``--march-ratios`` default: N ratios from START to at most STOP — to 1.02 × the last fold
#: of the branch (at least 1.05) when it has one, so that the bounded LCOs, the fold and
#: the runaway past it are all sampled.
DEFAULT_MARCH_RATIOS = (0.99, 1.2, 8)


def default_march_ratios(branch):
    """(START, STOP, N) of the default time-marching speeds for ``branch``."""
    start, stop, n = DEFAULT_MARCH_RATIOS
    folds = [float(r) for r in branch.speed_ratio[branch.folds] if r > 1.0]
    if folds:
        stop = min(stop, max(1.05, 1.02 * max(folds)))
    return start, stop, n
MAX_MARCH_SPEEDS = 10_000


def _speed_range(option: str, text: str):
    """``--speed-range LO:HI``: ratios of U_F with LO < 1 < HI."""
    lo, hi = _common.parse_range(option, text, count=False, above=0)
    if not lo < 1.0 < hi:
        raise _common.refuse(option, text, "it must hold the flutter speed: LO < 1 < HI "
                             "(ratios of U_F)")
    return lo, hi


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "branch", help="LCO branch from the Hopf point: folds, stability (CSV, JSON, plot)",
        description="Continue the branch of limit cycles from the flutter (Hopf) point "
        "through its folds, with Floquet stability; overlay time-marching LCOs; write "
        "branch.csv, branch.json and branch.png into --out.")
    _common.add_wing_arguments(parser)
    _common.add_modes_argument(parser)
    _common.add_aero_argument(parser, time_domain=True)
    checked = dict(action=_common.Checked)
    parser.add_argument("--harmonics", default=12, metavar="H",
                        check=_common.numeric(integer=True, at_least=2, at_most=200),
                        help="Fourier harmonics of each orbit (default 12)", **checked)
    parser.add_argument("--max-points", default=120, metavar="N",
                        check=_common.numeric(integer=True, at_least=2, at_most=100_000),
                        help="most branch points (default 120)", **checked)
    parser.add_argument("--speed-range", default=None, metavar="LO:HI",
                        check=_speed_range, help="stop when the branch leaves LO..HI, "
                        "ratios of U_F (default 0.5:2)", **checked)
    march = parser.add_mutually_exclusive_group()
    march.add_argument("--no-march", action="store_true",
                       help="skip the time-marching overlay")
    march.add_argument("--march-ratios", default=None, metavar="START:STOP:N",
                       check=functools.partial(_common.parse_range, above=0,
                                               max_count=MAX_MARCH_SPEEDS),
                       help="U/U_F of the time-marching points (default 8 from 0.99 to "
                       "1.02 x the last fold, at most 1.2)",
                       **checked)
    parser.add_argument("--batch", default=8, metavar="B",
                        check=_common.numeric(integer=True, at_least=1),
                        help="time-marching speeds per vmapped call (default 8)", **checked)
    parser.add_argument("--out", required=True, metavar="DIR", check=_common.out_folder,
                        help="output folder (created if needed, only on success)", **checked)
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object instead of the text summary")
    parser.set_defaults(func=run)


def _finite(value):
    """JSON-ready: floats that are inf/nan become None; other values as they are."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def report_of(branch, *, label, modes, aero, harmonics, marching_rows=None) -> dict:
    """The ``--json`` object (and branch.json): summary keys, context, rows."""
    u_f = branch.hopf_speed
    report = dict(branch.summary())
    report["fold_speed_ratios"] = [u / u_f for u in report["fold_speeds"]]
    report.update(wing=label, modes=list(modes), aero=aero, harmonics=int(harmonics))
    report["marching"] = marching_rows
    report["rows"] = [{k: _finite(v) for k, v in row.items()} for row in branch.rows()]
    return report


def summary_lines(branch) -> list[str]:
    """Hopf point, criticality, folds and why the continuation stopped."""
    u_f = branch.hopf_speed
    stable = int(sum(bool(s) for s in branch.stable))
    lines = [f"Hopf point         U_F = {u_f:.6g} m/s, f_F = {branch.hopf_frequency_hz:.5g} Hz:"
             f" {branch.criticality}"]
    for i in branch.folds:
        lines.append(f"fold               U = {float(branch.speed[i]):.6g} m/s "
                     f"({float(branch.speed_ratio[i]):.4f} U_F), tip twist "
                     f"{math.degrees(float(branch.tip_amplitude[i, 1])):.3g} deg")
    if not len(branch.folds):
        lines.append("fold               none on the computed branch")
    for i, e in enumerate(branch.events):
        if e not in (None, "hopf", "fold"):
            lines.append(f"{e.replace('_', '-'):<19}U = {float(branch.speed[i]):.6g} m/s "
                         f"({float(branch.speed_ratio[i]):.4f} U_F)")
    lines.append(f"points             {len(branch.speed)} ({stable} stable, "
                 f"{len(branch.speed) - stable} unstable)")
    lines.append(f"stopped            {branch.stop}")
    return lines


def run(args) -> int:
    import jax
    import numpy as np

    import aerojax
    from aerojax import AerojaxInputError
    from aerojax.cli.bifurcation import summary_lines as marching_lines
    from aerojax.cli.bifurcation import sweep
    from aerojax.cli.lco import result_row
    from aerojax.model.structure import model_and_layout

    model = _common.wing_from_args(args)
    requested = _common.modes_from_args(args)
    wing, modes = model_and_layout(model, requested)  # a typical section: its own layout
    label = _common.wing_label(args, wing)
    hopf = aerojax.flutter(model, requested, aero=args.aero)
    u_f = _common.finite_or_none(hopf.speed)
    if u_f is None or not bool(np.asarray(hopf.found)):
        raise AerojaxInputError(f"{label} has no flutter speed below the search limit "
                                f"(aero {args.aero}): an LCO branch starts at the flutter "
                                "(Hopf) point")
    speed_range = None if args.speed_range is None else tuple(r * u_f for r in args.speed_range)
    names = "-".join(map(str, requested)) if modes.spanwise else "typical section"
    if not args.json:
        print(f"aerojax branch: {label}, modes {names}, {args.aero}, H = {args.harmonics}")
    sys.stderr.write(f"  continuing the LCO branch from U_F = {u_f:.6g} m/s\n")
    branch = aerojax.lco_branch(
        model, requested, aero=args.aero, harmonics=args.harmonics, speed_range=speed_range,
        max_points=args.max_points, hopf=hopf,
        progress=lambda line: (sys.stderr.write(f"  {line}\n"), sys.stderr.flush()))
    marching = marching_rows = None
    if not args.no_march:
        ratios = np.linspace(*(args.march_ratios or default_march_ratios(branch)))
        sys.stderr.write(f"  time marching at {ratios.size} speeds "
                         f"{ratios[0]:.4f}-{ratios[-1]:.4f} U_F\n")
        results = sweep(wing, modes, ratios * u_f, y0=None, t_max=None, rtol=1e-8,
                        batch=args.batch, aero=args.aero)
        marching = (ratios, results)
        marching_rows = [result_row(jax.tree_util.tree_map(lambda a, i=i: a[i], results), u_f)
                         for i in range(ratios.size)]
    report = report_of(branch, label=label, modes=requested, aero=args.aero,
                       harmonics=args.harmonics, marching_rows=marching_rows)
    text = _common.dump_json(report)
    from aerojax.plots.branch import branch_figure

    fig = branch_figure(branch, marching, title=f"{label}: LCO branch ({names}, {args.aero}, "
                        f"H = {args.harmonics})")
    out_dir = args.out
    out_dir.mkdir(parents=True, exist_ok=True)  # only now: bad input leaves nothing behind
    branch.write_csv(out_dir / "branch.csv")
    (out_dir / "branch.json").write_text(text + "\n")
    fig.savefig(out_dir / "branch.png", dpi=120)
    if args.json:
        print(text)
        return 0
    for line in summary_lines(branch):
        print(f"  {line}")
    if marching_rows is not None:
        for line in marching_lines(marching[0], marching_rows):
            print(f"  time marching      {line}")
    print(f"  -> {out_dir / 'branch.csv'}, branch.json, branch.png")
    return 0
