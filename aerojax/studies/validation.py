"""Validation on published cases no one on this project wrote (docs/theory.md §9.6, §11.4).

:func:`validation_table` computes every case of docs/theory.md §9.6 and the real-wing checks
of §11.4 (tip mass, tip inertia, the Pazy and Tang–Dowell wings) and compares each with the
published value; ``aerojax validate`` prints it (:func:`format_table`) and
``tests/test_validation_cases.py`` asserts it. Each row states its tolerance. Rows whose
difference to the publication is known to exceed the tolerance asked (explained in
docs/theory.md §11.4) are kept as ``kind="known_deviation"``: shown as "outside", they pass
only while they stay within a documented outer bound, so that a regression still fails.

Typical-section speeds are reported as U* = U/(bω_α); the wings' in m/s and rad/s, the
real wings' frequencies in Hz. Published Pazy values are read from the shipped files
(``aerojax/model/data/``).
"""

from __future__ import annotations

import dataclasses
import math

import equinox as eqx
import numpy as np

from aerojax.linear.flutter import divergence, flutter
from aerojax.model.assembly import check_modes
from aerojax.model.benchmark_wings import (
    goland_wing,
    hale_wing,
    hodges_pierce_section,
    lee_price_wong_section,
)
from aerojax.model.closed_forms import tip_inertia_torsion_betas, tip_mass_flap_betas
from aerojax.model.real_wings import pazy_wing, read_table, tang_dowell_wing
from aerojax.model.spanwise import PointMasses, SpanwiseWing
from aerojax.model.typical_section import SECTION, TypicalSection
from aerojax.model.vacuum import vacuum_modes

#: Mode counts (flap, torsion, lag) used for the wings; converged to < 0.01 % (notebook 05).
WING_MODES = (4, 2, 1)
#: Pazy mode counts: in-vacuo frequencies, and flutter/divergence (< 0.1 % in U_F; §11.4).
PAZY_VACUUM_MODES = (8, 6, 4)
PAZY_FLUTTER_MODES = (8, 4, 1)
#: Tang & Dowell (2001), measured in-vacuo frequencies [Hz] (aerojax/model/data/README.md).
TANG_DOWELL_MEASURED_HZ = {"OOP1": 2.549, "IP1": 13.80, "T1": 26.17}
#: Where the known deviations are explained.
KNOWN_DEVIATIONS = "docs/theory.md §11.4"

#: In-vacuo modes, compiled (about 5× faster than op by op on the finite-element basis).
_vacuum_modes = eqx.filter_jit(vacuum_modes)


@dataclasses.dataclass(frozen=True)
class ValidationRow:
    """One published number and aerojax's value of it.

    ``kind`` is ``"relative"`` (pass if |value/published − 1| ≤ tolerance),
    ``"below"`` (pass if value < published; tolerance unused) or ``"known_deviation"``:
    ``tolerance`` is the one asked, which the value is known not to meet (the reason in
    ``explained``, e.g. docs/theory.md §11.4); the row passes while
    |value/published − 1| ≤ ``bound``, the documented outer bound, so a regression fails.
    """

    case: str
    quantity: str
    published: float
    value: float
    tolerance: float
    kind: str = "relative"
    source: str = ""
    bound: float = math.nan
    explained: str = ""

    def __post_init__(self):
        if self.kind not in ("relative", "below", "known_deviation"):
            raise ValueError(f"kind = {self.kind!r}: relative, below or known_deviation")
        if self.kind == "known_deviation" and not (self.bound > self.tolerance
                                                   and self.explained):
            raise ValueError("a known deviation needs bound > tolerance and explained")

    @property
    def relative_error(self) -> float:
        return self.value / self.published - 1.0

    @property
    def within_tolerance(self) -> bool:
        """The asked criterion: within ``tolerance`` (or below the published value)."""
        if not math.isfinite(self.value):
            return False
        if self.kind == "below":
            return self.value < self.published
        return abs(self.relative_error) <= self.tolerance

    @property
    def passed(self) -> bool:
        """Within tolerance; a known deviation: within its outer ``bound``."""
        if self.kind == "known_deviation":
            return math.isfinite(self.value) and abs(self.relative_error) <= self.bound
        return self.within_tolerance

    @property
    def criterion(self) -> str:
        if self.kind == "below":
            return "< published"
        return f"{self.tolerance:.0e}" if self.tolerance < 1e-3 else f"{100 * self.tolerance:g} %"

    @property
    def result(self) -> str:
        """"pass", "FAIL", or for a known deviation outside its tolerance
        "outside (docs/theory.md §11.4)" — "FAIL (beyond ±15 %)" past its bound."""
        if self.within_tolerance:
            return "pass"
        if self.kind != "known_deviation":
            return "FAIL"
        if not self.passed:
            return f"FAIL (beyond ±{100 * self.bound:g} %)"
        return f"outside ({self.explained})"


