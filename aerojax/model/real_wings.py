"""Real wings from their published station tables (docs/theory.md §11.3): the Technion
Pazy wing and the Tang–Dowell wing with its slender tip body, as
:class:`~aerojax.model.spanwise.SpanwiseWing` presets. The data ship with the package
(``aerojax/model/data/``, sources in its README).
"""

from __future__ import annotations

import csv
from functools import cache
from importlib import resources

import numpy as np

from aerojax.core.errors import AerojaxInputError
from aerojax.model.spanwise import PointMasses, SpanwiseWing

#: Pazy chord [m] and reference-axis position (44.07 % chord → a_h in semi-chords).
PAZY_CHORD = 0.0989
PAZY_A_H = 2 * 0.043589 / PAZY_CHORD - 1


@cache
def read_table(name: str) -> dict[str, np.ndarray]:
    """A numeric CSV of ``aerojax/model/data`` as ``{column: float array}`` (text columns
    are kept as string arrays)."""
    with resources.files("aerojax.model").joinpath("data", name).open() as f:
        rows = list(csv.DictReader(f))
    out = {}
    for key in rows[0]:
        values = [r[key] for r in rows]
        try:
            out[key] = np.array([float(v) for v in values])
        except ValueError:
            out[key] = np.array(values)
    return out


def pazy_wing(*, skin: bool = True, trailing_edge_mass: bool = False,
              rho: float = 1.225) -> SpanwiseWing:
    """The Technion Pazy wing's equivalent beam (Riso & Cesnik 2023): 15 elements of
    constant stiffness (GJ, EI_flap and EI_lag,eff = K44 − K14²/K11, the axial coupling
    condensed out), its mass lumped at the 16 nodes as concentrated masses (offsets and
    inertias as published), chord 0.0989 m, reference axis at 44 % chord. With
    ``trailing_edge_mass`` the 10 g mass of the "tip mass" cases, 0.066 m aft of and
    4.8 mm outboard of the tip node. ``skin=False``: the wing without its skin. Galerkin
    functions: the in-vacuo modes of one Hermite element per table element, exact for a
    beam whose inertia is all at its nodes.
    """
    for name, value in (("skin", skin), ("trailing_edge_mass", trailing_edge_mass)):
        if not isinstance(value, bool):
            raise AerojaxInputError(f"{name} = {value!r} is not allowed: it must be a bool")
    suffix = "skin1" if skin else "skin0"
    k = read_table(f"pazy_technion_stiffness_{suffix}.csv")
    inertia = read_table(f"pazy_technion_inertia_{suffix}.csv")
    stations = np.concatenate([k["y_a_m"][:1], k["y_b_m"]])
    columns = {
        "station": inertia["y_m"], "mass": inertia["mass_kg"],
        "chordwise": inertia["cgx_m"], "spanwise": inertia["cgy_m"],
        "vertical": inertia["cgz_m"], "pitch_inertia": inertia["Iyy_kgm2"],
        "flap_inertia": inertia["Ixx_kgm2"], "lag_inertia": inertia["Izz_kgm2"],
    }
    if trailing_edge_mass:
        te = read_table("pazy_concentrated_masses.csv")
        extra = {"station": stations[-1:], "mass": te["mass_kg"],
                 "chordwise": te["dx_from_tip_ref_node_m"],
                 "spanwise": te["dy_from_tip_ref_node_m"],
                 "vertical": te["dz_from_tip_ref_node_m"]}
        columns = {key: np.concatenate([value, extra.get(key, np.zeros(1))])
                   for key, value in columns.items()}
    n = stations.size - 1
    ei_lag = k["K44_ip_bending_EIlag_Nm2"] - k["K14_axial_ip_Nm"] ** 2 / k["K11_axial_N"]
    return SpanwiseWing(
        stations=stations, mass=np.zeros(n), inertia=np.zeros(n),
        ei_flap=k["K33_oop_bending_EIflap_Nm2"], ei_lag=ei_lag,
        gj=k["K22_torsion_GJ_Nm2"], chord=PAZY_CHORD, a_h=PAZY_A_H,
        masses=PointMasses(**columns), rho=rho, divisions=1,
        name="Pazy wing" + (" with TE mass" if trailing_edge_mass else "")
        + ("" if skin else " (no skin)"))


def pazy_strip_coefficients() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """UM/NAST's spanwise strip coefficients of the Pazy wing (Riso & Cesnik, IFASD 2022;
    ``aerojax/model/data/pazy_aero_coefficients_spanwise.csv``): ``(span position [m],
    normal-force curve slope, quarter-chord moment curve slope [1/rad])``, the tip loss
    included (the slope falls from 5.6 at the root to 1.8 at the tip)."""
    table = read_table("pazy_aero_coefficients_spanwise.csv")
    return (table["span_m"].copy(), table["normal_force_slope_per_rad"].copy(),
            table["quarter_chord_moment_slope_per_rad"].copy())


