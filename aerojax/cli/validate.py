"""``aerojax validate``: the published benchmarks of docs/theory.md §9.6 and the real-wing
checks of §11.4, recomputed.

    aerojax validate
    aerojax validate --json

Prints one row per published number (case, quantity, published value, aerojax value,
relative error, tolerance, result; :mod:`aerojax.studies.validation`). Known deviations
(Pazy divergence, Tang–Dowell frequencies; explained in docs/theory.md §11.4) read
"outside (docs/theory.md §11.4)" and pass while within their documented outer bound. Exit
code 0 when every row passes, 1 otherwise.
"""

from __future__ import annotations

from aerojax.cli import _common


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "validate", help="recompute the published benchmark cases (Goland, HALE, Pazy, ...)",
        description="Lee-Price-Wong and Hodges-Pierce typical sections, Goland and "
        "Patil-Hodges-Cesnik HALE wings (published flutter/divergence); a cantilever with a "
        "tip mass and a shaft with a tip inertia (classic frequency equations); the Pazy wing "
        "(UM/NAST in-vacuo frequencies, NASTRAN SOL145 and UM/NAST flutter and divergence) and "
        "the Tang-Dowell wing (measured frequencies) vs aerojax. Known deviations (Pazy "
        "divergence, Tang-Dowell) are shown as 'outside (docs/theory.md §11.4)' and fail "
        "only beyond their documented outer bound.")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object (a list of rows) instead of the table")
    parser.set_defaults(func=run)


def run(args) -> int:
    from aerojax.studies.validation import all_passed, format_table, validation_table

    rows = validation_table()
    if args.json:
        print(_common.dump_json({"rows": [
            {"case": r.case, "quantity": r.quantity, "published": r.published,
             "aerojax": _common.finite_or_none(r.value),
             "relative_error": _common.finite_or_none(r.relative_error),
             "tolerance": r.criterion, "kind": r.kind,
             "bound": _common.finite_or_none(r.bound),
             "within_tolerance": r.within_tolerance, "result": r.result,
             "passed": r.passed, "source": r.source}
            for r in rows], "all_passed": all_passed(rows)}))
    else:
        print(format_table(rows))
    return 0 if all_passed(rows) else 1
