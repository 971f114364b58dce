"""``aerojax flutter``: flutter speed and frequency and divergence speed of one wing.

    aerojax flutter --case 1 --modes 4 2 2
    aerojax flutter --wing examples/case1_dimensional.toml --json
    aerojax flutter --case 1 --root-angle 0.2 --gravity --json

With a load option (``--root-angle``, ``--gravity``, ``--tip-force``, ``--tip-moment``;
:func:`aerojax.cli._common.add_load_arguments`) it is the flutter of the deformed wing,
linearized about its static equilibrium at each speed (docs/theory.md §13.3), and the
report adds the static tip deflection and twist at U_F and the loads.

With ``--json`` it prints ONE JSON object (see :func:`flutter_report` for its keys; values
not found below ``u_max`` are ``null``). To extend the command, add arguments in
:func:`register` and keys in :func:`build_report`; :func:`format_text` prints unknown keys
generically.
"""

from __future__ import annotations

import math

from aerojax.cli import _common, program_cache

#: Keys :func:`format_text` lays out itself; any other key is printed as ``key: value``.
_BASE_KEYS = ("wing", "modes", "u_max", "flutter_speed", "flutter_frequency_hz",
              "flutter_eigenvalue", "status", "divergence_speed", "divergence_status",
              "divergence_speed_closed_form", "paper", "static_tip_deflection_m",
              "static_tip_twist_deg", "loads")


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "flutter", help="flutter and divergence speeds of a wing",
        description="Linear flutter speed and frequency and divergence speed "
        "(quasi-steady strip theory, docs/theory.md §6), searched on (0, u_max].")
    _common.add_wing_arguments(parser)
    _common.add_modes_argument(parser)
    _common.add_aero_argument(parser)
    checked = dict(action=_common.Checked)
    parser.add_argument("--u-max", default=None, metavar="M/S", check=_common.numeric(above=0),
                        help="upper end of the speed search [m/s] "
                        "(default: 2 x the wing's reference speed b*omega_alpha*sqrt(mu))",
                        **checked)
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object instead of the text summary")
    parser.add_argument("--grad", default=None, metavar="P1,P2,...", check=_common.names,
                        help="add a 'gradient' object: dU_F/dp [m/s per unit of p] for these "
                        "NondimensionalWing fields (e.g. mu,a_h,x_alpha; exact, implicit "
                        "function theorem)", **checked)
    _common.add_load_arguments(parser)
    parser.set_defaults(func=run)


def flutter_report(wing, modes, *, u_max=None, label: str | None = None,
                   case: int | None = None, aero: str = "quasi_steady",
                   cache=None, loads=None) -> dict:
    """Flutter and divergence of ``wing`` as a JSON-ready dict.

    Keys: ``wing`` (label), ``modes`` ([flap, torsion, lag]), ``u_max`` [m/s],
    ``flutter_speed`` [m/s], ``flutter_frequency_hz`` [Hz], ``flutter_eigenvalue``
    ([Re, Im] in 1/s), ``status`` (the flutter search's status: ``found``, ``not_found``,
    ``unstable_at_start``, ``not_converged``), ``divergence_speed`` [m/s],
    ``divergence_status``, ``divergence_speed_closed_form`` [m/s] (docs/theory.md §2.3), and
    ``paper`` (Table 2's values for a paper case and mode combination, else null),
    ``aero`` (the aerodynamic model) and ``flutter_reduced_frequency`` (k_F = ω_F b/U_F).
    Values not found are None (JSON null). ``cache``: a folder where the whole job is kept
    as one compiled program (:func:`program_cache.cached_program`); None: the library calls.
    ``loads``: :class:`~aerojax.StaticLoads` — the flutter of the deformed wing
    (docs/theory.md §13.3) whose ``divergence_speed`` and ``divergence_status`` are its
    static limit (:func:`aerojax.static_limit`: the lowest speed without a stable
    equilibrium, det K(U) = 0 at zero load; the closed form stays the straight wing's),
    and the keys ``static_tip_deflection_m`` [m, up] and ``static_tip_twist_deg`` [deg,
    nose up] (the equilibrium's tip at U_F, null where flutter was not found) and
    ``loads`` (:func:`_common.loads_report`).
    """
    from aerojax.linear.flutter import Status, status_label
    from aerojax.model.paper_data import table2
    from aerojax.model.structure import as_model

    label = label if label is not None else as_model(wing).name
    values = flutter_values(as_model(wing), modes, u_max=u_max, aero=aero, cache=cache,
                            loads=loads)
    speed, omega, lam, k_f, status, u_max, dv_speed, dv_status, closed = values[:9]
    found = int(status) == Status.FOUND
    lam = complex(lam)
    # Table 2 is the straight wing's: no comparison for the deformed one
    paper = table2(case, modes) if case is not None and loads is None else None
    report = {
        "wing": label,
        "modes": list(modes),
        "u_max": float(u_max),
        "flutter_speed": _common.finite_or_none(speed),
        "flutter_frequency_hz": _common.finite_or_none(float(omega) / (2 * math.pi))
        if found else None,
        "flutter_eigenvalue": [lam.real, lam.imag] if found else None,
        "status": status_label(status),
        "divergence_speed": _common.finite_or_none(dv_speed),
        "divergence_status": status_label(dv_status),
        "divergence_speed_closed_form": _common.finite_or_none(closed),
        "paper": None if paper is None else {
            "table": "Table 2", "flutter_speed": paper[0], "divergence_speed": paper[1]},
        "aero": aero,
        "flutter_reduced_frequency": _common.finite_or_none(k_f) if found else None,
    }
    if loads is not None:
        tip = values[9]
        report["static_tip_deflection_m"] = (_common.finite_or_none(0.0 - tip[0]) if found
                                             else None)
        report["static_tip_twist_deg"] = (_common.finite_or_none(math.degrees(float(tip[1])))
                                          if found else None)
        report["loads"] = _common.loads_report(loads)
    return report


