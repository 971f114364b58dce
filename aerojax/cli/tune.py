"""``aerojax tune``: reach a target flutter speed (or maximize it) by gradient descent.

    aerojax tune --case 1 --vary x_alpha,a_h --target-flutter-speed 112

Bounds default to x_α ∈ (−0.5, 0.5) clipped to |x_α| < r_α, a_h ∈ (−0.9, 0.9), and
±50 % of the start for other fields; override with ``--bound FIELD=LO:HI``.
"""

from __future__ import annotations

import functools

from aerojax.cli import _common

_DEFAULT_BOUNDS = {"x_alpha": (-0.5, 0.5), "a_h": (-0.9, 0.9)}


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "tune", help="tune wing parameters for a target flutter speed",
        description="Gradient-based tuning (optax Adam, exact flutter-speed derivatives) "
        "of chosen NondimensionalWing fields within bounds.")
    _common.add_wing_arguments(parser)
    _common.add_modes_argument(parser)
    checked = dict(action=_common.Checked)
    parser.add_argument("--vary", required=True, metavar="P1,P2", check=_common.names,
                        help="fields to tune, e.g. x_alpha,a_h", **checked)
    parser.add_argument("--target-flutter-speed", default=None, metavar="M/S",
                        check=_common.numeric(above=0),
                        help="flutter speed to reach [m/s] (default: maximize)", **checked)
    parser.add_argument("--bound", default=[], metavar="FIELD=LO:HI", append=True,
                        check=functools.partial(_common.parse_range, field=True, count=False),
                        help="bounds of a tuned field (repeatable)", **checked)
    parser.add_argument("--steps", default=100, check=_common.numeric(integer=True, at_least=1),
                        help="optimizer steps (default 100)", **checked)
    parser.add_argument("--learning-rate", default=0.1, check=_common.numeric(above=0),
                        help="Adam learning rate (default 0.1)", **checked)
    parser.add_argument("--objective", default="flutter",
                        choices=("flutter", "fold", "lco-amplitude"),
                        help="flutter: the flutter speed (default); fold: raise the fold speed "
                        "where bounded LCOs end; lco-amplitude: lower the tip twist LCO "
                        "amplitude at --lco-speed (docs/theory.md §12.4)")
    parser.add_argument("--lco-speed", default=None, metavar="M/S",
                        check=_common.numeric(above=0),
                        help="speed [m/s] of --objective lco-amplitude", **checked)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def tuning_bounds(args, nd) -> dict:
    """``{field: (lo, hi)}`` for ``--vary``: the defaults or ``--bound``, each checked to
    hold the start strictly inside and to give valid wings at both ends."""
    from aerojax.studies import parameters

    vary = ",".join(args.vary)
    _common.check_fields("--vary", vary, args.vary, nd)
    given, texts = dict(args.bound), _common.given_texts(args, "--bound")
    for n, text in texts.items():
        _common.check_fields("--bound", text, [n], nd)
        if n not in args.vary:
            raise _common.refuse("--bound", text, f"{n} is not tuned: it must be one of "
                                 f"--vary {vary}")
    bounds = {}
    for n in args.vary:
        x = float(parameters.get(nd, n))
        if n in given:
            (lo, hi), option, text = given[n], "--bound", texts[n]
        else:
            lo, hi = _DEFAULT_BOUNDS.get(n, (0.5 * x, 1.5 * x) if x > 0 else (1.5 * x, 0.5 * x))
            if n == "x_alpha":
                r = 0.999 * float(nd.r_alpha)
                lo, hi = max(lo, -r), min(hi, r)
            option, text = "--vary", f"{vary} (default bounds {n}={lo:g}:{hi:g})"
        if not lo < x < hi:
            raise _common.refuse(option, text, f"the start {n} = {x:g} must lie inside (LO, HI)"
                                 f"; give --bound {n}=LO:HI")
        _common.check_values(option, text, nd, {n: (lo, hi)})
        bounds[n] = (lo, hi)
    return bounds


def run(args) -> int:
    import aerojax
    from aerojax.linear.flutter import status_label

    wing = _common.wing_from_args(args)
    nd = _common.parameters_of(wing)
    bounds = tuning_bounds(args, nd)
    if args.objective != "flutter":
        return _run_lco(args, wing, nd, bounds)
    if args.lco_speed is not None:
        raise _common.refuse("--lco-speed", str(args.lco_speed),
                             "it needs --objective lco-amplitude")
    res = aerojax.tune(nd, args.vary, bounds, _common.modes_from_args(args),
                       target_speed=args.target_flutter_speed, steps=args.steps,
                       learning_rate=args.learning_rate,
                       tol=1e-4 if args.target_flutter_speed else None,
                       verbose=not args.json)
    report = {"wing": _common.wing_label(args, wing), "values": res.as_dict(),
              "flutter_speed": _common.finite_or_none(res.speed),
              "status": status_label(res.status),
              "target_flutter_speed": args.target_flutter_speed,
              "steps": len(res.history_speed) - 1}
    if args.json:
        print(_common.dump_json(report))
    else:
        vals = ", ".join(f"{k} = {v:.6g}" for k, v in report["values"].items())
        print(f"aerojax tune: {vals}; U_F = {report['flutter_speed']} m/s "
              f"({report['status']}) after {report['steps']} steps")
    return 0


def _run_lco(args, wing, nd, bounds) -> int:
    """``--objective fold`` / ``lco-amplitude``: :func:`aerojax.studies.lco_tuning.tune_lco`."""
    import math

    from aerojax.studies.lco_tuning import tune_lco

    objective = args.objective.replace("-", "_")
    if objective == "lco_amplitude" and args.lco_speed is None:
        raise _common.refuse("--objective", args.objective, "it needs --lco-speed M/S")
    if objective == "fold" and args.target_flutter_speed is not None:
        raise _common.refuse("--target-flutter-speed", str(args.target_flutter_speed),
                             "it applies to --objective flutter only")
    res = tune_lco(nd, args.vary, bounds, _common.modes_from_args(args), objective=objective,
                   speed=args.lco_speed, steps=args.steps, learning_rate=args.learning_rate,
                   verbose=not args.json)
    value_key = "fold_speed" if objective == "fold" else "tip_twist_amplitude_deg"
    value = res["value"] if objective == "fold" else math.degrees(res["value"])
    report = {"wing": _common.wing_label(args, wing), "objective": args.objective,
              "values": res["values"], value_key: value, "status": res["status"],
              "start": float(res["history_value"][0]) if objective == "fold" else
              math.degrees(float(res["history_value"][0])),
              "steps": len(res["history_value"]) - 1}
    if args.json:
        print(_common.dump_json(report))
    else:
        vals = ", ".join(f"{k} = {v:.6g}" for k, v in report["values"].items())
        unit = "m/s" if objective == "fold" else "deg"
        print(f"aerojax tune: {vals}; {value_key} = {value:.6g} {unit} (from "
              f"{report['start']:.6g}; {res['status']}) after {report['steps']} steps")
    return 0