def _flutter(model, modes, aero):
    return flutter(model, modes, aero=aero)


def _divergence_speed(model, modes) -> float:
    return float(divergence(model, modes).speed)


def _speed_scale(section: TypicalSection) -> float:
    return float(section.semichord * section.omega_torsion)


def _neutral(model):
    """The same structure under one label, so that every case shares compilations."""
    return model.replace(name="validation")


def validation_table(*, wing_modes=WING_MODES) -> list[ValidationRow]:
    """Compute every published benchmark of docs/theory.md §9.6 and the real-wing checks
    of §11.4, and compare: :func:`benchmark_rows`, :func:`tip_body_rows`,
    :func:`pazy_rows`, :func:`tang_dowell_rows`, :func:`deformed_wing_rows`, in this
    order."""
    return [*benchmark_rows(wing_modes=wing_modes), *tip_body_rows(), *pazy_rows(),
            *tang_dowell_rows(), *deformed_wing_rows()]


def benchmark_rows(*, wing_modes=WING_MODES) -> list[ValidationRow]:
    """The typical sections, Goland and HALE wings of docs/theory.md §9.6."""
    wing_modes = check_modes(wing_modes)
    rows = []

    lpw = _neutral(lee_price_wong_section())
    scale = _speed_scale(lpw)
    wagner = _flutter(lpw, SECTION, "wagner")
    theo = _flutter(lpw, SECTION, "theodorsen")
    rows.append(ValidationRow(
        "Lee-Price-Wong section", "flutter U* (Wagner, Jones 2-lag)", 6.2851,
        float(wagner.speed) / scale, 1e-3, source="Lee, Price & Wong 1999"))
    rows.append(ValidationRow(
        "Lee-Price-Wong section", "flutter U* (Theodorsen; 'slightly lower')", 6.2851,
        float(theo.speed) / scale, 0.0, kind="below", source="docs/theory.md §9.6"))

    hp = _neutral(hodges_pierce_section())
    scale = _speed_scale(hp)
    mu, r2, a = 20.0, 6 / 25, -0.2
    rows.append(ValidationRow(
        "Hodges-Pierce section", "divergence U/(b w_theta) vs sqrt(mu r^2/(1+2a))",
        math.sqrt(mu * r2 / (1 + 2 * a)), _divergence_speed(hp, SECTION) / scale,
        1e-9, source="Hodges & Pierce Ch. 5"))
    speeds = {aero: float(_flutter(hp, SECTION, aero).speed) / scale
              for aero in ("theodorsen", "wagner", "quasi_steady")}
    rows.append(ValidationRow("Hodges-Pierce section", "flutter U/(b w_theta) (Theodorsen)",
                              2.2, speeds["theodorsen"], 0.03, source="Hodges & Pierce Ch. 5"))
    rows.append(ValidationRow("Hodges-Pierce section", "flutter U/(b w_theta) (Wagner)",
                              2.2, speeds["wagner"], 0.03, source="Hodges & Pierce Ch. 5"))
    rows.append(ValidationRow(
        "Hodges-Pierce section", "flutter quasi-steady / Theodorsen ('less than half')", 0.5,
        speeds["quasi_steady"] / speeds["theodorsen"], 0.0, kind="below",
        source="docs/theory.md §9.6"))

    goland = _neutral(goland_wing())
    res = _flutter(goland, wing_modes, "theodorsen")
    rows.append(ValidationRow(f"Goland wing ({wing_modes})", "flutter speed [m/s] (Theodorsen)",
                              137.2, float(res.speed), 0.02, source="Goland & Luke 1948"))
    rows.append(ValidationRow(f"Goland wing ({wing_modes})",
                              "flutter frequency [rad/s] (Theodorsen)", 70.7,
                              float(res.frequency), 0.02, source="Goland & Luke 1948"))

    hale = _neutral(hale_wing())
    L, c, gj, rho = 16.0, 1.0, 1e4, 0.0889
    e = 0.25 * c  # elastic axis at mid-chord: a quarter chord aft of the quarter chord
    q_d = (math.pi / (2 * L)) ** 2 * gj / (2 * math.pi * c * e)
    u_div = _divergence_speed(hale, wing_modes)
    rows.append(ValidationRow(f"HALE wing ({wing_modes})",
                              "divergence [m/s] vs strip closed form", math.sqrt(2 * q_d / rho),
                              u_div, 0.01, source="docs/theory.md §9.6"))
    rows.append(ValidationRow(f"HALE wing ({wing_modes})", "divergence [m/s]", 37.29, u_div,
                              0.02, source="Patil, Hodges & Cesnik 2001"))
    res = _flutter(hale, wing_modes, "theodorsen")
    rows.append(ValidationRow(f"HALE wing ({wing_modes})", "flutter speed [m/s] (Theodorsen)",
                              32.21, float(res.speed), 0.03, source="Patil, Hodges & Cesnik 2001"))
    rows.append(ValidationRow(f"HALE wing ({wing_modes})",
                              "flutter frequency [rad/s] (Theodorsen)", 22.61,
                              float(res.frequency), 0.03, source="Patil, Hodges & Cesnik 2001"))
    return rows


