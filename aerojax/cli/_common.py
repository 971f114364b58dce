"""Options and helpers shared by the sub-commands (wing selection, mode counts, output)
and the validation every option goes through while it is parsed."""

from __future__ import annotations

import argparse
import functools
import json
import math
from pathlib import Path

DEFAULT_MODES = (4, 2, 2)


#: ``--wing`` preset names (aerojax.model.benchmark_wings.BENCHMARK_WINGS; docs/theory.md §9.6).
WING_PRESETS = ("goland", "hale", "typical-section-lpw", "typical-section-hp", "pazy",
                "pazy-te-mass", "tang-dowell")


def add_wing_arguments(parser: argparse.ArgumentParser) -> None:
    """``--case 1|2`` (the paper's Table 1 wings) or ``--wing NAME|FILE.toml`` — one
    required; NAME is a benchmark preset (:data:`WING_PRESETS`)."""
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--case", action=Checked, check=one_of((1, 2), int), metavar="{1,2}",
                       help="the paper's Table 1 wing (1 or 2)")
    group.add_argument("--wing", metavar="NAME|FILE.toml", action=Checked, check=wing_source,
                       help="a benchmark preset (" + ", ".join(WING_PRESETS) + ") or a wing "
                       "file (see examples/case1_nondimensional.toml, examples/goland.toml)")


AERO_MODELS = ("quasi_steady", "theodorsen", "wagner")


def add_aero_argument(parser: argparse.ArgumentParser, *, time_domain=False,
                      default: str = "quasi_steady") -> None:
    """``--aero quasi_steady|theodorsen|wagner`` (default quasi_steady, the paper's);
    ``time_domain``: without theodorsen (a frequency-domain model)."""
    choices = AERO_MODELS[::2] if time_domain else AERO_MODELS
    said = {"quasi_steady": "the paper's", "theodorsen": "exact C(k), p-k search",
            "wagner": "R.T. Jones' two-lag state space"}
    named = [f"{c} ({said[c]}{', default' if c == default else ''})" for c in choices]
    check = one_of(choices)
    if time_domain:
        def check(option, text, _plain=check):
            if text == "theodorsen":
                raise refuse(option, text, "it must be quasi_steady or wagner (Theodorsen's "
                             "C(k) is frequency-domain: it has no time-domain form)")
            return _plain(option, text)
    parser.add_argument("--aero", action=Checked, check=check,
                        metavar="{" + ",".join(choices) + "}", default=default,
                        help="aerodynamic model: " + " or ".join(
                            [", ".join(named[:-1]), named[-1]]))


def add_modes_argument(parser: argparse.ArgumentParser, *, default=DEFAULT_MODES) -> None:
    """``--modes NF NT NL`` (flap, torsion, lag), default 4 2 2."""
    parser.add_argument("--modes", nargs=3, action=Checked, check=modes,
                        metavar=("NF", "NT", "NL"), default=tuple(default),
                        help="mode counts flap, torsion, lag (default: "
                        + " ".join(map(str, default)) + ")")


#: The load options of :func:`add_load_arguments`, in the order reports list them.
LOAD_OPTIONS = ("--root-angle", "--gravity", "--tip-force", "--tip-moment")


def add_load_arguments(parser: argparse.ArgumentParser) -> None:
    """Static loads (docs/theory.md §13.1): ``--root-angle DEG``, ``--gravity [G]``,
    ``--tip-force N``, ``--tip-moment NM``; none given: the straight wing
    (:func:`loads_from_args` is None)."""
    from aerojax.model.loads import STANDARD_GRAVITY

    group = parser.add_argument_group(
        "static loads", "flutter about the deformed wing (docs/theory.md §13); any of these "
        "switches the straight wing to the wing deformed by the loads")
    checked = dict(action=Checked, default=None)
    group.add_argument("--root-angle", metavar="DEG", check=numeric(at_least=-90, at_most=90),
                       help="root angle of attack [deg], nose up, |.| <= 90", **checked)
    group.add_argument("--gravity", metavar="G", nargs="?", const=str(STANDARD_GRAVITY),
                       check=numeric(at_least=0), help="gravity [m/s^2] >= 0 (bare "
                       f"--gravity: {STANDARD_GRAVITY:g})", **checked)
    group.add_argument("--tip-force", metavar="N", check=numeric(),
                       help="concentrated force at the tip [N], up positive", **checked)
    group.add_argument("--tip-moment", metavar="NM", check=numeric(),
                       help="concentrated moment at the tip [N m], nose up positive",
                       **checked)


