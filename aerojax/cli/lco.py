"""``aerojax lco``: the limit cycle of one wing at one speed (the paper's §3.3).

    aerojax lco --case 1 --speed-ratio 1.05 --json
    aerojax lco --case 2 --speed 105 --plot lco.png

Integrates the nonlinear equations from the default disturbance (1 mm tip flap in flap
mode 1; ``--tip-flap`` changes it) until the response decays, settles on a limit cycle,
runs away or reaches ``--t-max`` (:func:`aerojax.lco`). With ``--json`` it prints ONE JSON
object (keys in :func:`lco_report`); ``--plot FILE`` draws the tip histories and phase
portraits of the run.
"""

from __future__ import annotations

from . import _common


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "lco", help="limit-cycle oscillation of a wing at one speed",
        description="Integrate the nonlinear wing (Hodges-Dowell, quasi-steady aerodynamics) "
        "until it decays, settles on a limit cycle, runs away or reaches --t-max.")
    _common.add_wing_arguments(parser)
    _common.add_modes_argument(parser)
    _common.add_aero_argument(parser)
    speed = parser.add_mutually_exclusive_group(required=True)
    speed.add_argument("--speed-ratio", type=float, metavar="R",
                       help="speed as a multiple of the linear flutter speed U_F")
    speed.add_argument("--speed", type=float, metavar="M/S", help="speed [m/s]")
    add_lco_options(parser)
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object instead of the text summary")
    parser.add_argument("--plot", metavar="FILE.png", default=None,
                        help="draw tip histories and phase portraits into FILE")
    parser.set_defaults(func=run)


def add_lco_options(parser) -> None:
    """Options shared with ``aerojax bifurcation``."""
    parser.add_argument("--t-max", type=float, default=20.0, metavar="S",
                        help="longest simulated time [s] (default 20)")
    parser.add_argument("--tip-flap", type=float, default=1.0, metavar="MM",
                        help="initial tip flap deflection in flap mode 1 [mm] (default 1)")
    parser.add_argument("--rtol", type=float, default=1e-8,
                        help="integrator relative tolerance (default 1e-8)")


def speed_from_args(args, wing, modes):
    """(speed [m/s], U_F [m/s] or None) from ``--speed`` / ``--speed-ratio``."""
    import aerojax
    from aerojax._errors import check_scalar

    result = aerojax.flutter(wing, modes, aero=getattr(args, "aero", "quasi_steady"))
    u_f = _common.finite_or_none(result.speed)
    if args.speed is not None:
        check_scalar("--speed", args.speed, nonnegative=True)
        return float(args.speed), u_f
    check_scalar("--speed-ratio", args.speed_ratio, positive=True)
    if u_f is None:
        raise aerojax.AerojaxInputError(
            f"--speed-ratio = {args.speed_ratio!r} is not allowed for this wing: it has no "
            "flutter speed below the search limit; give --speed in m/s")
    return args.speed_ratio * u_f, u_f


def initial_state_from_args(args, modes):
    from aerojax._errors import check_scalar
    from aerojax.response import tip_flap_state

    check_scalar("--tip-flap", args.tip_flap, positive=True)
    return tip_flap_state(modes, args.tip_flap * 1e-3)


def result_row(result, u_f) -> dict:
    """JSON-ready scalars of one :class:`~aerojax.LCOResult` (None for inf/nan)."""
    import math

    from aerojax.lco import status_label

    f = _common.finite_or_none
    amp, mean = result.tip_amplitude, result.tip_mean
    speed = float(result.speed)
    return {
        "status": status_label(result.status),
        "speed": speed,
        "speed_ratio": speed / u_f if u_f else None,
        "tip_flap_amplitude_m": f(amp[0]),
        "tip_twist_amplitude_deg": f(math.degrees(float(amp[1]))),
        "tip_lag_amplitude_m": f(amp[2]),
        "tip_flap_mean_m": f(mean[0]),
        "tip_twist_mean_deg": f(math.degrees(float(mean[1]))),
        "tip_lag_mean_m": f(mean[2]),
        "frequency_hz": f(result.frequency),
        "t_end": float(result.t_end),
    }


