"""``aerojax bifurcation``: LCO amplitude versus speed (the paper's Figs. 14–19).

    aerojax bifurcation --case 1 --ratios 1.0:1.15:16 --out DIR

Runs :func:`aerojax.lco` vmapped over the speeds (in batches of ``--batch`` speeds, one
compiled program; a progress bar on stderr counts the batches), and writes
``DIR/bifurcation.csv`` (one row per speed: status, tip amplitudes, means, frequency) and
``DIR/bifurcation.png`` (amplitude versus U/U_F with the statuses). The summary names the
bounded-LCO range and where the response first runs away.
"""

from __future__ import annotations

import csv
import functools
import sys

from aerojax.cli import _common
from aerojax.cli.lco import add_lco_options, initial_state_from_args, result_row

CSV_COLUMNS = ("speed_ratio", "speed", "status", "tip_flap_amplitude_m",
               "tip_twist_amplitude_deg", "tip_lag_amplitude_m", "tip_flap_mean_m",
               "tip_twist_mean_deg", "tip_lag_mean_m", "frequency_hz", "t_end")
#: ``--ratios`` default (START, STOP, N) and the most speeds one sweep may have.
DEFAULT_RATIOS = (1.0, 1.15, 16)
MAX_SPEEDS = 10_000


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "bifurcation", help="LCO amplitude versus speed (vmapped sweep, CSV + plot)",
        description="Sweep the nonlinear LCO solver over U/U_F ratios; write a CSV and a "
        "plot of the tip amplitudes versus U/U_F with the statuses.")
    _common.add_wing_arguments(parser)
    _common.add_modes_argument(parser)
    checked = dict(action=_common.Checked)
    parser.add_argument("--ratios", default=DEFAULT_RATIOS, metavar="START:STOP:N",
                        check=functools.partial(_common.parse_range, above=0,
                                                max_count=MAX_SPEEDS),
                        help="N speed ratios U/U_F from START to STOP (default 1.0:1.15:16)",
                        **checked)
    parser.add_argument("--out", required=True, metavar="DIR", check=_common.out_folder,
                        help="output folder (created if needed)", **checked)
    parser.add_argument("--batch", default=8, metavar="B",
                        check=_common.numeric(integer=True, at_least=1),
                        help="speeds per vmapped call (default 8)", **checked)
    add_lco_options(parser)
    parser.set_defaults(func=run)


def _progress(done: int, total: int, width: int = 30) -> None:
    filled = int(width * done / total)
    sys.stderr.write(f"\r  [{'#' * filled}{'.' * (width - filled)}] {done}/{total} speeds")
    if done == total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def sweep(wing, modes, speeds, *, y0, t_max, rtol, batch: int, progress=True,
          aero="quasi_steady"):
    """:func:`aerojax.lco` over ``speeds`` in vmapped batches (the last one padded so that
    every batch has the same shape and reuses one compilation); a stacked LCOResult.
    ``aero``: the time-domain aerodynamic model (quasi_steady or wagner)."""
    import jax
    import jax.numpy as jnp
    import numpy as np

    import aerojax

    speeds = np.asarray(speeds, dtype=float)
    batch = max(1, min(batch, speeds.size))
    run = jax.vmap(lambda u: aerojax.lco(wing, u, modes, y0=y0, t_max=t_max, rtol=rtol,
                                         aero=aero))
    parts = []
    for start in range(0, speeds.size, batch):
        chunk = speeds[start:start + batch]
        padded = np.concatenate([chunk, np.full(batch - chunk.size, chunk[-1])])
        out = run(jnp.asarray(padded))
        parts.append(jax.tree_util.tree_map(lambda a, k=chunk.size: a[:k], out))
        if progress:
            _progress(start + chunk.size, speeds.size)
    return jax.tree_util.tree_map(lambda *a: jnp.concatenate(a), *parts)


def summary_lines(ratios, rows) -> list[str]:
    """Bounded-LCO range and first runaway of a sweep."""
    lco = [r for r, row in zip(ratios, rows) if row["status"] == "lco"]
    runaway = [r for r, row in zip(ratios, rows) if row["status"] == "runaway"]
    lines = []
    if lco:
        lines.append(f"bounded LCO from {min(lco):.4f} to {max(lco):.4f} U_F")
    else:
        lines.append("no bounded LCO in the sweep")
    if runaway:
        first = min(runaway)
        below = [r for r in lco if r < first]
        lines.append(f"runaway from {first:.4f} U_F"
                     + (f" (threshold between {max(below):.4f} and {first:.4f} U_F)"
                        if below else ""))
    counts = {s: sum(row["status"] == s for row in rows) for s in
              ("decayed", "lco", "not_converged", "runaway")}
    lines.append("statuses: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    return lines


def run(args) -> int:
    import jax
    import numpy as np

    import aerojax
    from aerojax import AerojaxInputError

    wing = _common.wing_from_args(args)
    if not isinstance(wing, aerojax.Wing | aerojax.NondimensionalWing):
        raise _common.refuse("--wing", args.wing, "aerojax bifurcation needs a wing (--case, "
                             "goland, hale or a wing file); for a typical section use "
                             "aerojax lco")
    wing, modes = aerojax.as_wing(wing), _common.modes_from_args(args)
    ratios = np.linspace(*args.ratios)
    y0 = initial_state_from_args(args, modes)
    u_f = _common.finite_or_none(aerojax.flutter(wing, modes).speed)
    if u_f is None:
        raise AerojaxInputError("this wing has no flutter speed below the search limit, so "
                                "--ratios (multiples of U_F) cannot be used")
    out_dir = args.out
    label = _common.wing_label(args, wing)
    print(f"aerojax bifurcation: {label}, modes {'-'.join(map(str, modes))}, "
          f"U_F = {u_f:.4f} m/s, {ratios.size} speeds {ratios[0]:.4f}-{ratios[-1]:.4f} U_F")
    results = sweep(wing, modes, ratios * u_f, y0=y0, t_max=args.t_max, rtol=args.rtol,
                    batch=args.batch)
    out_dir.mkdir(parents=True, exist_ok=True)  # only now: bad input leaves nothing behind
    rows = [result_row(jax.tree_util.tree_map(lambda a, i=i: a[i], results), u_f)
            for i in range(ratios.size)]
    csv_path = out_dir / "bifurcation.csv"
    with open(csv_path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=CSV_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: ("" if row[k] is None else row[k]) for k in CSV_COLUMNS})
    from aerojax.plots.nonlinear import bifurcation_figure

    png = out_dir / "bifurcation.png"
    bifurcation_figure(ratios, results, title=f"{label}: LCO amplitude vs U/U_F").savefig(
        png, dpi=120)
    for line in summary_lines(ratios, rows):
        print(f"  {line}")
    print(f"  -> {csv_path}, {png}")
    return 0
