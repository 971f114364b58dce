"""Random-wing campaign: aerojax's default flutter search against the independent numpy/scipy
reference of ``tests/reference.py``, for every aerodynamic model, three mode sets and the
typical section; and vmapped calls against single ones.

A disagreement is adjudicated on a fine grid before it fails a test (the coarse reference
may miss a narrow crossing that aerojax found); crossings the reference calls ambiguous
(tangential, at an end of the range) are skipped. The default run is deterministic and
small; ``-m slow`` runs the long campaign with random seeds.
"""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, assume, given, note, settings
from hypothesis import strategies as st
from reference import (
    SECTION_RANGES,
    WING_RANGES,
    _state_space_reference,
    _StateSpace,
    adjudicate,
    admissible,
    build,
    compare,
    constructor,
    describe,
    reference_flutter,
    theodorsen_c,
)

import aerojax

#: Reference grid speeds of the default run (disagreements are rerun on 50000).
N_REF = 2000


# --- the reference itself ----------------------------------------------------------------

def test_reference_reproduces_published_values():
    """Table 2 (paper, 4-2-2: 0.1 %), Lee–Price–Wong Wagner U* = 6.2851, Goland with
    Theodorsen 137.2 m/s at 70.7 rad/s (strip theory; 4-2-2 modes: 0.5 %, 1.5 %), and
    tabulated C(k)."""
    from aerojax.model import paper_data

    for case in (1, 2):
        ref = reference_flutter(aerojax.paper_wing_parameters(case), (4, 2, 2), n=N_REF)
        u_f = paper_data.table2(case, (4, 2, 2))[0]
        assert ref.status == 0 and abs(ref.speed / u_f - 1) < paper_data.PAPER_RTOL, ref
    ref = reference_flutter(aerojax.lee_price_wong_section(), aero="wagner", n=N_REF)
    assert ref.status == 0 and abs(ref.speed / 6.2851 - 1) < 1e-4, ref
    ref = reference_flutter(aerojax.goland_wing(), (4, 2, 2), "theodorsen", n=N_REF)
    assert ref.status == 0 and abs(ref.speed / 137.2 - 1) < 5e-3, ref
    assert abs(ref.frequency / 70.7 - 1) < 1.5e-2 and ref.residual < 1e-10, ref
    np.testing.assert_allclose(theodorsen_c(np.array([0.0, 0.1, 1.0])),
                               [1.0, 0.8319 - 0.1723j, 0.5394 - 0.1003j], atol=1e-4)


class _Synthetic:
    """A 2-state system with eigenvalues a(U) ± iω (stands in for a wing's state matrix)."""

    def __init__(self, a, omega=10.0):
        self.a, self.omega = a, omega

    def eigs(self, speeds):
        re = np.array([self.a(u) for u in np.atleast_1d(speeds)])
        return np.stack([re + 1j * self.omega, re - 1j * self.omega], axis=1)

    margins = _StateSpace.margins
    g = _StateSpace.g


@pytest.mark.parametrize("a, status, speed, ambiguous", [
    (lambda u: u - 3.0, 0, 3.0, ""),
    (lambda u: -((u - 3.0) ** 2), 1, math.inf, "touches zero"),
    (lambda u: (u - 3.0) ** 3, 0, 3.0, "tangential"),
    (lambda u: 1.0 - u, 2, math.inf, ""),
    (lambda u: u - 10.0 * (1 - 1e-9), 0, 10.0, "u_max"),
    (lambda u: -1.0 + 2.0 * ((u > 4.0) & (u < 4.1)), 0, 4.0, "discontinuous"),
    (lambda u: -1e-3 + 1e-2 * math.exp(-((u - 6.0) / 5e-4) ** 2), 0, 5.99924129, ""),
])
def test_reference_classifies_crossings(a, status, speed, ambiguous):
    """Status, speed and the ambiguity flags of the state-space search on synthetic
    margins: a clean crossing, touching zero, a triple root, unstable at the start, a
    crossing at u_max, a jump, a hump between two grid speeds (spacing 4e-3)."""
    ref = _state_space_reference(_Synthetic(a), 10.0, 1e-3, 3000)
    assert ref.status == status and (ambiguous in ref.ambiguous if ambiguous
                                     else not ref.ambiguous), ref
    if status == 0:
        assert abs(ref.speed / speed - 1) < 1e-6 and ref.frequency == 10.0, ref


