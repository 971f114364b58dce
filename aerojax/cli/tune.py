"""``aerojax tune``: reach a target flutter speed (or maximize it) by gradient descent.

    aerojax tune --case 1 --vary x_alpha,a_h --target-flutter-speed 112

Bounds default to x_α ∈ (−0.5, 0.5) clipped to |x_α| < r_α, a_h ∈ (−0.9, 0.9), and
±50 % of the start for other fields; override with ``--bound FIELD=LO:HI``.
"""

from __future__ import annotations

from . import _common

_DEFAULT_BOUNDS = {"x_alpha": (-0.5, 0.5), "a_h": (-0.9, 0.9)}


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "tune", help="tune wing parameters for a target flutter speed",
        description="Gradient-based tuning (optax Adam, exact flutter-speed derivatives) "
        "of chosen NondimensionalWing fields within bounds.")
    _common.add_wing_arguments(parser)
    _common.add_modes_argument(parser)
    parser.add_argument("--vary", required=True, metavar="P1,P2",
                        help="fields to tune, e.g. x_alpha,a_h")
    parser.add_argument("--target-flutter-speed", type=float, default=None, metavar="M/S",
                        help="flutter speed to reach [m/s] (default: maximize)")
    parser.add_argument("--bound", action="append", default=[], metavar="FIELD=LO:HI")
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--learning-rate", type=float, default=0.1)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def run(args) -> int:
    import aerojax
    from aerojax._errors import AerojaxInputError
    from aerojax.flutter import status_label

    wing = _common.wing_from_args(args)
    nd = wing.to_nondimensional() if isinstance(wing, aerojax.Wing) else wing
    names = tuple(v for v in args.vary.split(",") if v)
    bounds = {}
    for n in names:
        x = float(getattr(nd, n)) if n in nd.__dataclass_fields__ else 1.0
        lo, hi = _DEFAULT_BOUNDS.get(n, (0.5 * x, 1.5 * x) if x > 0 else (1.5 * x, 0.5 * x))
        if n == "x_alpha":
            r = 0.999 * float(nd.r_alpha)
            lo, hi = max(lo, -r), min(hi, r)
        bounds[n] = (lo, hi)
    for b in args.bound:
        try:
            n, spec = b.split("=", 1)
            lo, hi = map(float, spec.split(":"))
        except ValueError:
            raise AerojaxInputError(f"--bound {b!r} is not allowed: it must be FIELD=LO:HI")\
                from None
        bounds[n.strip()] = (lo, hi)
    res = aerojax.tune(nd, names, bounds, _common.modes_from_args(args),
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