def load_options_given(args) -> list[str]:
    """The load options given on the command line (``--root-angle`` …), as typed."""
    given = getattr(args, "_given", {})
    return [f"{option} {given[option]}" for option in LOAD_OPTIONS if option in given]


def loads_from_args(args):
    """:class:`~aerojax.StaticLoads` of the load options (the root angle converted to
    radians), or None when none was given (the straight wing)."""
    import aerojax

    if not load_options_given(args):
        return None
    return aerojax.StaticLoads(
        root_angle=math.radians(args.root_angle or 0.0), gravity=args.gravity or 0.0,
        tip_force=args.tip_force or 0.0, tip_moment=args.tip_moment or 0.0)


def loads_report(loads) -> dict:
    """The JSON ``loads`` object of :class:`~aerojax.StaticLoads`: ``root_angle_deg``,
    ``gravity_m_s2``, ``tip_force_n``, ``tip_moment_nm``."""
    return {"root_angle_deg": math.degrees(float(loads.root_angle)),
            "gravity_m_s2": float(loads.gravity), "tip_force_n": float(loads.tip_force),
            "tip_moment_nm": float(loads.tip_moment)}


def wing_from_args(args):
    """The wing chosen by ``--case`` / ``--wing`` (a Wing, NondimensionalWing or
    TypicalSection); a bad wing file is refused naming ``--wing``."""
    import aerojax

    if args.wing is None:
        return aerojax.paper_wing(args.case)
    if str(args.wing) in WING_PRESETS:
        return aerojax.benchmark_wing(str(args.wing))
    try:
        return aerojax.load_wing(args.wing)
    except aerojax.AerojaxInputError as err:
        raise refuse("--wing", args.wing, str(err)) from None


def parameters_of(wing):
    """A :class:`~aerojax.Wing` in the paper's parameters (the sweeps, tuning and gradients
    vary μ, a_h, x_α … with the frequencies held); other models as they are."""
    import aerojax

    return wing.to_nondimensional() if isinstance(wing, aerojax.Wing) else wing


def wing_label(args, wing) -> str:
    """How reports name the wing: ``case 1`` or the file path and its name."""
    if args.wing is not None:
        if str(args.wing) in WING_PRESETS:
            return wing.name
        return f"{wing.name} from {args.wing}"
    return f"case {args.case}"


def modes_from_args(args):
    """:class:`~aerojax.Modes` from ``--modes`` (checked while parsing)."""
    from aerojax.model.assembly import check_modes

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


# Validation ------------------------------------------------------------------------
# Every option is converted and checked while argparse parses it (the :class:`Checked`
# action), so bad input ends before any computation and before anything is written.

#: Largest count accepted by a ``START:STOP:N`` range.
MAX_RANGE_COUNT = 10**6


def refuse(option: str, value, reason: str):
    """The error ``<option> = <value> is not allowed: <reason>`` (to raise)."""
    from aerojax import AerojaxInputError

    text = " ".join(map(str, value)) if isinstance(value, list | tuple) else str(value)
    return AerojaxInputError(
        f"{option} = {text if text.strip() else repr(text)} is not allowed: {reason}")


class Checked(argparse.Action):
    """Store ``check(option, text)`` — the value converted and validated as it is parsed.

    ``add_argument(..., action=Checked, check=fn)``; with ``append=True`` values collect
    in a list and ``check`` returns ``(key, value)`` pairs, a repeated key being refused.
    Any other option given twice is refused too (argparse would keep the last silently).
    """

    def __init__(self, option_strings, dest, check, append=False, **kwargs):
        super().__init__(option_strings, dest, **kwargs)
        self.check, self.append = check, append

    def __call__(self, parser, namespace, values, option_string=None):
        option = self.option_strings[0]
        given = namespace.__dict__.setdefault("_given", {})  # option -> text(s) as typed
        value = self.check(option, values)
        if self.append:
            earlier = given.setdefault(option, [])
            for key, text in earlier:
                if key == value[0]:
                    raise refuse(option, values, f"{key} is already given ({option} {text}); "
                                 "give each once")
            earlier.append((value[0], values))
            value = [*(getattr(namespace, self.dest) or []), value]
        elif option in given:
            raise refuse(option, values, f"{option} is already given ({given[option]}); "
                         "give it once")
        else:
            given[option] = " ".join(values) if isinstance(values, list) else values
        setattr(namespace, self.dest, value)


