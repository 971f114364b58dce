"""``aerojax paper --out DIR``: the paper's results, written to DIR with a short summary.

The job is a list of steps, :data:`PAPER_STEPS`; each is ``step(out_dir: Path) ->
list[str]`` (summary lines) and writes its files into ``out_dir``. Later analyses append
their step to the list.
"""

from __future__ import annotations

import time
from pathlib import Path

from aerojax.cli import _common


def table2_step(out_dir: Path) -> list[str]:
    """Table 2 (both cases, six mode combinations): table2.txt, table2.json, table2.png."""
    from aerojax.cli.table2 import format_table, table2_rows
    from aerojax.plots.linear import table2_figure

    rows = table2_rows()
    (out_dir / "table2.txt").write_text(format_table(rows) + "\n")
    (out_dir / "table2.json").write_text(_common.dump_json(rows) + "\n")
    table2_figure(rows).savefig(out_dir / "table2.png", dpi=120)
    worst_f = max(abs(r["flutter_rel_error"]) for r in rows)
    worst_d = max(abs(r["divergence_rel_error"]) for r in rows)
    return [f"Table 2: {len(rows)} rows, max |rel. err| vs paper: flutter "
            f"{100 * worst_f:.3f} %, divergence {100 * worst_d:.3f} % -> "
            f"{out_dir / 'table2.txt'}, table2.json, table2.png"]


def stability_step(out_dir: Path) -> list[str]:
    """Figs. 3–5 (case 1) and 6–8 (case 2), modes 4-2-2: stability_case{1,2}.png."""
    import aerojax
    from aerojax.cli.stability import write_stability_plot

    lines = []
    for case, figs in ((1, "Figs. 3-5"), (2, "Figs. 6-8")):
        lines += write_stability_plot(
            out_dir / f"stability_case{case}.png", aerojax.paper_wing(case), (4, 2, 2),
            title=f"case {case}, modes 4-2-2 ({figs})")
    return lines


#: The steps of ``aerojax paper``, run in order.
PAPER_STEPS = [table2_step, stability_step]

from aerojax.cli._nonlinear_paper import nonlinear_step  # noqa: E402  (Figs. 9-32)

PAPER_STEPS.append(nonlinear_step)


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "paper", help="write the paper's results (Table 2, Figs. 3-8, ...) to a folder",
        description="Reproduce the paper's results into OUT: "
        + "; ".join((step.__doc__ or step.__name__).split("\n")[0] for step in PAPER_STEPS))
    parser.add_argument("--out", required=True, metavar="DIR", action=_common.Checked,
                        check=_common.out_folder, help="output folder (created if needed)")
    parser.set_defaults(func=run)


def run(args) -> int:
    out_dir = args.out
    out_dir.mkdir(parents=True, exist_ok=True)
    print(f"aerojax paper: writing to {out_dir}")
    for step in PAPER_STEPS:
        start = time.perf_counter()
        lines = step(out_dir)
        name = step.__name__.removesuffix("_step")
        for line in lines:
            print(f"[{name}] {line}")
        print(f"[{name}] done in {time.perf_counter() - start:.1f} s")
    return 0
