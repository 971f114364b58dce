"""``aerojax vg``: V-g / V-f data and figure with every branch named by the in-vacuo mode
it starts from (docs/theory.md §11.6).

    aerojax vg --wing pazy --out DIR [--modes 8 4 1] [--aero theodorsen]
               [--speeds START:STOP:N] [--max-frequency HZ] [--json]

Writes ``DIR/vg.csv`` (one row per speed and branch: speed [m/s], branch label, damping
Re λ [1/s], frequency [Hz], g = 2 Re λ/|Im λ|) and ``DIR/vg.png``; for the Pazy preset
(``--wing pazy``) the figure carries the published UM/NAST V-g curves. Prints a summary,
or with ``--json`` ONE JSON object (:func:`vg_report`).
"""

from __future__ import annotations

import csv
import io
import math

from aerojax.cli import _common

DEFAULT_MODES = (8, 4, 1)
#: Default speed range: ``reference_speed() × (START, STOP)`` on ``N`` speeds.
DEFAULT_RANGE = (0.01, 1.0, 100)
#: Presets drawn over the published curves, and the keyword of the published data.
PUBLISHED = {"pazy": False}
#: With the published curves and no --max-frequency: branches up to this factor times
#: the highest published frequency.
PUBLISHED_FREQUENCY_FACTOR = 1.25


def speeds_range(option: str, text: str):
    """``--speeds START:STOP:N``: 0 <= START < STOP, N >= 2 speeds, ends included."""
    start, stop, n = _common.parse_range(option, text)
    if start < 0:
        raise _common.refuse(option, text, "START must be >= 0 (speeds are >= 0 m/s)")
    if n < 2:
        raise _common.refuse(option, text, "N must be at least 2")
    return start, stop, n


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "vg", help="V-g / V-f curves with mode labels (OOP1, T1, ...)",
        description="Damping and frequency of every structural aeroelastic branch versus "
        "speed, each followed by its mode shape (MAC) and named after the in-vacuo mode "
        "it starts from; the Pazy preset over the published V-g curves.")
    _common.add_wing_arguments(parser)
    _common.add_modes_argument(parser, default=DEFAULT_MODES)
    _common.add_aero_argument(parser, default="theodorsen")
    checked = dict(action=_common.Checked)
    parser.add_argument("--speeds", metavar="START:STOP:N", default=None, check=speeds_range,
                        help="N speeds [m/s] from START to STOP, ends included (default: "
                        f"{DEFAULT_RANGE[0]:g} to {DEFAULT_RANGE[1]:g} x the wing's "
                        f"reference speed, {DEFAULT_RANGE[2]} speeds)", **checked)
    parser.add_argument("--max-frequency", metavar="HZ", default=None,
                        check=_common.numeric(above=0),
                        help="draw only branches whose in-vacuo frequency is at most HZ "
                        "(the CSV has all; default: all, or with the published curves up "
                        f"to {PUBLISHED_FREQUENCY_FACTOR:g} x their highest frequency)",
                        **checked)
    parser.add_argument("--out", required=True, metavar="DIR", check=_common.out_folder,
                        help="output folder for vg.csv and vg.png", **checked)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def vg_report(branches, *, label: str, modes, aero: str, files, published: bool) -> dict:
    """The ``--json`` object: the wing, the speed grid, each branch (label, in-vacuo
    frequency, start MAC) and every zero-damping crossing, interpolated on the grid."""
    speeds = branches.speeds
    return {
        "wing": label, "modes": list(modes), "aero": aero,
        "speeds": {"start": float(speeds[0]), "stop": float(speeds[-1]),
                   "count": int(speeds.size)},
        "branches": [{"label": name, "vacuum_frequency_hz": float(hz),
                      "start_mac": float(mac)} for name, hz, mac in
                     zip(branches.labels, branches.vacuum_frequency_hz, branches.start_mac)],
        "crossings": [{"label": name, "speed_m_s": speed, "frequency_hz": hz}
                      for name, speed, hz in branches.crossings()],
        "published_overlay": published,
        "files": [str(f) for f in files],
    }