def _uniform_cantilever(n_elements=8, **changes) -> SpanwiseWing:
    """EI = m = L = GJ = I_α = 1 as a station table of equal elements (default
    finite-element basis: 4 sub-elements each)."""
    ones = [1.0] * n_elements
    base = dict(stations=np.linspace(0.0, 1.0, n_elements + 1), mass=ones, inertia=ones,
                ei_flap=ones, ei_lag=[100.0] * n_elements, gj=ones, chord=0.1, a_h=0.0,
                name="validation")
    return SpanwiseWing(**(base | changes))


def _omegas(wing, modes, label: str, n: int = 2) -> list[float]:
    """The first ``n`` in-vacuo ω [rad/s] of the modes labelled ``label`` (OOP, T, IP)."""
    named = dict(_vacuum_modes(wing, modes).labels())
    return [2 * math.pi * named[f"{label}{k}"] for k in range(1, n + 1)]


def tip_body_rows() -> list[ValidationRow]:
    """Uniform cantilevers with a tip mass (flap) and a tip inertia (torsion) against the
    classic frequency equations (docs/theory.md §11.2; :mod:`aerojax.model.closed_forms`).
    Eight elements, 32 finite elements in all; the two wings share one compilation."""
    rows = []
    ratio = 0.5  # M/(mL)
    n = 8
    modes = (4, 4, 1)
    wing = _uniform_cantilever(n, gj=[1e4] * n, masses=PointMasses(station=[1.0],
                                                                   mass=[ratio]))
    exact = tip_mass_flap_betas(ratio, 2) ** 2
    for k, (ours, ref) in enumerate(zip(_omegas(wing, modes, "OOP"), exact), 1):
        rows.append(ValidationRow(
            "Cantilever, tip mass M/mL = 0.5", f"flap {k}: w sqrt(mL^4/EI) vs frequency eq.",
            float(ref), ours, 1e-6,
            source="1 + cos b cosh b + (M/mL) b (cos b sinh b - sin b cosh b) = 0"))
    ratio = 0.2  # I_α L / I_tip
    wing = _uniform_cantilever(n, ei_flap=[1e4] * n, masses=PointMasses(
        station=[1.0], mass=[1e-9], pitch_inertia=[1.0 / ratio]))
    exact = tip_inertia_torsion_betas(ratio, 2)
    for k, (ours, ref) in enumerate(zip(_omegas(wing, modes, "T"), exact), 1):
        rows.append(ValidationRow(
            "Shaft, tip inertia I_a L/I_tip = 0.2",
            f"torsion {k}: w L sqrt(I_a/GJ) vs b tan b", float(ref), ours, 1e-6,
            source="b tan b = I_a L / I_tip"))
    return rows


def pazy_modal_published(source: str = "UM/NAST beam",
                         configuration: str = "skin1 (with skin), undeformed, no TE mass"
                         ) -> dict[str, float]:
    """Published Pazy natural frequencies [Hz] by mode label (OOP1, T1, IP1, …) from
    ``aerojax/model/data/pazy_modal_frequencies.csv``."""
    t = read_table("pazy_modal_frequencies.csv")
    rows = (t["configuration"] == configuration) & (t["source"] == source)
    return {str(k): float(v) for k, v in zip(t["mode_type"][rows], t["frequency_hz"][rows])}