def flutter_values(wing, modes, *, u_max=None, aero="quasi_steady", cache=None,
                   loads=None) -> tuple:
    """Flutter and divergence of a Wing or TypicalSection as arrays: (U_F, ω_F, λ, k_F,
    status, u_max, U_D, divergence status, closed-form U_D), and with ``loads`` (a
    :class:`~aerojax.StaticLoads`: the deformed wing) the equilibrium's tip at U_F (flap w
    [m, down], twist [rad], lag [m]) last. ``cache``: a folder where the job is kept as one
    compiled program (:func:`program_cache.cached_program`, shared by the commands that solve
    it); None: the library calls."""
    import jax

    from aerojax.linear.flutter import Status

    if cache is not None:
        leaves, tree = jax.tree_util.tree_flatten((wing, loads))

        def flutter_job(*leaves):
            return _flutter_values(*tree.unflatten(leaves), modes, u_max, aero)

        program = program_cache.cached_program(
            cache, ("flutter", str(tree), tuple(modes), u_max, aero), flutter_job, *leaves)
        values = program(*leaves)
        # the deformed wing's eigenvalue grid has nothing to fall back to (p-k has the march)
        if (loads is not None and aero != "theodorsen") or int(values[4]) != Status.NOT_CONVERGED:
            return values
    return _flutter_values(wing, loads, modes, u_max, aero)  # a concrete call can fall back


def _flutter_values(wing, loads, modes, u_max, aero) -> tuple:
    """The arrays :func:`flutter_report` reads (traceable: the cached program's body)."""
    import jax

    import aerojax

    fl = aerojax.flutter(wing, modes, u_max=u_max, aero=aero, loads=loads)
    # the loaded wing diverges where its stable equilibrium ends (its static limit)
    dv = (aerojax.divergence(wing, modes, u_max=u_max) if loads is None
          else aerojax.static_limit(wing, modes, loads, u_max=u_max))
    # one compiled program, not one per eager operation of the formula
    closed = jax.jit(lambda w: w.divergence_speed_closed_form)(wing)
    values = (fl.speed, fl.frequency, fl.eigenvalue, fl.reduced_frequency, fl.status,
              fl.u_max, dv.speed, dv.status, closed)
    return values if loads is None else (*values, fl.static_tip)


def build_report(args) -> dict:
    """The report of ``aerojax flutter`` for parsed ``args`` (extension point)."""
    loads = _common.loads_from_args(args)
    grad = getattr(args, "grad", None)
    if grad and loads is not None:
        raise _common.refuse("--grad", ",".join(grad), "it applies to the straight wing "
                             f"only, not with {_common.load_options_given(args)[0]}")
    wing = _common.wing_from_args(args)
    modes = _common.modes_from_args(args)
    nd = gradient_wing(wing, grad) if grad else None  # checked before any search
    report = flutter_report(wing, modes, u_max=args.u_max, label=_common.wing_label(args, wing),
                            case=args.case, aero=args.aero,
                            cache=getattr(args, "cache_folder", None), loads=loads)
    if grad:
        report["gradient"] = flutter_gradient(nd, modes, grad, u_max=args.u_max,
                                              aero=args.aero)
    return report