def _modes_text(modes) -> str:
    """How the summary names the coordinates: "modes 4-2-2", "8-4-1 in-vacuo modes"."""
    text = str(modes)
    return f"modes {text}" if text[:1].isdigit() and "mode" not in text else text


def run(args) -> int:
    import numpy as np

    import aerojax
    from aerojax.model.real_wings import PAZY_VG_BRANCHES, pazy_published_vg
    from aerojax.plots.vg import labelled_vg_figure

    wing = _common.wing_from_args(args)
    modes = aerojax.as_model(wing).layout(_common.modes_from_args(args))  # a section: (h, α)
    if args.speeds is None:
        u_ref = float(aerojax.as_model(wing).reference_speed())
        start, stop, n = DEFAULT_RANGE[0] * u_ref, DEFAULT_RANGE[1] * u_ref, DEFAULT_RANGE[2]
    else:
        start, stop, n = args.speeds
    branches = aerojax.labelled_branches(wing, np.linspace(start, stop, n), modes,
                                         aero=args.aero)
    preset = str(args.wing) if args.wing is not None else None
    reference = None
    if preset in PUBLISHED:  # keyed by the mode each published branch starts from
        reference = {PAZY_VG_BRANCHES[k]: curve for k, curve in
                     pazy_published_vg(trailing_edge_mass=PUBLISHED[preset]).items()}
    max_hz = args.max_frequency
    if max_hz is None and reference is not None:
        max_hz = PUBLISHED_FREQUENCY_FACTOR * max(float(np.max(c[2])) for c in reference.values())
    crossings = [c for c in branches.crossings() if c[2] > 0]
    label = _common.wing_label(args, wing)
    fig = labelled_vg_figure(
        branches, reference=reference, max_frequency_hz=max_hz,
        flutter=crossings[0][1:] if crossings else None,
        title=f"{label}, {_modes_text(modes)}, {aerojax.as_aero(args.aero).label}")

    # The files' contents first, then the folder and the files (nothing half-written).
    speeds, damping = np.asarray(branches.speeds), np.asarray(branches.damping)
    hz, g = np.asarray(branches.frequency_hz), np.asarray(branches.g)

    def num(v):
        v = float(v)
        return repr(v) if math.isfinite(v) else ""

    table = io.StringIO()
    w = csv.writer(table)
    w.writerow(["speed_m_s", "branch", "damping_re_lambda_1_s", "frequency_hz", "g"])
    for i, u in enumerate(speeds):
        for j, name in enumerate(branches.labels):
            w.writerow([repr(float(u)), name, num(damping[i, j]), num(hz[i, j]), num(g[i, j])])
    image = io.BytesIO()
    fig.savefig(image, format="png", dpi=120)
    args.out.mkdir(parents=True, exist_ok=True)
    csv_path, png_path = args.out / "vg.csv", args.out / "vg.png"
    csv_path.write_text(table.getvalue(), newline="")
    png_path.write_bytes(image.getvalue())
    if args.json:
        print(_common.dump_json(vg_report(branches, label=label, modes=modes, aero=args.aero,
                                          files=(csv_path, png_path),
                                          published=reference is not None)))
        return 0
    first = (f"first zero-damping crossing: {crossings[0][0]} at {crossings[0][1]:.5g} m/s, "
             f"{crossings[0][2]:.4g} Hz" if crossings else "no branch crosses zero damping")
    names = ", ".join(branches.labels[:6]) + (", ..." if len(branches.labels) > 6 else "")
    print(f"aerojax vg: {label}, {_modes_text(modes)}, {args.aero}: "
          f"{len(branches.labels)} branches ({names}) "
          f"on {speeds.size} speeds {speeds[0]:.4g}..{speeds[-1]:.4g} m/s; {first}"
          + ("; over the published V-g curves" if reference is not None else "")
          + f" -> {csv_path}, {png_path.name}")
    return 0