def _field(lo, hi, log):
    if log:
        return st.floats(math.log(lo), math.log(hi)).map(math.exp)
    return st.floats(lo, hi)


def wing_params(kind="wing", pitch_rate_moment=None):
    """Parameter dicts of random physical wings (``kind='wing'``) or typical sections."""
    ranges = SECTION_RANGES if kind == "section" else WING_RANGES
    fields = {name: _field(*r) for name, r in ranges.items()}
    fields["kind"] = st.just(kind)
    fields["pitch_rate_moment"] = (st.booleans() if pitch_rate_moment is None
                                   else st.just(pitch_rate_moment))
    return st.fixed_dictionaries(fields).filter(admissible)


def _call(params, modes, aero):
    return (f"wing = {constructor(params)}\n"
            f"aerojax.flutter(wing, {tuple(modes)}, aero={aero!r})")


def check_against_reference(params, modes, aero, n_ref=N_REF):
    """Fail unless aerojax's default search agrees with the (adjudicated) reference."""
    note(_call(params, modes, aero))
    agrees_with_reference(params, modes, aero, n_ref)


def agrees_with_reference(params, modes, aero, n_ref=N_REF):
    """:func:`check_against_reference` outside a hypothesis test."""
    wing = build(params)
    result = aerojax.flutter(wing, modes, aero=aero)
    coarse = reference_flutter(wing, modes, aero, float(result.u_max), n=n_ref)
    if compare(result, coarse).ok:
        return
    verdict = adjudicate(wing, modes, aero, result, coarse=coarse, n=n_ref)
    assert verdict.outcome in ("reference_wrong", "ambiguous"), (
        f"{verdict.outcome} ({verdict.kind}): {describe(result, verdict.truth)}"
        f"{'; ' + verdict.detail if verdict.detail else ''}\n{_call(params, modes, aero)}")


def _settings(examples, slow=False):
    return settings(max_examples=examples, deadline=None, database=None,
                    derandomize=not slow, phases=[Phase.explicit, Phase.generate],
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


#: (aero, modes or "section", examples in the default run, in the slow run,
#: pitch_rate_moment of the default run: None = drawn; fixing it halves the compilations).
CASES = [
    ("quasi_steady", (4, 2, 2), 40, 800, None),
    ("quasi_steady", (3, 3, 1), 8, 200, True),
    ("quasi_steady", (5, 3, 3), 8, 200, False),
    ("quasi_steady", "section", 12, 300, None),
    ("wagner", (4, 2, 2), 10, 150, None),
    ("wagner", (3, 3, 1), 3, 60, False),
    ("wagner", (5, 3, 3), 0, 60, None),
    ("wagner", "section", 6, 120, None),
    ("theodorsen", (4, 2, 2), 4, 60, True),
    ("theodorsen", (3, 3, 1), 0, 20, None),
    ("theodorsen", (5, 3, 3), 0, 20, None),
    ("theodorsen", "section", 4, 60, False),
]


def _case_id(case):
    aero, modes = case[:2]
    return f"{aero}-{'-'.join(map(str, modes)) if modes != 'section' else 'section'}"


def _make(case, slow):
    aero, modes, quick, long, prm = case
    kind = "section" if modes == "section" else "wing"
    mode_set = (4, 2, 2) if modes == "section" else modes  # ignored by a section

    @_settings(long if slow else quick, slow)
    @given(params=wing_params(kind, None if slow else prm))
    def run(params):
        check_against_reference(params, mode_set, aero)

    return run


@pytest.mark.parametrize("case", [c for c in CASES if c[2]], ids=_case_id)
@pytest.mark.slow  # moved out of the 5-minute default tier (~77 s there)
def test_default_search_matches_reference(case):
    _make(case, slow=False)()


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES, ids=_case_id)
def test_default_search_matches_reference_campaign(case):
    _make(case, slow=True)()


