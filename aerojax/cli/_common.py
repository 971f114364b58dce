"""Options and helpers shared by the sub-commands (wing selection, mode counts, output)."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

DEFAULT_MODES = (4, 2, 2)


#: ``--wing`` preset names (aerojax.benchmark_wings.BENCHMARK_WINGS; BENCHMARKS.md).
WING_PRESETS = ("goland", "hale", "typical-section-lpw", "typical-section-hp")


def add_wing_arguments(parser: argparse.ArgumentParser) -> None:
    """``--case 1|2`` (the paper's Table 1 wings) or ``--wing NAME|FILE.toml`` — one
    required; NAME is a benchmark preset (:data:`WING_PRESETS`)."""
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--case", type=int, choices=(1, 2),
                       help="the paper's Table 1 wing (1 or 2)")
    group.add_argument("--wing", metavar="NAME|FILE.toml", type=Path,
                       help="a benchmark preset (" + ", ".join(WING_PRESETS) + ") or a wing "
                       "file (see examples/case1_nondimensional.toml, examples/goland.toml)")


def add_aero_argument(parser: argparse.ArgumentParser) -> None:
    """``--aero quasi_steady|theodorsen|wagner`` (default quasi_steady, the paper's)."""
    parser.add_argument("--aero", choices=("quasi_steady", "theodorsen", "wagner"),
                        default="quasi_steady",
                        help="aerodynamic model: quasi_steady (the paper's, default), "
                        "theodorsen (exact C(k), p-k search) or wagner (R.T. Jones' two-lag "
                        "state space)")


def add_modes_argument(parser: argparse.ArgumentParser) -> None:
    """``--modes NF NT NL`` (flap, torsion, lag), default 4 2 2."""
    parser.add_argument("--modes", nargs=3, type=int, metavar=("NF", "NT", "NL"),
                        default=list(DEFAULT_MODES),
                        help="mode counts flap, torsion, lag (default: 4 2 2)")


def wing_from_args(args):
    """The wing chosen by ``--case`` / ``--wing`` (a Wing or NondimensionalWing)."""
    import aerojax

    if args.wing is not None:
        if str(args.wing) in WING_PRESETS:
            return aerojax.benchmark_wing(str(args.wing))
        return aerojax.load_wing(args.wing)
    return aerojax.paper_wing(args.case)


def wing_label(args, wing) -> str:
    """How reports name the wing: ``case 1`` or the file path and its name."""
    if args.wing is not None:
        if str(args.wing) in WING_PRESETS:
            return wing.name
        return f"{wing.name} from {args.wing}"
    return f"case {args.case}"


def modes_from_args(args):
    """Validated :class:`~aerojax.Modes` from ``--modes``."""
    from aerojax.assembly import check_modes

    return check_modes(tuple(args.modes))


def finite_or_none(x) -> float | None:
    """A float, or None for inf/nan (JSON null: "not found")."""
    x = float(x)
    return x if math.isfinite(x) else None


def relative_error(value, reference) -> float | None:
    """(value − reference)/reference, or None when either is missing."""
    if value is None or reference is None:
        return None
    return (value - reference) / reference


def percent(rel) -> str:
    """A relative error as a signed percentage, e.g. ``+0.028 %``."""
    return "n/a" if rel is None else f"{100 * rel:+.3f} %"


def dump_json(obj) -> str:
    """JSON text of a report (NaN/inf are never written: reports hold None instead)."""
    return json.dumps(obj, indent=2, allow_nan=False)


def output_path(path) -> Path:
    """``path`` as a Path, its folder created."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return path