def given_texts(args, option: str) -> dict:
    """``{key: text as typed}`` of a repeatable (``append``) :class:`Checked` option."""
    return dict(getattr(args, "_given", {}).get(option, []))


def _limits(integer, above, at_least, below, at_most) -> str:
    kind = "an integer" if integer else "a finite number"
    if above is not None and below is not None:
        return f"{kind} in ({above:g}, {below:g})"
    if at_least is not None and at_most is not None:
        return f"{kind} in {at_least:g}..{at_most:g}"
    parts = [f"{sign} {v:g}" for sign, v in ((">", above), (">=", at_least), ("<", below),
                                                ("<=", at_most)) if v is not None]
    return " ".join([kind, " and ".join(parts)]).strip()


def number(option: str, text: str, *, integer=False, above=None, at_least=None, below=None,
           at_most=None):
    """``text`` as a finite float (an int with ``integer``) within the given bounds."""
    rule = _limits(integer, above, at_least, below, at_most)
    try:
        value = int(text) if integer else float(text)
    except ValueError:
        raise refuse(option, text, f"it must be {rule}") from None
    if not (math.isfinite(value) and (above is None or value > above)
            and (at_least is None or value >= at_least) and (below is None or value < below)
            and (at_most is None or value <= at_most)):
        raise refuse(option, text, f"it must be {rule}")
    return value


def numeric(**limits):
    """A ``check`` for :class:`Checked`: :func:`number` with these limits."""
    return functools.partial(number, **limits)


def one_of(choices, convert=str):
    """A ``check`` for :class:`Checked`: one of ``choices`` (compared after ``convert``)."""
    def check(option, text):
        allowed = " or ".join(", ".join(map(str, choices)).rsplit(", ", 1))
        try:
            value = convert(text)
        except ValueError:
            value = None
        if value not in choices:
            raise refuse(option, text, f"it must be {allowed}")
        return value
    return check


def names(option: str, text: str) -> tuple[str, ...]:
    """A comma-separated list of field names, none empty or repeated."""
    items = tuple(n.strip() for n in text.split(","))
    if not all(items):
        raise refuse(option, text, "it must be comma-separated field names, e.g. mu,a_h")
    for i, n in enumerate(items):
        if n in items[:i]:
            raise refuse(option, text, f"{n} is named twice")
    return items


def parse_range(option: str, text: str, *, field=False, count=True, above=None,
                max_count=MAX_RANGE_COUNT):
    """``[FIELD=]START:STOP:N`` (N values, ends included) or ``[FIELD=]LO:HI``.

    Returns ``(start, stop, n)`` or ``(lo, hi)``, after ``FIELD`` as ``(field, ...)``. The
    ends are finite, ``START < STOP`` (``START = STOP`` when N = 1), ``LO < HI``.
    """
    form = ("FIELD=" if field else "") + ("START:STOP:N" if count else "LO:HI")
    name, spec = text.split("=", 1) if field and "=" in text else ("", text)
    parts = spec.split(":")
    try:
        if (field and not name.strip()) or len(parts) != (3 if count else 2):
            raise ValueError
        a, b = float(parts[0]), float(parts[1])
    except ValueError:
        raise refuse(option, text, f"it must be {form}") from None
    ends = "START and STOP" if count else "LO and HI"
    if not (math.isfinite(a) and math.isfinite(b)):
        raise refuse(option, text, f"{ends} must be finite numbers")
    if above is not None and not min(a, b) > above:
        raise refuse(option, text, f"{ends} must be > {above:g}")
    if count:
        try:
            n = int(parts[2])
        except ValueError:
            n = 0
        if not 1 <= n <= max_count:
            raise refuse(option, text, f"N must be an integer in 1..{max_count}")
        if n == 1 and a != b:
            raise refuse(option, text, "N = 1 gives START only, so STOP must equal START")
        if n > 1 and not a < b:
            raise refuse(option, text, "START must be < STOP")
        values = (a, b, n)
    else:
        if not a < b:
            raise refuse(option, text, "LO must be < HI")
        values = (a, b)
    return (name.strip(), values) if field else values


