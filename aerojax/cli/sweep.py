"""``aerojax sweep``: flutter over a parameter grid (Fig. 33), CSV + plot.

    aerojax sweep --case 1 --param mu=20:60:41 --param a_h=-0.5:0.5:41 --out DIR

``--param FIELD=START:STOP:N`` (N evenly spaced values, ends included; repeat for a tensor
grid) over NondimensionalWing fields. Writes ``DIR/sweep.csv`` (one row per point: the
swept fields, flutter speed [m/s] and frequency [Hz] — empty where not found —, status,
divergence speed, divergence_first, and ``dU_F/d<p>`` columns for ``--sensitivities``)
and ``DIR/sweep.png``. ``--aero`` picks the aerodynamic model (default quasi_steady).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from . import _common


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "sweep", help="flutter speed over a parameter grid (Fig. 33)",
        description="Flutter and divergence over a tensor grid of wing parameters "
        "(the paper's Fig. 33), one batched, jit-compiled call per chunk.")
    _common.add_wing_arguments(parser)
    _common.add_modes_argument(parser)
    _common.add_aero_argument(parser)
    parser.add_argument("--param", action="append", required=True, metavar="FIELD=A:B:N",
                        help="a swept field and its grid, e.g. mu=20:60:41 (repeatable)")
    parser.add_argument("--sensitivities", default="", metavar="P1,P2",
                        help="add dU_F/dp columns for these fields (exact derivatives)")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help="output folder for sweep.csv and sweep.png")
    parser.set_defaults(func=run)


def parse_param(text: str):
    """``FIELD=A:B:N`` → (field, list of N values)."""
    import numpy as np

    from aerojax._errors import AerojaxInputError

    try:
        name, spec = text.split("=", 1)
        a, b, n = spec.split(":")
        a, b, n = float(a), float(b), int(n)
    except ValueError:
        raise AerojaxInputError(f"--param {text!r} is not allowed: it must be FIELD=START:"
                                "STOP:N, e.g. mu=20:60:41") from None
    if n < 1 or not (math.isfinite(a) and math.isfinite(b)):
        raise AerojaxInputError(f"--param {text!r} is not allowed: N must be >= 1 and the "
                                "ends finite")
    return name.strip(), np.linspace(a, b, n)


def run(args) -> int:
    import numpy as np

    import aerojax
    from aerojax.plots.sweep import sweep_figure

    wing = _common.wing_from_args(args)
    nd = wing.to_nondimensional() if isinstance(wing, aerojax.Wing) else wing
    grid = dict(parse_param(p) for p in args.param)
    sens = tuple(s for s in args.sensitivities.split(",") if s)
    res = aerojax.sweep(nd, grid, _common.modes_from_args(args), sensitivities=sens,
                        aero=args.aero)
    args.out.mkdir(parents=True, exist_ok=True)
    points = res.grid()
    cols = list(res.names) + ["flutter_speed", "flutter_frequency_hz", "status",
                              "divergence_speed", "divergence_first"] + [f"dU_F/d{s}"
                                                                         for s in sens]
    from aerojax.flutter import status_label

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
            w.writerow(row)
    if len(res.names) <= 2:
        sweep_figure(res, title=f"{_common.wing_label(args, wing)}: flutter speed ({args.aero})",
                     path=args.out / "sweep.png")
    print(f"aerojax sweep: {np.size(res.speed)} points, "
          f"{int(np.sum(np.asarray(res.found)))} with flutter, "
          f"{int(np.sum(np.asarray(res.divergence_first)))} divergence first -> "
          f"{args.out / 'sweep.csv'}")
    return 0
