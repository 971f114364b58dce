"""``aerojax sensitivity``: exact spanwise sensitivities of the flutter speed, CSV + figure.

    aerojax sensitivity --wing pazy --out DIR [--modes 6 3 1] [--aero quasi_steady]

For a station-table wing (``--wing pazy | pazy-te-mass | tang-dowell`` or a ``[stations]``
wing file) writes ``DIR/sensitivity.csv`` (one row per element: its span, dU_F/d of each of
GJ, EI_flap, EI_lag, mass, inertia and cg_offset, and the same per unit length),
``DIR/masses.csv`` (one row per concentrated mass: dU_F/d of its mass, chordwise offset and
station) and ``DIR/sensitivity.png`` (docs/theory.md §11.5).
"""

from __future__ import annotations

import csv
import math

from aerojax.cli import _common


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "sensitivity", help="exact spanwise sensitivities of the flutter speed",
        description="dU_F with respect to every element and concentrated mass of a "
        "station-table wing (one reverse-mode pass through the flutter search).")
    _common.add_wing_arguments(parser)
    _common.add_modes_argument(parser)
    _common.add_aero_argument(parser)
    parser.add_argument("--out", required=True, metavar="DIR", check=_common.out_folder,
                        action=_common.Checked,
                        help="output folder for sensitivity.csv, masses.csv, sensitivity.png")
    parser.set_defaults(func=run)


def run(args) -> int:
    import numpy as np

    import aerojax
    from aerojax.linear.flutter import status_label
    from aerojax.plots.spanwise import sensitivity_figure
    from aerojax.studies.spanwise_sensitivity import ELEMENT_FIELDS, MASS_FIELDS

    wing = _common.wing_from_args(args)
    if not isinstance(wing, aerojax.SpanwiseWing):
        raise _common.refuse("--wing" if args.wing is not None else "--case",
                             args.wing if args.wing is not None else str(args.case),
                             "aerojax sensitivity needs a station-table wing (pazy, "
                             "pazy-te-mass, tang-dowell or a [stations] wing file)")
    sens = aerojax.flutter_sensitivity(wing, _common.modes_from_args(args), aero=args.aero)
    args.out.mkdir(parents=True, exist_ok=True)

    def num(v):
        v = float(v)
        return repr(v) if math.isfinite(v) else ""

    x = np.asarray(sens.stations)
    with open(args.out / "sensitivity.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["element", "x_start_m", "x_end_m"] + [f"dU_F/d{k}" for k in ELEMENT_FIELDS]
                   + [f"dU_F/d{k}_per_m" for k in ELEMENT_FIELDS])
        densities = {k: np.asarray(sens.density(k)) for k in ELEMENT_FIELDS}
        for e in range(x.size - 1):
            w.writerow([e, repr(float(x[e])), repr(float(x[e + 1]))]
                       + [num(sens.element[k][e]) for k in ELEMENT_FIELDS]
                       + [num(densities[k][e]) for k in ELEMENT_FIELDS])
    with open(args.out / "masses.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["mass", "station_m"] + [f"dU_F/d{k}" for k in MASS_FIELDS])
        for p, station in enumerate(np.asarray(sens.mass_stations)):
            w.writerow([p, repr(float(station))] + [num(sens.masses[k][p]) for k in MASS_FIELDS])
    label = _common.wing_label(args, wing)
    sensitivity_figure(sens, title=f"{label} ({args.aero})", path=args.out / "sensitivity.png")
    speed = float(sens.speed)
    found = f"U_F = {speed:.6g} m/s" if math.isfinite(speed) else "flutter not found"
    print(f"aerojax sensitivity: {label}, {found} ({status_label(sens.status)}); "
          f"{x.size - 1} elements, {np.size(sens.mass_stations)} masses -> "
          f"{args.out / 'sensitivity.csv'}")
    return 0
