"""``aerojax lco``: the limit cycle of one wing at one speed (the paper's §3.3).

    aerojax lco --case 1 --speed-ratio 1.05 --json
    aerojax lco --case 2 --speed 105 --plot lco.png
    aerojax lco --wing typical-section-lpw --cubic-pitch 3 --aero wagner --speed-ratio 1.1

Integrates the nonlinear equations from the default disturbance (1 mm tip flap in flap
mode 1; ``--tip-flap`` changes it) until the response decays, settles on a limit cycle,
runs away or reaches ``--t-max`` (:func:`aerojax.lco`). A typical section
(``--wing typical-section-lpw|typical-section-hp``) starts from ``--pitch`` degrees (default
1) at rest, takes its cubic pitch stiffness β_α from ``--cubic-pitch`` (default: the
preset's, 0 = linear) and reports its plunge h as the "tip flap" and its pitch α as the "tip
twist". With ``--json`` it prints ONE JSON object (keys in :func:`lco_report`); ``--plot
FILE`` draws the tip histories and phase portraits of the run.
"""

from __future__ import annotations

from aerojax.cli import _common


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "lco", help="limit-cycle oscillation of a wing or typical section at one speed",
        description="Integrate the nonlinear wing (Hodges-Dowell terms) or typical section "
        "(cubic pitch stiffness) until it decays, settles on a limit cycle, runs away or "
        "reaches --t-max.")
    _common.add_wing_arguments(parser)
    _common.add_modes_argument(parser)
    _common.add_aero_argument(parser, time_domain=True)
    checked = dict(action=_common.Checked)
    speed = parser.add_mutually_exclusive_group(required=True)
    speed.add_argument("--speed-ratio", metavar="R", check=_common.numeric(above=0),
                       help="speed as a multiple of the linear flutter speed U_F", **checked)
    speed.add_argument("--speed", metavar="M/S", check=_common.numeric(at_least=0),
                       help="speed [m/s]", **checked)
    add_lco_options(parser)
    parser.add_argument("--pitch", default=None, metavar="DEG", check=_common.numeric(above=0),
                        help="typical section only: initial pitch [deg] at rest (default 1)",
                        **checked)
    parser.add_argument("--cubic-pitch", default=None, metavar="BETA", check=_common.numeric(),
                        help="typical section only: cubic pitch stiffness K_a(a + BETA a^3) "
                        "[1/rad^2] (default: the preset's, 0)", **checked)
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object instead of the text summary")
    parser.add_argument("--plot", metavar="FILE.png", default=None, check=_common.plot_file,
                        help="draw tip histories and phase portraits into FILE (png, pdf, "
                        "svg, ...)", **checked)
    parser.set_defaults(func=run)


#: Longest ``--t-max`` [s] (the segment count of a longer run overflows).
MAX_T_MAX = 1e6


def add_lco_options(parser) -> None:
    """Options shared with ``aerojax bifurcation``."""
    checked = dict(action=_common.Checked)
    parser.add_argument("--t-max", default=None, metavar="S",
                        check=_common.numeric(above=0, at_most=MAX_T_MAX),
                        help="longest simulated time [s] (default 20; a typical section: "
                        "2000 pitch periods 2pi/omega_alpha)", **checked)
    parser.add_argument("--tip-flap", default=None, metavar="MM",
                        check=_common.numeric(above=0),
                        help="initial tip flap deflection in flap mode 1 [mm] (default 1)",
                        **checked)
    parser.add_argument("--rtol", default=1e-8, check=_common.numeric(above=0, below=1),
                        help="integrator relative tolerance (default 1e-8)", **checked)


def speed_from_args(args, wing, modes):
    """(speed [m/s], U_F [m/s] or None) from ``--speed`` / ``--speed-ratio``."""
    import aerojax
    from aerojax.cli.flutter import flutter_values

    # the program of ``aerojax flutter`` (kept in the cache folder, shared with it)
    u_f = _common.finite_or_none(flutter_values(
        wing, modes, aero=getattr(args, "aero", "quasi_steady"),
        cache=getattr(args, "cache_folder", None))[0])
    if args.speed is not None:
        return float(args.speed), u_f
    if u_f is None:
        raise aerojax.AerojaxInputError(
            f"--speed-ratio = {args.speed_ratio!r} is not allowed for this wing: it has no "
            "flutter speed below the search limit; give --speed in m/s")
    return args.speed_ratio * u_f, u_f


def initial_state_from_args(args, modes):
    """The initial state: ``--tip-flap`` for a wing, ``--pitch`` for a typical section
    (``modes`` = :data:`aerojax.model.typical_section.SECTION`, no span)."""
    import math

    from aerojax.core.errors import AerojaxInputError
    from aerojax.model.typical_section import section_pitch_state
    from aerojax.model.wing import tip_flap_state

    pitch = getattr(args, "pitch", None)
    if not modes.spanwise:
        if args.tip_flap is not None:
            raise AerojaxInputError(
                f"--tip-flap = {args.tip_flap!r} is not allowed for a typical section: give "
                "its initial pitch with --pitch DEG")
        pitch = 1.0 if pitch is None else pitch
        return section_pitch_state(math.radians(pitch))
    if pitch is not None:
        raise AerojaxInputError(
            f"--pitch = {pitch!r} is not allowed for a wing: it is a typical section's "
            "initial pitch; a wing's disturbance is --tip-flap MM")
    tip_flap = 1.0 if args.tip_flap is None else args.tip_flap
    return tip_flap_state(modes, tip_flap * 1e-3)