def lco_report(wing, modes, speed, u_f, *, y0, t_max, rtol, label,
               aero: str = "quasi_steady") -> tuple[dict, object]:
    """Run :func:`aerojax.lco`; the report dict and the result.

    Keys: ``wing``, ``modes``, ``flutter_speed`` [m/s], ``speed`` [m/s], ``speed_ratio``
    (U/U_F), ``status`` (``decayed``, ``lco``, ``not_converged``, ``runaway``),
    ``tip_flap_amplitude_m``, ``tip_twist_amplitude_deg``, ``tip_lag_amplitude_m`` (half
    peak-to-peak), ``tip_flap_mean_m``, ``tip_twist_mean_deg``, ``tip_lag_mean_m`` (the
    static lag offset), ``frequency_hz`` (LCO frequency, tip flap), ``t_end`` [s],
    ``nodal_station_m`` and ``nodal_chord_position_m`` (the flap nodal line: span station
    where the section rotates about a node and the node's distance aft of the leading
    edge), ``aero`` (the aerodynamic model). Amplitudes of a runaway are null.
    """
    import aerojax
    from aerojax.lco import nodal_line

    result = aerojax.lco(wing, speed, modes, y0=y0, t_max=t_max, rtol=rtol, aero=aero)
    line = nodal_line(result, wing)
    report = {"wing": label, "modes": list(modes), "flutter_speed": u_f}
    report.update(result_row(result, u_f))
    report["nodal_station_m"] = _common.finite_or_none(line.station)
    report["nodal_chord_position_m"] = _common.finite_or_none(line.chord_position)
    report["aero"] = aero
    return report, result


def format_text(report: dict) -> str:
    def num(key, scale=1.0, fmt=".6g", unit=""):
        v = report.get(key)
        return "n/a" if v is None else f"{v * scale:{fmt}}{unit}"

    modes = "-".join(str(n) for n in report["modes"])
    ratio = report.get("speed_ratio")
    lines = [
        f"aerojax lco: {report['wing']}, modes {modes}, U = {report['speed']:.4f} m/s"
        + (f" ({ratio:.4f} U_F)" if ratio else ""),
        f"  status             {report['status']} (after {report['t_end']:.2f} s simulated)",
        f"  tip flap           amplitude {num('tip_flap_amplitude_m', 1e3, '.5g', ' mm')}, "
        f"mean {num('tip_flap_mean_m', 1e3, '.3g', ' mm')}",
        f"  tip twist          amplitude {num('tip_twist_amplitude_deg', 1, '.5g', ' deg')}, "
        f"mean {num('tip_twist_mean_deg', 1, '.3g', ' deg')}",
        f"  tip lag            amplitude {num('tip_lag_amplitude_m', 1e3, '.5g', ' mm')}, "
        f"mean (static offset) {num('tip_lag_mean_m', 1e3, '.5g', ' mm')}",
        f"  frequency          {num('frequency_hz', 1, '.5g', ' Hz')}",
        f"  flap nodal line    at x = {num('nodal_station_m', 1, '.4f', ' m')}, node "
        f"{num('nodal_chord_position_m', 1e3, '.3g', ' mm')} aft of the leading edge",
    ]
    return "\n".join(lines)


def run(args) -> int:
    import aerojax

    wing = aerojax.as_wing(_common.wing_from_args(args))
    modes = _common.modes_from_args(args)
    speed, u_f = speed_from_args(args, wing, modes)
    y0 = initial_state_from_args(args, modes)
    report, result = lco_report(wing, modes, speed, u_f, y0=y0, t_max=args.t_max,
                                rtol=args.rtol, label=_common.wing_label(args, wing),
                                aero=args.aero)
    if args.plot:
        from aerojax.plots.nonlinear import lco_figure

        t_end = max(float(result.t_end), 0.05)
        response = aerojax.simulate(wing, speed, modes, t_end=t_end, y0=y0, rtol=args.rtol,
                                    aero=args.aero,
                                    n_save=int(min(20001, max(2001, t_end / 1e-4))))
        title = (f"{report['wing']}, U = {speed:.2f} m/s"
                 + (f" = {report['speed_ratio']:.3f} U_F" if report["speed_ratio"] else "")
                 + f": {report['status']}")
        path = _common.output_path(args.plot)
        lco_figure(response, title=title).savefig(path, dpi=120)
        report["plot"] = str(path)
    print(_common.dump_json(report) if args.json else format_text(report))
    return 0
