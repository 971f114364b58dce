"""Published benchmark structures (docs/theory.md §9.6): the Goland and Patil–Hodges–Cesnik HALE
wings and the Lee–Price–Wong and Hodges–Pierce typical sections.

All are undamped and use aerojax's sign conventions (elastic axis ``a_h·b`` aft of
mid-chord, centre of mass ``x_α·b`` aft of the elastic axis). The typical sections are
scaled to b = 1 m, ω_α = 1 rad/s, ρ = 1 kg/m³, so that their speeds in m/s are the
nondimensional U* = U/(bω_α) of the papers.
"""

from __future__ import annotations

import math

from aerojax.core.errors import AerojaxInputError
from aerojax.model.real_wings import pazy_wing, tang_dowell_wing
from aerojax.model.typical_section import TypicalSection, typical_section
from aerojax.model.wing import Wing


def goland_wing() -> Wing:
    """Goland's clean wing (Goland 1945; Goland & Luke 1948), SI units.

    Semi-span 6.096 m, chord 1.8288 m, EA at 33 % chord (a_h = −0.34), CG at 43 % chord
    (x_α = 0.2), m = 35.71 kg/m, I_α = 8.64 kg·m, EI = 9.77e6 N·m², GJ = 0.987e6 N·m²,
    sea-level ρ = 1.225 kg/m³; EI_lag = 100 EI (not given; does not enter linear flutter).
    Strip theory with Theodorsen aerodynamics: flutter 137.2 m/s at 70.7 rad/s.
    """
    return Wing(span=6.096, chord=1.8288, a_h=-0.34, x_alpha=0.2, mass=35.71, inertia=8.64,
                ei_flap=9.77e6, ei_lag=9.77e8, gj=0.987e6, rho=1.225, name="Goland wing")


def hale_wing() -> Wing:
    """Patil, Hodges & Cesnik (2001) HALE wing at 20 km, SI units.

    Semi-span 16 m, chord 1 m, EA and CG at mid-chord, m = 0.75 kg/m, I_α = 0.1 kg·m,
    GJ = 1e4, EI flap 2e4, EI lag 4e6 N·m², ρ = 0.0889 kg/m³. Published (finite-state
    aerodynamics): flutter 32.21 m/s at 22.61 rad/s, divergence 37.29 m/s.
    """
    return Wing(span=16.0, chord=1.0, a_h=0.0, x_alpha=0.0, mass=0.75, inertia=0.1,
                ei_flap=2e4, ei_lag=4e6, gj=1e4, rho=0.0889, name="HALE wing")


def lee_price_wong_section(cubic_pitch: float = 0.0,
                           quintic_pitch: float = 0.0) -> TypicalSection:
    """Lee, Price & Wong (1999) typical section: μ = 100, a_h = −½, x_α = ¼, r_α = ½,
    ω_h/ω_α = 0.2, undamped; optional cubic pitch stiffness β_α (their LCO studies) and
    quintic β₅. Wagner/Jones linear flutter U* = 6.2851."""
    return typical_section(mu=100.0, a_h=-0.5, x_alpha=0.25, r_alpha=0.5,
                           frequency_ratio=0.2, cubic_pitch=cubic_pitch,
                           quintic_pitch=quintic_pitch, name="Lee-Price-Wong section")


def hodges_pierce_section() -> TypicalSection:
    """Hodges & Pierce (Ch. 5) typical section: a_h = −1/5, x_θ = 1/10, μ = 20,
    r² = 6/25, σ = ω_h/ω_θ = 2/5. Divergence U_D/(bω_θ) = √(μr²/(1+2a)) = 2√2; flutter
    with Theodorsen / Wagner aerodynamics near U/(bω_θ) ≈ 2.2."""
    return typical_section(mu=20.0, a_h=-0.2, x_alpha=0.1, r_alpha=math.sqrt(6 / 25),
                           frequency_ratio=0.4, name="Hodges-Pierce section")


#: ``--wing`` names of the presets.
BENCHMARK_WINGS = {
    "goland": goland_wing,
    "hale": hale_wing,
    "typical-section-lpw": lee_price_wong_section,
    "typical-section-hp": hodges_pierce_section,
    "pazy": pazy_wing,
    "pazy-te-mass": lambda: pazy_wing(trailing_edge_mass=True),
    "tang-dowell": tang_dowell_wing,
}


def benchmark_wing(name: str):
    """The preset called ``name`` (a key of :data:`BENCHMARK_WINGS`)."""
    if not isinstance(name, str) or name not in BENCHMARK_WINGS:
        raise AerojaxInputError(
            f"wing = {name!r} is not allowed: it must be one of {', '.join(BENCHMARK_WINGS)}")
    return BENCHMARK_WINGS[name]()
