"""Input validation of the wing model and mode counts: each bad value raises an
AerojaxInputError naming the parameter, its value and the allowed range."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import aerojax
from aerojax import AerojaxInputError, NondimensionalWing, Wing
from aerojax.model.assembly import check_modes
from aerojax.model.modes import MAX_MODES

DIM = dict(span=0.6299, chord=0.1018, a_h=-0.3, x_alpha=0.22, mass=0.43, inertia=3.5e-4,
           ei_flap=36.5, ei_lag=1609.0, gj=24.3, c_flap=1.4, c_lag=11.7, c_torsion=0.014,
           rho=1.1)
ND = dict(span=0.6299, chord=0.1018, a_h=-0.3, x_alpha=0.22, mu=48.0, r_alpha=0.558,
          omega_flap=81.7, omega_lag=542.2, omega_torsion=659.7, zeta_flap=0.02,
          zeta_lag=0.025, zeta_torsion=0.031, rho=1.1)

DIM_POSITIVE = ("span", "chord", "mass", "inertia", "ei_flap", "ei_lag", "gj")
DIM_NONNEGATIVE = ("c_flap", "c_lag", "c_torsion", "rho")
ND_POSITIVE = ("span", "chord", "mu", "r_alpha", "omega_flap", "omega_lag", "omega_torsion",
               "rho")
ND_NONNEGATIVE = ("zeta_flap", "zeta_lag", "zeta_torsion")


def _raises_naming(cls, base, field, value):
    with pytest.raises(AerojaxInputError) as info:
        cls(**{**base, field: value})
    message = str(info.value)
    assert field in message, message
    return message


def test_valid_wings_construct():
    Wing(**DIM)
    NondimensionalWing(**ND)
    Wing(**{**DIM, "rho": 0.0})  # vacuum is allowed for the dimensional wing


@pytest.mark.parametrize("field", DIM_POSITIVE)
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_wing_non_positive(field, value):
    message = _raises_naming(Wing, DIM, field, value)
    assert repr(value) in message and "> 0" in message


@pytest.mark.parametrize("field", DIM_NONNEGATIVE)
def test_wing_negative_damping_or_density(field):
    assert ">= 0" in _raises_naming(Wing, DIM, field, -0.5)


@pytest.mark.parametrize("field", ND_POSITIVE)
@pytest.mark.parametrize("value", [0.0, -2.0])
def test_nondimensional_non_positive(field, value):
    assert "> 0" in _raises_naming(NondimensionalWing, ND, field, value)


@pytest.mark.parametrize("field", ND_NONNEGATIVE)
def test_nondimensional_negative_damping_ratio(field):
    assert ">= 0" in _raises_naming(NondimensionalWing, ND, field, -0.01)


@pytest.mark.parametrize("cls, base", [(Wing, DIM), (NondimensionalWing, ND)])
@pytest.mark.parametrize("value", [1.0, -1.0, 1.5, -3.0])
def test_elastic_axis_outside_chord(cls, base, value):
    assert "(-1, 1)" in _raises_naming(cls, base, "a_h", value)


@pytest.mark.parametrize("cls, base", [(Wing, DIM), (NondimensionalWing, ND)])
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_values(cls, base, value):
    for field in base:
        assert "finite" in _raises_naming(cls, base, field, value)


@pytest.mark.parametrize("r_alpha, x_alpha", [(0.2, 0.22), (0.3, 0.3), (0.3, -0.3)])
def test_radius_of_gyration_below_cg_offset(r_alpha, x_alpha):
    with pytest.raises(AerojaxInputError, match="r_alpha.*x_alpha"):
        NondimensionalWing(**{**ND, "r_alpha": r_alpha, "x_alpha": x_alpha})


def test_dimensional_negative_inertia_about_cg():
    b = DIM["chord"] / 2
    at_cg = DIM["mass"] * (DIM["x_alpha"] * b) ** 2  # I_α = m(x_α b)²: zero about the CG
    for inertia in (at_cg, 0.5 * at_cg):
        with pytest.raises(AerojaxInputError, match="inertia.*centre of mass"):
            Wing(**{**DIM, "inertia": inertia})
    Wing(**{**DIM, "inertia": 1.01 * at_cg})


def test_replace_validates_again():
    with pytest.raises(AerojaxInputError, match="span"):
        aerojax.paper_wing(1).replace(span=-1.0)
    with pytest.raises(AerojaxInputError, match="mu"):
        aerojax.paper_wing_parameters(2).replace(mu=0.0)


@pytest.mark.parametrize("case", [0, 3, "1", None])
def test_unknown_paper_case(case):
    with pytest.raises(AerojaxInputError, match="case"):
        aerojax.paper_wing(case)


def test_as_wing_rejects_other_objects():
    with pytest.raises(AerojaxInputError, match="wing"):
        aerojax.as_wing({"span": 1.0})


@pytest.mark.parametrize("modes, field", [
    ((0, 2, 2), "flap"), ((4, -1, 2), "torsion"), ((4, 2, MAX_MODES + 1), "lag"),
    ((4.0, 2, 2), "flap"), ((4, 2.5, 2), "torsion"), (("4", 2, 2), "flap"),
    ((True, 2, 2), "flap"), ((4, 2, None), "lag"),
])
def test_bad_mode_counts(modes, field):
    assert MAX_MODES == 20
    with pytest.raises(AerojaxInputError, match=rf"modes\.{field} = .* 1\.\.{MAX_MODES}"):
        check_modes(modes)


@pytest.mark.parametrize("modes", [(4, 2), (4, 2, 2, 1), 4, None])
def test_mode_counts_need_three_integers(modes):
    with pytest.raises(AerojaxInputError, match="three integers"):
        check_modes(modes)
    with pytest.raises(AerojaxInputError, match="modes"):
        check_modes("422")  # three characters, not integers


@pytest.mark.parametrize("entry", [aerojax.flutter, aerojax.divergence])
def test_solvers_validate_modes_before_compiling(entry):
    wing = aerojax.paper_wing(1)
    for modes in ((0, 2, 2), (4, 2, 21), (4, -1, 2)):
        with pytest.raises(AerojaxInputError, match="modes"):
            entry(wing, modes)
    with pytest.raises(AerojaxInputError, match="modes"):
        aerojax.eigenvalues(wing, [10.0], (4, 2, 0))


def test_mode_count_limits_are_accepted():
    assert check_modes((1, 1, 1)) == (1, 1, 1)
    assert check_modes((MAX_MODES, MAX_MODES, MAX_MODES)) == (MAX_MODES,) * 3
    assert check_modes(np.array([4, 2, 2])) == (4, 2, 2)


# Property tests (hypothesis) ---------------------------------------------------------

negative = st.floats(max_value=-1e-300, allow_nan=False, allow_infinity=False)


@settings(max_examples=60, deadline=None)
@given(field=st.sampled_from(DIM_POSITIVE + DIM_NONNEGATIVE), value=negative)
def test_any_negative_dimensional_value_names_its_field(field, value):
    message = _raises_naming(Wing, DIM, field, value)
    assert f"{field} = {value!r}" in message


@settings(max_examples=60, deadline=None)
@given(field=st.sampled_from(ND_POSITIVE + ND_NONNEGATIVE), value=negative)
def test_any_negative_nondimensional_value_names_its_field(field, value):
    message = _raises_naming(NondimensionalWing, ND, field, value)
    assert f"{field} = {value!r}" in message


@settings(max_examples=40, deadline=None)
@given(a_h=st.floats(min_value=1.0, max_value=1e6) | st.floats(min_value=-1e6, max_value=-1.0))
def test_any_elastic_axis_outside_chord_is_refused(a_h):
    _raises_naming(NondimensionalWing, ND, "a_h", a_h)


@settings(max_examples=40, deadline=None)
@given(r_alpha=st.floats(min_value=0.05, max_value=2.0),
       x_alpha=st.floats(min_value=-0.95, max_value=0.95))
def test_inertia_about_cg_rule(r_alpha, x_alpha):
    """Accepted exactly when r_α² > x_α², in both descriptions (docs/theory.md §2.2)."""
    params = {**ND, "r_alpha": r_alpha, "x_alpha": x_alpha}
    if r_alpha**2 > x_alpha**2 * (1 + 1e-9):
        wing = NondimensionalWing(**params).to_wing()
        assert float(wing.r_alpha) == pytest.approx(r_alpha, rel=1e-12)
    elif r_alpha**2 < x_alpha**2 * (1 - 1e-9):
        with pytest.raises(AerojaxInputError, match="r_alpha"):
            NondimensionalWing(**params)
        b = ND["chord"] / 2
        with pytest.raises(AerojaxInputError, match="inertia"):
            Wing(**{**DIM, "x_alpha": x_alpha, "inertia": DIM["mass"] * (r_alpha * b) ** 2})


@settings(max_examples=40, deadline=None)
@given(n=st.integers(min_value=-1000, max_value=1000), slot=st.integers(0, 2))
def test_mode_counts_property(n, slot):
    modes = [4, 2, 2]
    modes[slot] = n
    if 1 <= n <= MAX_MODES:
        assert check_modes(modes)[slot] == n
    else:
        with pytest.raises(AerojaxInputError, match=f"modes.{('flap', 'torsion', 'lag')[slot]}"):
            check_modes(modes)