# --- batched calls ------------------------------------------------------------------------

BATCH = 4


def _stack(wings):
    return jax.tree_util.tree_map(lambda *x: jnp.stack(x), *wings)


def _batched_call(batch, modes, aero):
    wings = ",\n    ".join(constructor(p) for p in batch)
    return (f"wings = [\n    {wings},\n]\n"
            "stack = jax.tree_util.tree_map(lambda *x: jnp.stack(x), *wings)\n"
            f"jax.vmap(lambda w: aerojax.flutter(w, {tuple(modes)}, aero={aero!r}))(stack)")


def check_batched_equals_single(batch, modes, aero):
    """Fail unless the vmapped call over ``batch`` equals the single calls."""
    note(_batched_call(batch, modes, aero))
    wings = [build(p) for p in batch]
    batched = jax.vmap(lambda w: aerojax.flutter(w, modes, aero=aero))(_stack(wings))
    for j, (params, wing) in enumerate(zip(batch, wings)):
        single = aerojax.flutter(wing, modes, aero=aero)
        got = dict(status=int(batched.status[j]), speed=float(batched.speed[j]),
                   frequency=float(batched.frequency[j]), u_max=float(batched.u_max[j]))
        want = dict(status=int(single.status), speed=float(single.speed),
                    frequency=float(single.frequency), u_max=float(single.u_max))
        msg = (f"batched {got} != single {want} for wing {j} of the stack\n"
               + _batched_call(batch, modes, aero))
        assert got["status"] == want["status"], msg
        for key, rtol in (("speed", 1e-10), ("frequency", 1e-9), ("u_max", 1e-14)):
            a, b = got[key], want[key]
            if (key == "speed" and got["status"] == 0 and abs(a / b - 1) > rtol
                    and flat_margin(wing, modes, aero, a, b)):
                continue  # both ends of a plateau of the margin: the crossing is rounding
            assert (np.isnan(a) and np.isnan(b)) or a == b or abs(a / b - 1) <= rtol, msg


#: Where the flutter margin max Re λ stays within this fraction of |λ| of zero between
#: two speeds, the crossing between them is fixed only to rounding (e.g. an undamped
#: torsion mode at low speed: Re λ ~ 1e-16·|λ| over 1e-4 of the speed).
FLAT = 1e-12


def flat_margin(wing, modes, aero, a, b, n=32):
    """Whether the margin is zero to rounding on all of [a, b] (a plateau, not two
    crossings): then two searches may stop anywhere on it."""
    speeds = jnp.linspace(min(a, b), max(a, b), n)
    lam = np.asarray(aerojax.eigenvalues(wing, speeds, modes, track=False, aero=aero).values)
    oscillatory = lam.imag > 1e-9 * np.abs(lam)
    scale = np.max(np.abs(lam), axis=1)
    margin = np.max(np.where(oscillatory, lam.real, -np.inf), axis=1)
    return bool(np.all(np.abs(margin) <= FLAT * scale))