def modes(option: str, values: list[str]):
    """``--modes NF NT NL``: three integers in 1..MAX_MODES (a :class:`~aerojax.Modes`)."""
    from aerojax.model.assembly import MAX_MODES, Modes

    counts = []
    for name, text in zip(Modes._fields, values):
        try:
            counts.append(int(text))
        except ValueError:
            counts.append(None)
        if counts[-1] is None or not 1 <= counts[-1] <= MAX_MODES:
            raise refuse(option, values, f"modes.{name} = {text}: flap, torsion and lag must "
                         f"be integers in 1..{MAX_MODES}")
    return Modes(*counts)


def wing_source(option: str, text: str):
    """``--wing``: a preset name, or the Path of a wing file (read by :func:`wing_from_args`)."""
    if text in WING_PRESETS:
        return text
    path = Path(text)
    if not text.strip() or (not path.exists() and path.suffix.lower() != ".toml"):
        raise refuse(option, text, f"it must be a preset ({', '.join(WING_PRESETS)}) or a "
                     "wing file FILE.toml")
    return path


def plot_formats() -> list[str]:
    """File types matplotlib can save here (pgf only with its TeX system installed)."""
    import shutil

    import matplotlib
    from matplotlib.backend_bases import FigureCanvasBase

    formats = sorted(FigureCanvasBase.get_supported_filetypes())
    if shutil.which(matplotlib.rcParams["pgf.texsystem"]) is None:
        formats.remove("pgf")
    return formats


def plot_file(option: str, text: str) -> Path:
    """``--plot FILE.EXT``: a writable path whose extension matplotlib can save."""
    path = Path(text)
    formats = plot_formats()
    if path.suffix.lower().lstrip(".") not in formats:
        raise refuse(option, text, "it must end in a file type matplotlib can write: "
                     + ", ".join(f".{f}" for f in formats))
    _check_writable(option, text, path, folder=False)
    return path


def out_folder(option: str, text: str) -> Path:
    """``--out DIR``: a folder that exists or can be created (nothing is created here)."""
    if not text.strip():
        raise refuse(option, text, "it must name a folder")
    path = Path(text)
    _check_writable(option, text, path, folder=True)
    return path


def _check_writable(option, text, path: Path, *, folder: bool) -> None:
    import os

    if path.exists() and path.is_dir() != folder:
        kind = "file, not a folder" if folder else "folder, not a file"
        raise refuse(option, text, f"{path} is a {kind}")
    if path.is_file() and not os.access(path, os.W_OK):
        raise refuse(option, text, f"{path} is not writable")
    ancestor = path if path.is_dir() else path.parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise refuse(option, text, f"{ancestor} is a file, not a folder")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise refuse(option, text, f"{ancestor} is not writable")


def check_fields(option: str, text: str, fields, model) -> None:
    """Refuse a name in ``fields`` that is not a parameter of ``model`` (a numeric field,
    or a station-table entry such as ``gj[3]``, :mod:`aerojax.studies.parameters`)."""
    from aerojax.studies import parameters

    for n in fields:
        reason = parameters.problem(model, n)
        if reason:
            raise refuse(option, text, f"{n}: {reason}")


def check_values(option: str, text: str, model, values: dict) -> None:
    """Refuse unless every corner of ``{field: (low, high)}`` is a valid ``model``."""
    import itertools

    from aerojax import AerojaxInputError
    from aerojax.studies import parameters

    for corner in itertools.product(*values.values()):
        try:
            parameters.with_values(model, dict(zip(values, map(float, corner))))
        except AerojaxInputError as err:
            raise refuse(option, text, str(err)) from None
