"""Validation on published cases no one on this project wrote (docs/theory.md §9.6).

:func:`validation_table` computes every case of docs/theory.md §9.6 and compares it with the
published value; ``aerojax validate`` prints it (:func:`format_table`) and
``tests/test_validation_cases.py`` asserts it. Each row states its tolerance.

Typical-section speeds are reported as U* = U/(bω_α); the wings' in m/s and rad/s.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from aerojax.linear.flutter import divergence, flutter
from aerojax.model.assembly import check_modes
from aerojax.model.benchmark_wings import (
    goland_wing,
    hale_wing,
    hodges_pierce_section,
    lee_price_wong_section,
)
from aerojax.model.typical_section import SECTION, TypicalSection

#: Mode counts (flap, torsion, lag) used for the wings; converged to < 0.01 % (notebook 05).
WING_MODES = (4, 2, 1)


@dataclasses.dataclass(frozen=True)
class ValidationRow:
    """One published number and aerojax's value of it.

    ``kind`` is ``"relative"`` (pass if |value/published − 1| ≤ tolerance) or
    ``"below"`` (pass if value < published; tolerance unused).
    """

    case: str
    quantity: str
    published: float
    value: float
    tolerance: float
    kind: str = "relative"
    source: str = ""

    @property
    def relative_error(self) -> float:
        return self.value / self.published - 1.0

    @property
    def passed(self) -> bool:
        if not math.isfinite(self.value):
            return False
        if self.kind == "below":
            return self.value < self.published
        return abs(self.relative_error) <= self.tolerance

    @property
    def criterion(self) -> str:
        if self.kind == "below":
            return "< published"
        return f"{self.tolerance:.0e}" if self.tolerance < 1e-3 else f"{100 * self.tolerance:g} %"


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
    """Compute every published benchmark of docs/theory.md §9.6 and compare."""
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


def format_table(rows) -> str:
    """A plain-text table: case, quantity, published, aerojax, relative error, pass/fail."""
    header = ("case", "quantity", "published", "aerojax", "rel. error", "tolerance", "result")
    body = [(r.case, r.quantity, f"{r.published:.6g}", f"{r.value:.6g}",
             f"{r.relative_error:+.2e}", r.criterion, "pass" if r.passed else "FAIL")
            for r in rows]
    widths = [max(len(str(x)) for x in col) for col in zip(header, *body)]
    lines = ["  ".join(str(x).ljust(w) for x, w in zip(line, widths)).rstrip()
             for line in [header, *body]]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def all_passed(rows) -> bool:
    return bool(np.all([r.passed for r in rows]))
