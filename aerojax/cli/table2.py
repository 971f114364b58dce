"""``aerojax table2``: the paper's Table 2 — flutter and divergence speeds of both wings for
all six mode combinations — computed by aerojax beside the published values.

    aerojax table2 [--json]
"""

from __future__ import annotations

from aerojax.cli import _common


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "table2", help="reproduce the paper's Table 2 (convergence in mode counts)",
        description="Flutter and divergence speeds of the paper's two wings for the six "
        "mode combinations of its Table 2, beside the published values (docs/theory.md §9.2).")
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")
    parser.set_defaults(func=run)


def table2_rows(cases=(1, 2), modes_list=None) -> list[dict]:
    """Table 2 computed by aerojax, one dict per (case, modes).

    Keys: ``case``, ``modes`` (``"4-2-2"``), ``flutter``, ``flutter_frequency_hz``,
    ``divergence`` (aerojax, m/s / Hz; None if not found), ``paper_flutter``,
    ``paper_divergence`` (:mod:`aerojax.model.paper_data`), ``flutter_rel_error``,
    ``divergence_rel_error`` ((aerojax − paper)/paper).
    """
    import aerojax
    from aerojax.model.paper_data import TABLE2_MODES, table2

    rows = []
    for case in cases:
        wing = aerojax.paper_wing(case)
        for modes in modes_list or TABLE2_MODES:
            fl = aerojax.flutter(wing, modes)
            dv = aerojax.divergence(wing, modes)
            paper = table2(case, modes)
            paper_f, paper_d = paper if paper is not None else (None, None)
            u_f, u_d = _common.finite_or_none(fl.speed), _common.finite_or_none(dv.speed)
            rows.append({
                "case": case, "modes": "-".join(map(str, modes)),
                "flutter": u_f,
                "flutter_frequency_hz": _common.finite_or_none(fl.frequency_hz),
                "divergence": u_d,
                "paper_flutter": paper_f, "paper_divergence": paper_d,
                "flutter_rel_error": _common.relative_error(u_f, paper_f),
                "divergence_rel_error": _common.relative_error(u_d, paper_d),
            })
    return rows


def _speed(x) -> str:
    return "not found" if x is None else f"{x:.3f}"


def format_table(rows: list[dict]) -> str:
    """Table 2 as aligned text, with the largest relative errors underneath."""
    from aerojax.model.paper_data import PAPER_RTOL

    head = (f"{'case':>4}  {'modes':<6} {'U_F aerojax':>11} {'U_F paper':>10} {'rel. err':>9}"
            f"   {'U_D aerojax':>11} {'U_D paper':>10} {'rel. err':>9}")
    lines = ["Table 2 (Eskandary et al. 2012): flutter U_F and divergence U_D speeds [m/s]",
             head, "-" * len(head)]
    for r in rows:
        lines.append(
            f"{r['case']:>4}  {r['modes']:<6} {_speed(r['flutter']):>11} "
            f"{_speed(r['paper_flutter']):>10} {_common.percent(r['flutter_rel_error']):>9}"
            f"   {_speed(r['divergence']):>11} {_speed(r['paper_divergence']):>10} "
            f"{_common.percent(r['divergence_rel_error']):>9}")
    lines.append("-" * len(head))
    for key, label in (("flutter_rel_error", "flutter"), ("divergence_rel_error", "divergence")):
        errors = [abs(r[key]) for r in rows if r[key] is not None]
        if errors:
            lines.append(f"max |rel. err| {label:<10}: {100 * max(errors):.3f} % "
                         f"(agreement shown: {100 * PAPER_RTOL:.1f} %)")
    return "\n".join(lines)


def run(args) -> int:
    rows = table2_rows()
    print(_common.dump_json(rows) if args.json else format_table(rows))
    return 0
