"""``aerojax stability``: eigenvalue branches of the linear system versus speed — damping,
frequency and root locus (the paper's Figs. 3–5 for case 1, 6–8 for case 2).

    aerojax stability --case 1 --plot out.png [--u-min 0] [--u-max 240] [--points 400]
"""

from __future__ import annotations

from aerojax.cli import _common

DEFAULT_POINTS = 400
MAX_POINTS = 100_000
#: Default plot range ends this factor beyond the larger of U_F and U_D.
RANGE_FACTOR = 1.15


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "stability", help="damping, frequency and root locus versus speed (Figs. 3-8)",
        description="Eigenvalues of the linear aeroelastic system over a speed range, "
        "tracked into continuous branches; flutter and divergence marked.")
    _common.add_wing_arguments(parser)
    _common.add_modes_argument(parser)
    _common.add_aero_argument(parser)
    checked = dict(action=_common.Checked)
    parser.add_argument("--plot", metavar="OUT.png", default=None, check=_common.plot_file,
                        help="write the three-panel figure here (png, pdf, svg, ...)", **checked)
    parser.add_argument("--u-min", default=0.0, metavar="M/S",
                        check=_common.numeric(at_least=0),
                        help="lowest speed [m/s] (default 0)", **checked)
    parser.add_argument("--u-max", default=None, metavar="M/S", check=_common.numeric(above=0),
                        help=f"highest speed [m/s] (default {RANGE_FACTOR} x the larger of "
                        "the flutter and divergence speeds)", **checked)
    parser.add_argument("--points", default=DEFAULT_POINTS,
                        check=_common.numeric(integer=True, at_least=3, at_most=MAX_POINTS),
                        help=f"number of speeds (default {DEFAULT_POINTS})", **checked)
    parser.set_defaults(func=run)


def stability_data(wing, modes, *, u_min: float = 0.0, u_max: float | None = None,
                   points: int = DEFAULT_POINTS, aero: str = "quasi_steady",
                   values: bool = True):
    """Tracked eigenvalue branches on ``points`` speeds in [u_min, u_max], with the flutter
    and divergence results (searched on their default range). ``values=False``: the
    branches' shapes only (``jax.eval_shape``: traced, not compiled or run).

    Returns ``(branches, flutter_result, divergence_result)``.
    """
    import jax
    import jax.numpy as jnp

    import aerojax
    from aerojax import AerojaxInputError
    from aerojax.core.errors import check_scalar
    from aerojax.model.structure import as_model

    wing = as_model(wing)  # a Wing or a TypicalSection
    check_scalar("u_min", u_min, nonnegative=True)
    if u_max is not None:
        check_scalar("u_max", u_max, positive=True)
    if isinstance(points, bool) or not isinstance(points, int) or points < 3:
        raise AerojaxInputError(f"points = {points!r} is not allowed: it must be an integer >= 3")
    fl = aerojax.flutter(wing, modes, aero=aero)
    dv = aerojax.divergence(wing, modes)
    if u_max is None:
        found = [float(r.speed) for r in (fl, dv) if bool(r.found)]
        u_max = RANGE_FACTOR * max(found) if found else float(fl.u_max)
    if not u_max > u_min:
        raise AerojaxInputError(
            f"u_max = {u_max!r} is not allowed: it must exceed u_min = {u_min!r}")
    speeds = jnp.linspace(u_min, u_max, points)
    if values:
        return aerojax.eigenvalues(wing, speeds, modes, aero=aero), fl, dv
    shapes = jax.eval_shape(lambda s: aerojax.eigenvalues(wing, s, modes, aero=aero), speeds)
    return aerojax.EigenBranches(speeds, shapes.values), fl, dv


def write_stability_plot(path, wing, modes, *, title: str, **range_options) -> list[str]:
    """Compute :func:`stability_data`, save the figure to ``path``; return summary lines."""
    from aerojax.plots.linear import stability_figure

    branches, fl, dv = stability_data(wing, modes, **range_options)
    fig = stability_figure(branches, flutter=fl, divergence=dv, title=title)
    path = _common.output_path(path)
    fig.savefig(path, dpi=120)
    return [f"{title}: {_boundaries(fl, dv)} -> {path}"]


def _boundaries(fl, dv) -> str:
    from aerojax.linear.flutter import status_label

    parts = []
    if bool(fl.found):
        parts.append(f"U_F = {float(fl.speed):.3f} m/s at {float(fl.frequency_hz):.2f} Hz")
    else:
        parts.append(f"flutter {status_label(fl.status)}")
    parts.append(f"U_D = {float(dv.speed):.3f} m/s" if bool(dv.found)
                 else f"divergence {status_label(dv.status)}")
    return ", ".join(parts)


def run(args) -> int:
    if args.u_max is not None and not args.u_max > args.u_min:
        raise _common.refuse("--u-max", f"{args.u_max:g}",
                             f"it must exceed --u-min = {args.u_min:g}")
    wing = _common.wing_from_args(args)
    modes = _common.modes_from_args(args)
    title = f"{_common.wing_label(args, wing)}, modes {modes}: linear stability"
    options = dict(u_min=args.u_min, u_max=args.u_max, points=args.points, aero=args.aero)
    if args.plot is not None:
        for line in write_stability_plot(args.plot, wing, modes, title=title, **options):
            print(line)
        return 0
    branches, fl, dv = stability_data(wing, modes, values=False, **options)  # not plotted
    speeds = branches.speeds
    print(f"{title}: {_boundaries(fl, dv)}")
    print(f"  {len(speeds)} speeds in [{float(speeds[0]):.3f}, {float(speeds[-1]):.3f}] m/s, "
          f"{branches.values.shape[1]} eigenvalue branches; "
          "add --plot OUT.png to draw damping, frequency and root locus")
    return 0
