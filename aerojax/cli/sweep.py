"""``aerojax sweep``: flutter over a parameter grid (Fig. 33), CSV + plot.

    aerojax sweep --case 1 --param mu=20:60:41 --param a_h=-0.5:0.5:41 --out DIR

``--param FIELD=START:STOP:N`` (N evenly spaced values, ends included; repeat for a tensor
grid) over the wing's parameters: NondimensionalWing fields, or a station table's fields
and entries (``gj[3]``, ``masses.mass[0]``). Writes ``DIR/sweep.csv`` (one row per point: the
swept fields, flutter speed [m/s] and frequency [Hz] — empty where not found —, status,
divergence speed, divergence_first, and ``dU_F/d<p>`` columns for ``--sensitivities``)
and ``DIR/sweep.png``. ``--aero`` picks the aerodynamic model (default quasi_steady).

Static loads (docs/theory.md §13) can be swept instead: ``--param root_angle=0:7:15``
(degrees), ``gravity=…`` [m/s²], ``tip_force=…`` [N, up], ``tip_moment=…`` [N·m, nose up]
give the flutter of the deformed wing at each point (:func:`load_sweep`: one compiled
``aerojax.flutter(..., loads=...)`` called point by point, or ``jax.vmap`` of it over
chunks of the grid); their CSV columns are
``root_angle_deg``, ``gravity_m_s2``, ``tip_force_n``, ``tip_moment_nm``, with
``static_tip_deflection_m`` [m, up] and ``static_tip_twist_deg`` [deg] added; the
divergence columns are each loaded wing's static limit (the lowest speed without a stable
equilibrium, :func:`aerojax.static_limit`; det K(U) = 0 at zero load). A load
parameter is not combined with a wing parameter, ``--sensitivities`` or ``--distributed``
(refused).

``--distributed`` splits the grid over several processes, one per host (run the same
command in each; only process 0 writes): ``--coordinator HOST:PORT`` (process 0's),
``--num-processes N`` and ``--process-id I``, each defaulting to ``$AEROJAX_COORDINATOR``,
``$AEROJAX_NUM_PROCESSES``, ``$AEROJAX_PROCESS_ID`` or what JAX detects (SLURM, Open MPI).
"""

from __future__ import annotations

import csv
import functools
import math

from aerojax.cli import _common


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "sweep", help="flutter speed over a parameter grid (Fig. 33)",
        description="Flutter and divergence over a tensor grid of wing parameters "
        "(the paper's Fig. 33), one batched, jit-compiled call per chunk.")
    _common.add_wing_arguments(parser)
    _common.add_modes_argument(parser)
    _common.add_aero_argument(parser)
    checked = dict(action=_common.Checked)
    parser.add_argument("--param", required=True, metavar="FIELD=A:B:N", append=True,
                        check=functools.partial(_common.parse_range, field=True),
                        help="a swept field and its grid, e.g. mu=20:60:41 (repeatable)",
                        **checked)
    parser.add_argument("--sensitivities", default=(), metavar="P1,P2", check=_common.names,
                        help="add dU_F/dp columns for these fields (exact derivatives)",
                        **checked)
    parser.add_argument("--out", required=True, metavar="DIR", check=_common.out_folder,
                        help="output folder for sweep.csv and sweep.png", **checked)
    group = parser.add_argument_group(
        "across processes", "one process per host, each solving its share of the grid on "
        "its own devices; the options default to the environment, then to what JAX detects "
        "(SLURM, Open MPI)")
    group.add_argument("--distributed", action="store_true",
                       help="split the grid over the processes; only process 0 writes")
    group.add_argument("--coordinator", metavar="HOST:PORT", check=_address,
                       help="process 0's address and a free port ($AEROJAX_COORDINATOR)",
                       **checked)
    group.add_argument("--num-processes", metavar="N", check=_common.numeric(
        integer=True, at_least=1), help="number of processes ($AEROJAX_NUM_PROCESSES)",
        **checked)
    group.add_argument("--process-id", metavar="I", check=_common.numeric(
        integer=True, at_least=0), help="this process, 0..N-1 ($AEROJAX_PROCESS_ID)",
        **checked)
    parser.set_defaults(func=run)