def pazy_section_stiffness(*, skin: bool = True) -> np.ndarray:
    """The Pazy wing's full 4×4 sectional stiffness per table element (axial, torsion,
    out-of-plane and in-plane bending with their couplings; ``pazy_technion_stiffness_*``)
    as the exact beam's 6×6 (:data:`aerojax.model.exact_beam.STRAIN_NAMES`; the shears
    zero, made rigid by :func:`~aerojax.model.exact_beam.exact_beam`), shape (15, 6, 6).

    Frames: the table's y runs root to tip, x aft and z up; the exact beam's b₁, b₂, b₃
    are span, aft and down, so its flap curvature (about b₂) is the table's out-of-plane
    one and its lag curvature (about b₃ = −z) the table's in-plane one with the opposite
    sign: the in-plane couplings K14, K24, K34 change sign."""
    if not isinstance(skin, bool):
        raise AerojaxInputError(f"skin = {skin!r} is not allowed: it must be a bool")
    k = read_table(f"pazy_technion_stiffness_{'skin1' if skin else 'skin0'}.csv")
    index = {1: 0, 2: 3, 3: 4, 4: 5}  # axial, torsion, out-of-plane, in-plane
    sign = {1: 1.0, 2: 1.0, 3: 1.0, 4: -1.0}
    names = {(1, 1): "K11_axial_N", (2, 2): "K22_torsion_GJ_Nm2",
             (3, 3): "K33_oop_bending_EIflap_Nm2", (4, 4): "K44_ip_bending_EIlag_Nm2",
             (1, 2): "K12_axial_torsion_Nm", (1, 3): "K13_axial_oop_Nm",
             (1, 4): "K14_axial_ip_Nm", (2, 3): "K23_torsion_oop_Nm2",
             (2, 4): "K24_torsion_ip_Nm2", (3, 4): "K34_oop_ip_Nm2"}
    out = np.zeros((k["element"].size, 6, 6))
    for (i, j), name in names.items():
        value = k[name] * sign[i] * sign[j]
        out[:, index[i], index[j]] = value
        out[:, index[j], index[i]] = value
    return out


#: The in-vacuo mode each branch of ``pazy_vg_beam_2D.csv`` starts from (its README):
#: branch 1 is the real root that becomes divergence.
PAZY_VG_BRANCHES = {1: "real", 2: "OOP1", 3: "OOP2", 4: "T1", 5: "OOP3", 6: "IP1"}


def pazy_published_vg(trailing_edge_mass: bool = False) -> dict[int, tuple[np.ndarray, ...]]:
    """The published V-g / V-f curves of the Pazy wing (Riso & Cesnik 2023: UM/NAST
    equivalent beam, 2-D strip aerodynamics, undeformed, ρ = 1.225 kg/m³), shipped as
    ``aerojax/model/data/pazy_vg_beam_2D.csv``.

    Returns ``{branch: (speed [m/s], damping Re λ [rad/s], frequency [Hz])}``, numpy
    arrays by increasing speed; :data:`PAZY_VG_BRANCHES` names each branch by the mode it
    starts from (1: the real root of divergence, 2–6: OOP1, OOP2, T1, OOP3, IP1).
    Only the wing without the trailing-edge mass was published.
    """
    if not isinstance(trailing_edge_mass, bool):
        raise AerojaxInputError(f"trailing_edge_mass = {trailing_edge_mass!r} is not "
                                "allowed: it must be a bool")
    table = read_table("pazy_vg_beam_2D.csv")
    rows = table["te_mass_flag"] == float(trailing_edge_mass)
    if not rows.any():
        raise AerojaxInputError(
            f"trailing_edge_mass = {trailing_edge_mass!r} is not allowed: the published "
            "V-g curves (pazy_vg_beam_2D.csv) are of the wing without the trailing-edge "
            "mass only")
    out = {}
    for branch in np.unique(table["branch"][rows]):
        pick = rows & (table["branch"] == branch)
        order = np.argsort(table["speed_m_s"][pick], kind="stable")
        out[int(branch)] = tuple(table[key][pick][order].copy() for key in
                                 ("speed_m_s", "damping_re_lambda_rad_s", "frequency_hz"))
    return out


def tang_dowell_wing(*, rho: float = 1.225) -> SpanwiseWing:
    """Tang & Dowell's (2001) wing with its slender tip body (AeroBeams' data,
    ``aerojax/model/data/tang_dowell_wing.md``): uniform, span 0.4508 m, chord 0.0508 m,
    elastic axis at mid-chord; the tip body (41.7 g) a concentrated mass at the tip with
    its pitch (1.0131e-4), flap-rotation (0.3783e-5) and lag-rotation (0.9753e-4 kg·m²)
    inertias. Left out: the centre-of-mass offset 0.01 c normal to the chord (its
    m·e₃² is 0.3 % of the torsional inertia 2.056e-5 kg·m) and the flap rotary inertia
    per length (1e-6 kg·m), outside the Euler–Bernoulli model.
    """
    span, m = 0.4508, 0.2351
    tip = PointMasses(station=[span], mass=[0.0417], pitch_inertia=[1.0131e-4],
                      flap_inertia=[0.3783e-5], lag_inertia=[0.9753e-4])
    return SpanwiseWing(
        stations=[0.0, span], mass=[m], inertia=[2.056e-5], ei_flap=[0.4186],
        ei_lag=[18.44], gj=[0.9539], chord=0.0508, a_h=0.0, masses=tip, rho=rho,
        name="Tang-Dowell wing", divisions=16)