def model_from_args(args):
    """The wing or typical section of ``--case`` / ``--wing``, with ``--cubic-pitch``."""
    from aerojax import AerojaxInputError, TypicalSection
    from aerojax.model.structure import as_model

    model = as_model(_common.wing_from_args(args))
    beta = getattr(args, "cubic_pitch", None)
    if beta is None:
        return model
    if not isinstance(model, TypicalSection):
        raise AerojaxInputError(
            f"--cubic-pitch = {beta!r} is not allowed for a wing: it is the cubic pitch "
            "stiffness of a typical section (--wing typical-section-lpw|typical-section-hp)")
    return model.replace(cubic_pitch=beta)


def result_row(result, u_f) -> dict:
    """JSON-ready scalars of one :class:`~aerojax.LCOResult` (None for inf/nan)."""
    import math

    from aerojax.nonlinear.lco import status_label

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

    Keys: ``wing``, ``modes`` (null for a typical section), ``flutter_speed`` [m/s],
    ``speed`` [m/s], ``speed_ratio``
    (U/U_F), ``status`` (``decayed``, ``lco``, ``not_converged``, ``runaway``),
    ``tip_flap_amplitude_m``, ``tip_twist_amplitude_deg``, ``tip_lag_amplitude_m`` (half
    peak-to-peak), ``tip_flap_mean_m``, ``tip_twist_mean_deg``, ``tip_lag_mean_m`` (the
    static lag offset), ``frequency_hz`` (LCO frequency, tip flap), ``t_end`` [s],
    ``nodal_station_m`` and ``nodal_chord_position_m`` (the flap nodal line: span station
    where the section rotates about a node and the node's distance aft of the leading
    edge), ``aero`` (the aerodynamic model). Amplitudes of a runaway are null.

    For a typical section (``modes`` = :data:`aerojax.model.typical_section.SECTION`) the
    "tip flap" is
    the plunge h [m], the "tip twist" the pitch α, the lag and the nodal line are null,
    and ``cubic_pitch`` (β_α [1/rad²]) is added.
    """
    import aerojax
    from aerojax.nonlinear.lco import nodal_line

    section = not modes.spanwise
    result = aerojax.lco(wing, speed, modes, y0=y0, t_max=t_max, rtol=rtol, aero=aero)
    report = {"wing": label, "modes": None if section else list(modes), "flutter_speed": u_f}
    report.update(result_row(result, u_f))
    if section:
        for key in ("tip_lag_amplitude_m", "tip_lag_mean_m"):
            report[key] = None
        report["nodal_station_m"] = report["nodal_chord_position_m"] = None
        report["cubic_pitch"] = float(wing.cubic_pitch)
    else:
        line = nodal_line(result, wing)
        report["nodal_station_m"] = _common.finite_or_none(line.station)
        report["nodal_chord_position_m"] = _common.finite_or_none(line.chord_position)
    report["aero"] = aero if isinstance(aero, str) else aero.name
    return report, result


def format_text(report: dict) -> str:
    def num(key, scale=1.0, fmt=".6g", unit=""):
        v = report.get(key)
        return "n/a" if v is None else f"{v * scale:{fmt}}{unit}"

    ratio = report.get("speed_ratio")
    if report["modes"] is None:  # a typical section
        return "\n".join([
            f"aerojax lco: {report['wing']} (cubic pitch {report['cubic_pitch']:g}), "
            f"U = {report['speed']:.5g} m/s" + (f" ({ratio:.4f} U_F)" if ratio else ""),
            f"  status             {report['status']} (after {report['t_end']:.5g} s simulated)",
            f"  plunge h           amplitude {num('tip_flap_amplitude_m', 1, '.5g', ' m')}, "
            f"mean {num('tip_flap_mean_m', 1, '.3g', ' m')}",
            f"  pitch alpha        amplitude {num('tip_twist_amplitude_deg', 1, '.5g', ' deg')}, "
            f"mean {num('tip_twist_mean_deg', 1, '.3g', ' deg')}",
            f"  frequency          {num('frequency_hz', 1, '.5g', ' Hz')}",
        ])
    modes = "-".join(str(n) for n in report["modes"])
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
    from aerojax.model.structure import model_and_layout

    model, requested = model_from_args(args), _common.modes_from_args(args)
    wing, modes = model_and_layout(model, requested)  # a section: modes = SECTION
    y0 = initial_state_from_args(args, modes)  # refuses --pitch/--tip-flap before any search
    speed, u_f = speed_from_args(args, model, requested)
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