def gradient_wing(wing, names):
    """The NondimensionalWing that ``--grad`` differentiates, its ``names`` checked."""
    import aerojax

    nd = _common.parameters_of(wing)
    if not isinstance(nd, aerojax.NondimensionalWing):
        raise _common.refuse("--grad", ",".join(names), "it needs a wing with nondimensional "
                             "parameters (a paper case or a wing file), not a typical section")
    _common.check_fields("--grad", ",".join(names), names, nd)
    return nd


def flutter_gradient(wing, modes, names, *, u_max=None, aero="quasi_steady") -> dict:
    """``{p: dU_F/dp}`` [m/s per unit of p] over NondimensionalWing fields ``names``."""
    import jax

    import aerojax

    nd = gradient_wing(wing, names)
    g = jax.grad(lambda w: aerojax.flutter(w, modes, u_max=u_max, aero=aero).speed)(nd)
    return {n: _common.finite_or_none(getattr(g, n)) for n in names}


_COLUMN = 44  # where the paper comparison starts in the text summary


def _speed_line(name, symbol, value, status, u_max, paper) -> str:
    if value is None:
        return f"  {name:<18} {symbol} : none below u_max = {u_max:.3f} m/s ({status})"
    line = f"  {name:<18} {symbol} = {value:.6f} m/s"
    if paper is not None:
        rel = _common.relative_error(value, paper)
        line = f"{line:<{_COLUMN}}(paper Table 2: {paper:.3f} m/s, {_common.percent(rel)})"
    return line


def format_text(report: dict) -> str:
    """The readable summary of a :func:`flutter_report` dict."""
    from aerojax.model.paper_data import CASE1_FLUTTER_FREQUENCY_HZ

    paper = report.get("paper") or {}
    modes = "-".join(str(n) for n in report["modes"])
    lines = [f"aerojax flutter: {report['wing']}, modes {modes} (flap-torsion-lag)"]
    lines.append(_speed_line("flutter speed", "U_F", report["flutter_speed"],
                             report["status"], report["u_max"], paper.get("flutter_speed")))
    if report["flutter_frequency_hz"] is not None:
        f_hz = report["flutter_frequency_hz"]
        line = f"  {'flutter frequency':<18} f_F = {f_hz:.4f} Hz"
        if report["wing"] == "case 1" and "loads" not in report:
            rel = _common.relative_error(f_hz, CASE1_FLUTTER_FREQUENCY_HZ)
            line = (f"{line:<{_COLUMN}}(paper §3.1: about {CASE1_FLUTTER_FREQUENCY_HZ} Hz, "
                    f"{_common.percent(rel)})")
        lines.append(line)
    loaded = "loads" in report  # the loaded wing diverges at its static limit
    lines.append(_speed_line("static limit" if loaded else "divergence speed", "U_D",
                             report["divergence_speed"], report["divergence_status"],
                             report["u_max"], paper.get("divergence_speed")))
    closed = report["divergence_speed_closed_form"]
    if closed is not None:
        label = "(straight, closed)" if loaded else "(closed form)"
        lines.append(f"  {label:<18} U_D = {closed:.6f} m/s")
    lines.append(f"  search range       0 < U <= {report['u_max']:.3f} m/s; "
                 f"flutter: {report['status']}, divergence: {report['divergence_status']}")
    if "loads" in report:
        lines.append(_static_line(report))
    for key, value in report.items():
        if key not in _BASE_KEYS:
            lines.append(f"  {key}: {value}")
    return "\n".join(lines)


def _static_line(report: dict) -> str:
    """The deformed wing's line: its loads and the static tip deflection and twist at U_F."""
    ld = report["loads"]
    loads = (f"root angle {ld['root_angle_deg']:g} deg, gravity {ld['gravity_m_s2']:g} "
             f"m/s^2, tip force {ld['tip_force_n']:g} N, tip moment {ld['tip_moment_nm']:g} "
             "N m")
    if report["static_tip_deflection_m"] is None:
        return f"  deformed wing      {loads}; static tip at U_F: none ({report['status']})"
    return (f"  deformed wing      {loads}; static tip at U_F: deflection "
            f"{report['static_tip_deflection_m']:.6g} m (up), twist "
            f"{report['static_tip_twist_deg']:.6g} deg")


def run(args) -> int:
    report = build_report(args)
    print(_common.dump_json(report) if args.json else format_text(report))
    return 0