_DISTRIBUTED = ("--coordinator", "--num-processes", "--process-id")


def _address(option: str, text: str) -> str:
    from aerojax.studies.sweep import is_address

    if not is_address(text):
        raise _common.refuse(option, text, "it must be HOST:PORT (process 0's address and a "
                             "free port)")
    return text


def start_distributed(args) -> int:
    """Join the processes of ``--distributed`` (before any JAX computation); this
    process's id. Without ``--distributed`` its options are refused."""
    given = getattr(args, "_given", {})
    if not args.distributed:
        for option in _DISTRIBUTED:
            if option in given:
                raise _common.refuse(option, given[option], "it applies only with "
                                     "--distributed")
        return 0
    from aerojax.studies.sweep import initialize_distributed

    rank, _ = initialize_distributed(args.coordinator, args.num_processes, args.process_id,
                                     names=_DISTRIBUTED)
    return rank


#: Most grid points one sweep may have.
MAX_POINTS = 10**7


def sweep_grid(args, nd) -> dict:
    """``{field: values}`` of the ``--param`` options, checked against the wing ``nd``."""
    import numpy as np

    texts = _common.given_texts(args, "--param")
    for n, (a, b, _) in args.param:
        _common.check_fields("--param", texts[n], [n], nd)
        _common.check_values("--param", texts[n], nd, {n: (a, b)})
    _common.check_values("--param", " --param ".join(texts.values()), nd,
                         {n: (a, b) for n, (a, b, _) in args.param})
    if math.prod(k for _, (_, _, k) in args.param) > MAX_POINTS:
        raise _common.refuse("--param", " --param ".join(texts.values()),
                             f"the grid must have at most {MAX_POINTS} points")
    _common.check_fields("--sensitivities", ",".join(args.sensitivities),
                         args.sensitivities, nd)
    return {n: np.linspace(a, b, k) for n, (a, b, k) in args.param}


#: Swept load parameters: ``--param`` name -> (StaticLoads field, CSV column, unit scale
#: from the command line's unit to the API's, allowed range).
LOAD_PARAMS = {"root_angle": ("root_angle", "root_angle_deg", math.pi / 180, (-90.0, 90.0)),
               "gravity": ("gravity", "gravity_m_s2", 1.0, (0.0, math.inf)),
               "tip_force": ("tip_force", "tip_force_n", 1.0, (-math.inf, math.inf)),
               "tip_moment": ("tip_moment", "tip_moment_nm", 1.0, (-math.inf, math.inf))}
#: Grid points per call of :func:`load_sweep`. 1: the program of ``aerojax flutter
#: --root-angle`` (compiled once, shared) called point by point — on a 2-core CPU 0.16 s a
#: point against 0.40 s a point for ``jax.vmap`` over 16 (whose lax.cond and while loops
#: run every branch and iteration for all points), and no second compilation (≈ 40 s).
LOAD_CHUNK = 1


def load_grid(args) -> dict | None:
    """``{param: values}`` (command-line units) when every ``--param`` is a load parameter
    (:data:`LOAD_PARAMS`), None when none is; a mix, or an option that does not apply to
    load sweeps, is refused."""
    import numpy as np

    texts = _common.given_texts(args, "--param")
    loads = [n for n, _ in args.param if n in LOAD_PARAMS]
    if not loads:
        return None
    others = [n for n, _ in args.param if n not in LOAD_PARAMS]
    if others:
        raise _common.refuse("--param", texts[others[0]], f"a wing parameter cannot be swept "
                             f"together with the load parameter {loads[0]} (sweep either "
                             "wing parameters or loads: " + ", ".join(LOAD_PARAMS) + ")")
    for option, bad in (("--sensitivities", bool(args.sensitivities)),
                        ("--distributed", args.distributed)):
        if bad:
            given = ",".join(args.sensitivities) if option == "--sensitivities" else ""
            raise _common.refuse(option, given, f"it does not apply to a load sweep "
                                 f"(--param {texts[loads[0]]})")
    for n, (a, b, _) in args.param:
        lo, hi = LOAD_PARAMS[n][3]
        if not (lo <= a and b <= hi):
            unit = {"root_angle": " deg", "gravity": " m/s^2"}.get(n, "")
            raise _common.refuse("--param", texts[n], f"{n} must lie in {lo:g}..{hi:g}{unit}")
    if math.prod(k for _, (_, _, k) in args.param) > MAX_POINTS:
        raise _common.refuse("--param", " --param ".join(texts.values()),
                             f"the grid must have at most {MAX_POINTS} points")
    return {n: np.linspace(a, b, k) for n, (a, b, k) in args.param}