def pazy_strip_published() -> dict[str, dict[str, float]]:
    """Published flutter speed [m/s], frequency [Hz] and divergence speed [m/s] of the
    undeformed Pazy wing with strip theory (``pazy_flutter_undeformed.csv``), by source:
    ``"NASTRAN SOL145"`` and ``"UM/NAST beam"``.

    The UM/NAST row's two speeds (83.6014, 83.6168 m/s) are told apart by the published
    V-g curves (``pazy_vg_beam_2D.csv``): divergence is the one nearer the crossing of the
    real branch (branch 1) — the file's note: the table swaps the two."""
    t = read_table("pazy_flutter_undeformed.csv")
    strip = (t["aero_label_in_source"] == "2D") & (t["te_mass_flag"] == 0)
    out = {}
    for model, name in (("MSC Nastran GFEM (SOL145)", "NASTRAN SOL145"),
                        ("UM/NAST equivalent beam", "UM/NAST beam")):
        (i,) = np.nonzero(strip & (t["model"] == model))[0]
        out[name] = dict(flutter=float(t["flutter_speed_m_s"][i]),
                         frequency=float(t["flutter_frequency_hz"][i]),
                         divergence=float(t["divergence_speed_m_s"][i]))
    vg = read_table("pazy_vg_beam_2D.csv")
    real = (vg["te_mass_flag"] == 0) & (vg["branch"] == 1)
    u, g = vg["speed_m_s"][real], vg["damping_re_lambda_rad_s"][real]
    j = int(np.nonzero((g[:-1] <= 0) & (g[1:] > 0))[0][0])
    crossing = u[j] - g[j] * (u[j + 1] - u[j]) / (g[j + 1] - g[j])
    um = out["UM/NAST beam"]
    pair = sorted((um["flutter"], um["divergence"]), key=lambda x: abs(x - crossing))
    um["divergence"], um["flutter"] = pair
    return out


def pazy_rows() -> list[ValidationRow]:
    """Pazy wing (docs/theory.md §11.3–11.4): in-vacuo frequencies vs the UM/NAST beam,
    Theodorsen flutter and divergence vs NASTRAN SOL145 and UM/NAST (strip theory)."""
    rows = []
    pazy = _neutral(pazy_wing())
    modes = check_modes(PAZY_VACUUM_MODES)
    published = pazy_modal_published()
    ours = dict(_vacuum_modes(pazy, tuple(modes)).labels())
    for label in ("OOP1", "OOP2", "T1", "OOP3", "IP1"):
        rows.append(ValidationRow(f"Pazy wing, in vacuo ({modes})", f"{label} [Hz]",
                                  published[label], ours[label], 0.02,
                                  source="Riso & Cesnik 2023, UM/NAST beam"))
    modes = check_modes(PAZY_FLUTTER_MODES)
    # the count search: the default search continues Wagner's first crossing, another
    # branch on this wing, and falls back to this same search (docs/theory.md §6.6, §11.4)
    res = flutter(pazy, modes, aero="theodorsen", method="grid")
    u_div = _divergence_speed(pazy, modes)
    hz = float(res.frequency) / (2 * math.pi)
    strip = pazy_strip_published()
    for source, ref in strip.items():
        cite = f"Riso & Cesnik 2023, {source}"
        rows.append(ValidationRow(f"Pazy wing ({modes})",
                                  f"flutter speed [m/s] (Theodorsen) vs {source}",
                                  ref["flutter"], float(res.speed), 0.03, source=cite))
        rows.append(ValidationRow(f"Pazy wing ({modes})",
                                  f"flutter frequency [Hz] (Theodorsen) vs {source}",
                                  ref["frequency"], hz, 0.05, source=cite))
    for source, ref in strip.items():
        rows.append(ValidationRow(f"Pazy wing ({modes})", f"divergence [m/s] vs {source}",
                                  ref["divergence"], u_div, 0.03, kind="known_deviation",
                                  bound=0.10, explained=KNOWN_DEVIATIONS,
                                  source=f"Riso & Cesnik 2023, {source}"))
    return rows