#: Wings the random campaign found: a flutter hump (0 -> 2 oscillatory unstable roots at
#: 2914 m/s, 0 again by 5000 m/s) that both p-k marches of the reference miss (they answer
#: 8660 m/s); and one (shrunk by hypothesis) where the reference's refinement lost its
#: bracket's sign change when re-solving the p-k branches.
CAMPAIGN_FINDS = [
    (dict(mu=128.39889354082658, r_alpha=0.5422287956640246, a_h=-0.40832572208127005,
          x_alpha=0.44111564588455704, omega_flap=23.667241366226627,
          omega_lag=89.77885174870929, omega_torsion=711.7210073996556,
          zeta_flap=0.04383105139970104, zeta_lag=0.04175771756552408, zeta_torsion=0.0,
          span=11.015733748276832, chord=1.3498588075760032, rho=0.2627136130808733,
          pitch_rate_moment=True), (5, 3, 3)),
    (dict(mu=28.688687367684956, r_alpha=0.25, a_h=5.6862467400536574e-251,
          x_alpha=-4.2418909556089185e-173, omega_flap=30.414646851140116,
          omega_lag=517.111278082585, omega_torsion=916.2324391373348, zeta_flap=0.0,
          zeta_lag=0.002571840786516234, zeta_torsion=0.040810878526329974, span=1.0,
          chord=0.5267389956873209, rho=1.1, pitch_rate_moment=False), (4, 2, 2)),
]


@pytest.mark.slow  # ~1 min: fine p-k references
@pytest.mark.parametrize("index", range(len(CAMPAIGN_FINDS)))
def test_theodorsen_campaign_finds(index):
    """The random Theodorsen campaign's finds: aerojax's answer stands (adjudicated by the
    independent count where the marches miss a hump)."""
    params, modes = CAMPAIGN_FINDS[index]
    agrees_with_reference(dict(params, kind="wing"), modes, "theodorsen")


def test_flat_margin_tells_a_plateau_from_a_crossing():
    # the slow campaign's wing (batched 2.161583 vs single 2.161636 m/s, both certified,
    # reference 2.160948 'marginal at the start'): undamped torsion, Re λ ~ 1e-12 there
    wing = aerojax.NondimensionalWing(
        mu=57.82660259196149, r_alpha=0.8299049515559414, a_h=2.2758446363718608e-265,
        x_alpha=-3.161051784885244e-08, omega_flap=57.94328364889491,
        omega_lag=227.38340398044872, omega_torsion=1017.2633462011579,
        zeta_flap=0.018675568798470193, zeta_lag=0.018006812599809678,
        zeta_torsion=1.5431277857928636e-298, span=1.0, chord=1.0, rho=1.1887451494907435)
    assert flat_margin(wing, (4, 2, 2), "quasi_steady", 2.1615829494903114, 2.161635555142229)
    # case 1 across its flutter speed (102.3 m/s): a real crossing, not a plateau
    case1 = aerojax.paper_wing(1)
    assert not flat_margin(case1, (4, 2, 2), "quasi_steady", 102.0, 102.6)


def batches(kind, prm):
    one = wing_params(kind, prm)
    return st.lists(one, min_size=BATCH, max_size=BATCH)


#: (aero, modes or "section", examples default / slow, pitch_rate_moment default).
VMAP_CASES = [
    ("quasi_steady", (4, 2, 2), 2, 40, False),
    ("quasi_steady", "section", 2, 20, True),
    ("wagner", (4, 2, 2), 2, 20, True),
    ("theodorsen", "section", 1, 10, False),
]


def _make_batched(case, slow):
    aero, modes, quick, long, prm = case
    kind = "section" if modes == "section" else "wing"
    mode_set = (4, 2, 2) if modes == "section" else modes

    @_settings(long if slow else quick, slow)
    @given(prm=st.booleans() if slow else st.just(prm), data=st.data())
    def run(prm, data):
        batch = data.draw(batches(kind, prm))
        assume(len(batch) == BATCH)
        check_batched_equals_single(batch, mode_set, aero)

    return run


@pytest.mark.parametrize("case", VMAP_CASES, ids=_case_id)
@pytest.mark.slow  # moved out of the 5-minute default tier (~33 s there)
def test_vmapped_flutter_equals_single_calls(case):
    _make_batched(case, slow=False)()


@pytest.mark.slow
@pytest.mark.parametrize("case", VMAP_CASES, ids=_case_id)
def test_vmapped_flutter_equals_single_calls_campaign(case):
    _make_batched(case, slow=True)()