def load_sweep(wing, modes, grid: dict, *, aero="quasi_steady", chunk: int = LOAD_CHUNK):
    """:func:`aerojax.load_sweep` over ``grid`` ``{param: values}`` in command-line units
    (:data:`LOAD_PARAMS`: degrees for the root angle); the result named and valued by the
    CSV columns (``root_angle_deg``, …)."""
    import dataclasses

    import jax.numpy as jnp

    from aerojax.studies.sweep import load_sweep as sweep_loads

    si = {LOAD_PARAMS[n][0]: [v * LOAD_PARAMS[n][2] for v in values]
          for n, values in grid.items()}
    result, static = sweep_loads(wing, si, modes, aero=aero, chunk=chunk)
    return dataclasses.replace(
        result, names=tuple(LOAD_PARAMS[n][1] for n in grid),
        axes=tuple(jnp.asarray(v, dtype=jnp.float64) for v in grid.values())), static


def run(args) -> int:
    rank = start_distributed(args)
    try:
        return _run(args, rank)
    finally:
        if args.distributed:  # every process leaves together (process 0 hosts the service)
            import jax

            jax.distributed.shutdown()


def _run(args, rank: int) -> int:
    import numpy as np

    import aerojax
    from aerojax.plots.sweep import sweep_figure

    wing = _common.wing_from_args(args)
    loads = load_grid(args)
    sens = args.sensitivities
    static = {}
    if loads is not None:
        res, static = load_sweep(wing, _common.modes_from_args(args), loads, aero=args.aero)
    else:
        nd = _common.parameters_of(wing)
        grid = sweep_grid(args, nd)
        res = aerojax.sweep(nd, grid, _common.modes_from_args(args), sensitivities=sens,
                            aero=args.aero, distributed=args.distributed)
    if rank != 0:  # process 0 writes the output of all
        return 0
    args.out.mkdir(parents=True, exist_ok=True)
    points = res.grid()
    cols = list(res.names) + ["flutter_speed", "flutter_frequency_hz", "status",
                              "divergence_speed", "divergence_first"] + [f"dU_F/d{s}"
                                                                         for s in sens]
    cols += list(static)
    from aerojax.linear.flutter import status_label

    def num(x):
        return "" if not math.isfinite(float(x)) else repr(float(x))

    with open(args.out / "sweep.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for idx in np.ndindex(*np.shape(res.speed)):
            row = [repr(float(points[n][idx])) for n in res.names]
            row += [num(res.speed[idx]), num(res.frequency_hz[idx]),
                    status_label(res.status[idx]), num(res.divergence_speed[idx]),
                    str(bool(res.divergence_first[idx]))]
            row += [num(res.sensitivities[s][idx]) for s in sens]
            row += [num(v[idx]) for v in static.values()]
            w.writerow(row)
    if len(res.names) <= 2:
        sweep_figure(res, title=f"{_common.wing_label(args, wing)}: flutter speed ({args.aero})",
                     path=args.out / "sweep.png")
    print(f"aerojax sweep: {np.size(res.speed)} points, "
          f"{int(np.sum(np.asarray(res.found)))} with flutter, "
          f"{int(np.sum(np.asarray(res.divergence_first)))} divergence first -> "
          f"{args.out / 'sweep.csv'}")
    return 0