def tang_dowell_rows() -> list[ValidationRow]:
    """Tang–Dowell wing's in-vacuo frequencies vs the measured ones: outside the 5 %
    asked, from the data set (docs/theory.md §11.4)."""
    modes = (6, 4, 3)
    ours = dict(_vacuum_modes(_neutral(tang_dowell_wing()), modes).labels())
    names = {"OOP1": "flap", "IP1": "chord", "T1": "torsion"}
    return [ValidationRow(f"Tang-Dowell wing, in vacuo ({check_modes(modes)})",
                          f"{names[label]} {label} [Hz] vs measured", hz, ours[label], 0.05,
                          kind="known_deviation", bound=0.15, explained=KNOWN_DEVIATIONS,
                          source="Tang & Dowell 2001 (measured)")
            for label, hz in TANG_DOWELL_MEASURED_HZ.items()]


#: Tang & Dowell (2001) measurements the deformed-wing rows compare with: (quantity,
#: root angle [deg], airspeed [m/s]) → value, from aerojax/model/data/tang_dowell_static_*.csv.
DEFORMED_MODES = (8, 4, 4)
#: Gravity of the Tang–Dowell tests [m/s²] (aerojax/model/data/tang_dowell_wing.md).
TANG_DOWELL_GRAVITY = 9.807


def _published(name: str, source: str, quantity: str, key: str, at: float, **where) -> float:
    """The value of ``quantity`` by ``source`` at ``key == at`` (and ``where``) in a
    shipped table."""
    t = read_table(name)
    pick = (t["source"] == source) & (t["quantity"] == quantity) & np.isclose(t[key], at)
    for column, value in where.items():
        pick &= np.isclose(t[column], value)
    return float(t["value"][pick][0])


def deformed_wing_rows() -> list[ValidationRow]:
    """The Tang–Dowell wing under its weight and at incidence (docs/theory.md §13.5):
    tip deflections against the measurement, within 10 % (gravity tests: 5 %)."""
    from aerojax.model.loads import StaticLoads
    from aerojax.static.equilibrium import equilibrium

    wing = _neutral(tang_dowell_wing())
    source = "Tang & Dowell 2001 (measured)"
    exp = "Tang & Dowell (2001) experiment"
    rows = []
    for angle, quantity, field in ((0.0, "tip_flapwise_displacement_m", 0),
                                   (45.0, "tip_flapwise_displacement_m", 0),
                                   (45.0, "tip_chordwise_displacement_m", 2),
                                   (90.0, "tip_chordwise_displacement_m", 2)):
        e = equilibrium(wing, 0.0, DEFORMED_MODES, StaticLoads(
            root_angle=math.radians(angle), gravity=TANG_DOWELL_GRAVITY))
        what = "sag" if field == 0 else "chordwise deflection"
        published = _published("tang_dowell_static_vs_root_angle.csv", exp, quantity,
                               "root_angle_deg", angle)
        rows.append(ValidationRow(
            f"Tang-Dowell wing, gravity, root angle {angle:g} deg ({check_modes(DEFORMED_MODES)})",
            f"tip {what} [m]", published, float(e.tip[field]), 0.05, source=source))
    for quantity, speed, label in (("tip_flapwise_displacement_m", 20.052, "tip deflection [m]"),
                                   ("tip_twist_deg", 30.058, "tip twist [deg]")):
        published = _published("tang_dowell_static_vs_airspeed.csv", exp, quantity,
                               "airspeed_m_s", speed, root_angle_deg=1.0)
        e = equilibrium(wing, speed, DEFORMED_MODES, StaticLoads(
            root_angle=math.radians(1.0), gravity=TANG_DOWELL_GRAVITY))
        value = (-float(e.tip[0]) if quantity.startswith("tip_flap")
                 else math.degrees(float(e.tip[1])))
        rows.append(ValidationRow(
            f"Tang-Dowell wing, 1 deg, {speed:.1f} m/s, gravity ({check_modes(DEFORMED_MODES)})",
            label, published, value, 0.10, source=source))
    return rows


def format_table(rows) -> str:
    """A plain-text table: case, quantity, published, aerojax, relative error, pass/fail."""
    header = ("case", "quantity", "published", "aerojax", "rel. error", "tolerance", "result")
    body = [(r.case, r.quantity, f"{r.published:.6g}", f"{r.value:.6g}",
             f"{r.relative_error:+.2e}", r.criterion, r.result) for r in rows]
    widths = [max(len(str(x)) for x in col) for col in zip(header, *body)]
    lines = ["  ".join(str(x).ljust(w) for x, w in zip(line, widths)).rstrip()
             for line in [header, *body]]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def all_passed(rows) -> bool:
    """Every row passed (a known deviation: within its outer bound)."""
    return bool(np.all([r.passed for r in rows]))
