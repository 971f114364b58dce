"""``aerojax equilibrium``: the static aeroelastic equilibrium of a loaded wing.

    aerojax equilibrium --case 1 --speed 60 --root-angle 2 --gravity
    aerojax equilibrium --wing tang-dowell --speed 0 --gravity --json
    aerojax equilibrium --case 1 --speeds 0:200:21 --root-angle 1 --json
    aerojax equilibrium --wing pazy --speeds 0:60:7 --root-angle 7 --beam exact

The equilibrium under the static loads (``--root-angle``, ``--gravity``, ``--tip-force``,
``--tip-moment``; docs/theory.md §13.1) at ``--speed U``, or at each speed of ``--speeds
LO:HI:N`` solved in order, each from the previous one (continuation in speed,
docs/theory.md §13.2). It reports the status (``converged``, ``not_converged``,
``no_equilibrium`` — past divergence or a static fold —, ``invalid_input``), the tip
deflection [m, up], tip twist [deg, nose up], tip lag [m, aft] and the relative residual;
the deflections are null unless the status is ``converged``. With ``--json``: ONE JSON
object (:func:`equilibrium_report`), its per-speed values under ``rows`` with ``--speeds``.

``--beam exact`` solves the geometrically exact beam instead (docs/theory.md §14, with
``--elements`` finite elements; steady strip loads on the deformed sections, lift slope
2π as the second-order model's): the first speed from rest by continuation in load, the
others in order, each from the previous equilibrium (statuses ``converged``,
``not_converged``, ``unstable``), the same keys, plus ``beam`` and ``elements``; the twist
is the tip section's rotation about the span axis.
"""

from __future__ import annotations

import math

from aerojax.cli import _common, program_cache


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "equilibrium", help="static equilibrium of a loaded wing (tip deflection, twist)",
        description="The static aeroelastic equilibrium (docs/theory.md §13.2) under a root "
        "angle, gravity and tip loads: tip deflection, twist and lag at one speed or "
        "along a speed range.")
    _common.add_wing_arguments(parser)
    speed = parser.add_mutually_exclusive_group(required=True)
    checked = dict(action=_common.Checked)
    speed.add_argument("--speed", metavar="M/S", check=_common.numeric(at_least=0),
                       help="the flow speed [m/s] >= 0", **checked)
    speed.add_argument("--speeds", metavar="LO:HI:N", check=_speed_range,
                       help="N speeds [m/s] from LO to HI, solved in order (continuation "
                       "in speed)", **checked)
    _common.add_modes_argument(parser)
    _common.add_load_arguments(parser)
    parser.add_argument("--beam", default="second-order", metavar="{second-order,exact}",
                        check=_common.one_of(BEAMS),
                        help="the structural model: the paper's second-order (Hodges–Dowell) "
                        "Galerkin beam (default) or the geometrically exact beam "
                        "(docs/theory.md §14)", **checked)
    parser.add_argument("--elements", default=32, metavar="N",
                        check=_element_count,
                        help="finite elements of the exact beam (2..400, default 32)",
                        **checked)
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object instead of the text summary")
    parser.set_defaults(func=run)


#: ``--beam`` choices.
BEAMS = ("second-order", "exact")


def _element_count(option: str, text: str) -> int:
    """``--elements N``: an integer in 2..400."""
    try:
        value = int(text)
    except ValueError:
        value = None
    if value is None or not 2 <= value <= 400:
        raise _common.refuse(option, text, "it must be an integer from 2 to 400")
    return value


def _speed_range(option: str, text: str):
    """``--speeds LO:HI:N``: N speeds >= 0, ends included."""
    lo, hi, n = _common.parse_range(option, text, max_count=10**4)
    if lo < 0:
        raise _common.refuse(option, text, "the speeds must be >= 0 m/s")
    return lo, hi, n


def equilibrium_values(wing, speeds, modes, loads, cache=None) -> tuple:
    """(status, tip (…, 3), residual, Newton steps) of :func:`aerojax.equilibrium` at the
    1-D array ``speeds``. ``cache``: a folder where the job is kept as one compiled
    program (:func:`program_cache.cached_program`); None: the library call."""
    import jax

    import aerojax

    def job(wing_, speeds_, loads_):
        eq = aerojax.equilibrium(wing_, speeds_, modes, loads_)
        return eq.status, eq.tip, eq.residual, eq.newton_steps

    if cache is None:
        return job(wing, speeds, loads)
    leaves, tree = jax.tree_util.tree_flatten((wing, speeds, loads))

    def equilibrium_job(*leaves):
        return job(*tree.unflatten(leaves))

    program = program_cache.cached_program(cache, ("equilibrium", str(tree), tuple(modes)),
                                     equilibrium_job, *leaves)
    return program(*leaves)


def _row(speed, status, tip, residual, steps) -> dict:
    from aerojax.static.equilibrium import EquilibriumStatus, equilibrium_status_label

    ok = int(status) == EquilibriumStatus.CONVERGED
    return {
        "speed": float(speed),
        "status": equilibrium_status_label(int(status)),
        "tip_deflection_m": _common.finite_or_none(0.0 - tip[0]) if ok else None,
        "tip_twist_deg": _common.finite_or_none(math.degrees(float(tip[1]))) if ok else None,
        "tip_lag_m": _common.finite_or_none(tip[2]) if ok else None,
        "residual": _common.finite_or_none(residual),
        "newton_steps": int(steps),
    }


def equilibrium_report(wing, speeds, modes, loads, *, label: str, single: bool,
                       cache=None) -> dict:
    """The equilibrium of ``wing`` under ``loads`` (a :class:`~aerojax.StaticLoads`) as a
    JSON-ready dict: ``wing``, ``modes``, ``loads`` (:func:`_common.loads_report`) and per
    speed ``speed`` [m/s], ``status``, ``tip_deflection_m`` [m, up], ``tip_twist_deg`` [deg,
    nose up], ``tip_lag_m`` [m, aft] (null unless converged), ``residual`` (‖R‖/‖F‖) and
    ``newton_steps`` — at the top level when ``single``, else a list ``rows``."""
    import numpy as np

    status, tip, residual, steps = (np.asarray(a) for a in equilibrium_values(
        wing, np.asarray(speeds, dtype=np.float64), modes, loads, cache=cache))
    rows = [_row(u, *values) for u, *values in zip(speeds, status, tip, residual, steps)]
    report = {"wing": label, "modes": list(modes), "loads": _common.loads_report(loads)}
    if single:
        return {**report, **rows[0]}
    return {**report, "rows": rows}


def exact_report(wing, speeds, loads, *, elements: int, label: str, single: bool) -> dict:
    """:func:`equilibrium_report`'s keys for the geometrically exact beam of ``wing``
    (``modes`` null; ``beam``: "exact", ``elements``), the speeds solved in order
    (:func:`~aerojax.static.exact_equilibrium.beam_equilibria` with continuation)."""
    import numpy as np

    from aerojax.model.exact_beam import exact_beam
    from aerojax.static.exact_equilibrium import BeamEquilibriumStatus, beam_equilibria

    beam = exact_beam(wing, elements=elements)
    eq = beam_equilibria(beam, loads, np.asarray(speeds, dtype=np.float64), continuation=True)
    status, tip_q = np.asarray(eq.status), np.asarray(eq.coordinates[:, -1, :3])
    twist, residual = np.asarray(eq.tip_rotation[:, 0]), np.asarray(eq.residual)
    rows = []
    for i, speed in enumerate(speeds):
        ok = int(status[i]) == BeamEquilibriumStatus.CONVERGED
        rows.append({
            "speed": float(speed), "status": BeamEquilibriumStatus.label_of(int(status[i])),
            "tip_deflection_m": _common.finite_or_none(-tip_q[i, 2]) if ok else None,
            "tip_twist_deg": _common.finite_or_none(math.degrees(twist[i])) if ok else None,
            "tip_lag_m": _common.finite_or_none(tip_q[i, 1]) if ok else None,
            "residual": _common.finite_or_none(residual[i]),
            "newton_steps": int(np.asarray(eq.newton_steps)[i])})
    report = {"wing": label, "modes": None, "beam": "exact", "elements": beam.n_elements,
              "loads": _common.loads_report(loads)}
    return {**report, **rows[0]} if single else {**report, "rows": rows}


def build_report(args) -> dict:
    """The report of ``aerojax equilibrium`` for parsed ``args``."""
    import numpy as np

    import aerojax

    wing = _common.wing_from_args(args)
    loads = _common.loads_from_args(args) or aerojax.StaticLoads()
    single = args.speeds is None
    speeds = [args.speed] if single else list(np.linspace(*args.speeds))
    label = _common.wing_label(args, wing)
    if args.beam == "exact":
        return exact_report(wing, speeds, loads, elements=args.elements, label=label,
                            single=single)
    modes = _common.modes_from_args(args)
    return equilibrium_report(wing, speeds, modes, loads, label=label, single=single,
                              cache=getattr(args, "cache_folder", None))


#: What the text summary says where the status is not ``converged``.
_NO_DEFLECTION = {"not_converged": "Newton did not converge",
                  "unstable": "the equilibrium found is unstable (buckled or diverged)",
                  "no_equilibrium": "no stable equilibrium: past divergence or a static fold",
                  "invalid_input": "invalid input"}


def _text_row(row: dict) -> str:
    line = f"  U = {row['speed']:10.4f} m/s  {row['status']:<15}"
    if row["tip_deflection_m"] is None:
        return f"{line} ({_NO_DEFLECTION.get(row['status'], row['status'])})"
    return (f"{line} tip deflection {row['tip_deflection_m']:+.6e} m (up), twist "
            f"{row['tip_twist_deg']:+.6e} deg, lag {row['tip_lag_m']:+.6e} m, "
            f"residual {row['residual']:.1e}")


def format_text(report: dict) -> str:
    """The readable summary of an :func:`equilibrium_report` dict."""
    ld = report["loads"]
    model = (f"geometrically exact beam, {report['elements']} elements"
             if report.get("beam") == "exact" else
             "modes " + "-".join(str(n) for n in report["modes"]) + " (flap-torsion-lag)")
    lines = [f"aerojax equilibrium: {report['wing']}, {model}",
             f"  loads: root angle {ld['root_angle_deg']:g} deg, gravity "
             f"{ld['gravity_m_s2']:g} m/s^2, tip force {ld['tip_force_n']:g} N, tip moment "
             f"{ld['tip_moment_nm']:g} N m"]
    lines += [_text_row(row) for row in report.get("rows", [report])]
    return "\n".join(lines)


def run(args) -> int:
    report = build_report(args)
    print(_common.dump_json(report) if args.json else format_text(report))
    return 0
