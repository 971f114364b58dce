"""Named regression wings: each one a failure of aerojax's default flutter search found by an
independent tester or by the random campaign (``benchmarks/campaign.py``).

Every test compares ``aerojax.flutter`` with the numpy/scipy reference of
``tests/reference.py``, computed in the test on a fine grid. The ``truth`` numbers in the
comments are that reference at 50000 speeds (p-k: 5000), adjudicated by
``reference.adjudicate``, on (aerojax's lowest searched speed, 2 × reference speed]; each
test also checks the reference still reproduces them (to 1e-6), which guards the
reference itself.
"""

import math

import jax
import jax.numpy as jnp
import pytest
from reference import FOUND, NOT_FOUND, STATUS_NAMES, describe, reference_flutter

import aerojax

W = aerojax.NondimensionalWing


def check(wing, modes=(4, 2, 2), aero="quasi_steady", truth=None, n=20000):
    """aerojax's default search on ``wing`` against the reference: status, speed to 1e-8,
    frequency to 1e-7. ``truth = (status, speed)`` as stored (checked loosely)."""
    result = aerojax.flutter(wing, modes, aero=aero)
    ref = reference_flutter(wing, modes, aero, float(result.u_max), n=n)
    assert not ref.ambiguous, f"the reference is ambiguous here: {ref}"
    if truth is not None:
        assert ref.status == truth[0], f"reference changed: {ref}"
        if truth[0] == FOUND:
            assert abs(ref.speed / truth[1] - 1) < 1e-6, f"reference changed: {ref}"
    msg = describe(result, ref)
    assert int(result.status) == ref.status, (
        f"status {STATUS_NAMES[int(result.status)]}, want {ref.label}: {msg}")
    if ref.status == FOUND:
        assert math.isclose(float(result.speed), ref.speed, rel_tol=1e-8), msg
        assert math.isclose(float(result.frequency), ref.frequency, rel_tol=1e-7), msg


# --- reported by the independent tester ---------------------------------------------------

@pytest.mark.slow  # moved out of the 5-minute default tier (~11 s there)
def test_qs_flutter_at_low_speed_missed():
    # truth: flutter 8.06044510369 m/s at 238.031153690 rad/s (0.6 % of u_max; the
    # tester saw 623.0 m/s, a later crossing)
    wing = W(mu=60.501303, r_alpha=0.554469, a_h=0.311689, x_alpha=0.081208,
             omega_flap=26.102915, omega_lag=798.147827, omega_torsion=237.209457,
             zeta_flap=0.032842, zeta_lag=0.043681, zeta_torsion=0.00015, span=0.318823,
             chord=0.67697, rho=0.755133)
    check(wing, truth=(FOUND, 8.060445103693938))


def test_qs_flutter_reported_not_found():
    # truth: flutter 20.4167344968 m/s at 735.555735132 rad/s
    wing = W(mu=13.873018, r_alpha=0.357535, a_h=0.09293, x_alpha=0.017382,
             omega_flap=14.7167, omega_lag=1424.328408, omega_torsion=766.459734,
             zeta_flap=0.020979, zeta_lag=0.007595, zeta_torsion=0.003137, span=6.688933,
             chord=0.404152, rho=0.598068)
    check(wing, truth=(FOUND, 20.41673449681815))


@pytest.mark.slow  # moved out of the 5-minute default tier (~11 s there)
def test_theodorsen_pk_skips_first_crossing():
    # truth: matched point 65.9707453038 m/s at 167.447168175 rad/s (scaled residual
    # 2e-18); the tester saw 97.83 m/s
    wing = W(mu=58.3427, r_alpha=0.64721, a_h=0.64898, x_alpha=0.044535, omega_flap=23.628,
             omega_lag=197.71, omega_torsion=434.40, zeta_flap=0.02698, zeta_lag=0.03680,
             zeta_torsion=0.02154, span=0.38198, chord=0.092258, rho=1.00889,
             pitch_rate_moment=True)
    check(wing, aero="theodorsen", truth=(FOUND, 65.9707453037635), n=6000)


@pytest.mark.slow  # moved out of the 5-minute default tier (~19 s there)
def test_theodorsen_pk_misses_narrow_hump():
    # campaign theodorsen 4-2-2 seed 6, wing 24. truth: matched point 1020.18055848 m/s
    # at 443.996508775 rad/s (the margin stays positive up to ~1032 m/s, peak Re p
    # +0.07 1/s); aerojax gave 1090.61 m/s, the next crossing
    wing = W(mu=143.31993600431352, r_alpha=0.8632172052384556, a_h=0.2512073489742407,
             x_alpha=0.22211052418738048, omega_flap=69.55843330719202,
             omega_lag=112.87833188522679, omega_torsion=772.1093421019177,
             zeta_flap=0.025044784606919036, zeta_lag=0.03751672427803367,
             zeta_torsion=0.03520579665515312, span=0.6660814220286687,
             chord=0.3929789837832711, rho=1.1998137520603156)
    check(wing, aero="theodorsen", truth=(FOUND, 1020.180558483794), n=6000)


# --- found by benchmarks/campaign.py (quasi-steady, 4-2-2, seed 0) -------------------------

def test_qs_wide_hump_in_upper_range_reported_not_found():
    # wing 9. truth: 9948.76177599 m/s at 276.292978991 rad/s (0.65 u_max; the margin
    # stays positive over 9 % of the speed)
    wing = W(mu=149.4469301100015, r_alpha=0.25647046452473976, a_h=-0.18893537913842107,
             x_alpha=-0.22923296655092412, omega_flap=102.68946483099062,
             omega_lag=159.47337757382792, omega_torsion=685.6179458610602,
             zeta_flap=0.04719007134710454, zeta_lag=0.0, zeta_torsion=0.019038525415544474,
             span=2.3374278603681167, chord=1.8336701842424272, rho=1.030829425722194)
    check(wing, truth=(FOUND, 9948.761775985831))


def test_qs_not_converged_on_clean_crossing_nearly_undamped_torsion():
    # wing 18. truth: 943.595852872 m/s at 1137.24699909 rad/s
    wing = W(mu=19.30077248627366, r_alpha=0.863390547398972, a_h=-0.42098232304871935,
             x_alpha=0.1609562920539615, omega_flap=13.576220342387037,
             omega_lag=109.5202302381536, omega_torsion=1267.9334420836096,
             zeta_flap=0.039462377412633816, zeta_lag=0.011122669799568014,
             zeta_torsion=0.0006073263056806278, span=6.087081072682123,
             chord=0.5419670570785802, rho=0.8336064211302414)
    check(wing, truth=(FOUND, 943.5958528723593))


def test_qs_not_converged_on_clean_crossing_thin_air():
    # wing 47. truth: 2992.57973140 m/s at 901.699041573 rad/s
    wing = W(mu=35.593647765073506, r_alpha=0.6069019603998986, a_h=-0.2892284403396031,
             x_alpha=0.11092065332832346, omega_flap=14.558389705220781,
             omega_lag=986.1399320241333, omega_torsion=1376.1501338604053,
             zeta_flap=0.03763237598591832, zeta_lag=0.0, zeta_torsion=0.03329787034941054,
             span=1.1828030099168674, chord=1.178281991480839, rho=0.1002280019288122,
             pitch_rate_moment=True)
    check(wing, truth=(FOUND, 2992.5797314028828))


def test_qs_strong_crossing_reported_not_found_pitch_rate_moment():
    # wing 71. truth: 116.187063338 m/s at 377.078306858 rad/s (Re λ reaches +52 1/s)
    wing = W(mu=22.120137603397918, r_alpha=0.3744140867106138, a_h=0.27613637208348807,
             x_alpha=-0.2974058930515779, omega_flap=156.68535066560722,
             omega_lag=64.39678887529517, omega_torsion=511.9995958391008,
             zeta_flap=0.029730692533033665, zeta_lag=0.029610114589999476,
             zeta_torsion=0.026799597910834506, span=5.884015200357051,
             chord=0.10686856767610109, rho=1.2119398076959726, pitch_rate_moment=True)
    check(wing, truth=(FOUND, 116.18706333816921))


def test_qs_not_converged_on_stable_undamped_wing():
    # wing 215. truth: not_found (stable up to u_max; ζ_flap = ζ_torsion = 0)
    wing = W(mu=15.71462749155261, r_alpha=0.2866766565984227, a_h=-0.39557967812072287,
             x_alpha=-0.2538669412795843, omega_flap=200.5975835873375,
             omega_lag=211.26350234837932, omega_torsion=1326.11829651763, zeta_flap=0.0,
             zeta_lag=0.04375962024406093, zeta_torsion=0.0, span=0.32983589609379566,
             chord=0.17646760724841418, rho=0.7552547324584746)
    check(wing, truth=(NOT_FOUND, None))


def test_qs_not_converged_on_stable_wing_flap_above_torsion():
    # wing 261. truth: not_found (ω_flap > ω_torsion)
    wing = W(mu=9.954471162711824, r_alpha=0.2861525231966231, a_h=-0.39577123587464086,
             x_alpha=-0.24937986582608693, omega_flap=165.72198533364215,
             omega_lag=1578.8044070771743, omega_torsion=137.0786240573897,
             zeta_flap=0.005839872433835736, zeta_lag=0.024492788700221913,
             zeta_torsion=0.019977620900262588, span=16.901488357859527,
             chord=0.20352663422287126, rho=1.2387563036852307)
    check(wing, truth=(NOT_FOUND, None))


def wing_271():
    return W(mu=9.136686805263302, r_alpha=0.8596055633632876, a_h=-0.594128055899889,
             x_alpha=0.2557491285169728, omega_flap=13.835893922594636,
             omega_lag=230.12524278759653, omega_torsion=1549.5172647952745,
             zeta_flap=0.018344782871931066, zeta_lag=0.0, zeta_torsion=0.028687165288674144,
             span=11.448231448838246, chord=0.5508628753285596, rho=1.274276882284474)


def test_qs_flutter_with_elastic_axis_forward_reported_not_found():
    # wing 271. truth: 1522.84749178 m/s at 1312.14867029 rad/s (a_h = −0.59)
    check(wing_271(), truth=(FOUND, 1522.8474917771402))


def wing_307():
    return W(mu=166.04016993029364, r_alpha=0.595295427372924, a_h=-0.1427458130028697,
             x_alpha=0.14450282760718808, omega_flap=12.845435238016625,
             omega_lag=128.40660083298195, omega_torsion=1549.4110804776137, zeta_flap=0.0,
             zeta_lag=0.033342641247777326, zeta_torsion=0.021315386769177904,
             span=6.599682618413583, chord=0.1382002185547985, rho=0.9497594188030175)


def test_qs_flutter_at_fifth_of_u_max_reported_not_found():
    # wing 307. truth: 540.551161282 m/s at 1207.70321439 rad/s (0.20 u_max)
    check(wing_307(), truth=(FOUND, 540.5511612817814))


def wing_392():
    return W(mu=8.985510034117986, r_alpha=0.707675397499227, a_h=0.16568877305114693,
             x_alpha=0.3352519338893693, omega_flap=26.803435832781993,
             omega_lag=91.29139296900358, omega_torsion=724.7107490728943,
             zeta_flap=0.013326451206030605, zeta_lag=0.02411702581362792, zeta_torsion=0.0,
             span=15.388638114041541, chord=1.4352781109351054, rho=0.6047924026879758)


def test_qs_slow_low_speed_crossing_reported_not_found():
    # wing 392. truth: 8.80486873698 m/s at 2352.69258544 rad/s (0.3 % of u_max, an
    # undamped torsion mode whose margin grows slowly)
    check(wing_392(), truth=(FOUND, 8.804868736979927))


def test_qs_not_converged_on_stable_wing_close_flap_torsion_frequencies():
    # wing 395. truth: not_found
    wing = W(mu=23.957891464337827, r_alpha=0.36887620934923787, a_h=-0.3061680754639571,
             x_alpha=-0.1554244839290757, omega_flap=73.93448844996728,
             omega_lag=135.1954026174207, omega_torsion=138.07243148756595,
             zeta_flap=0.006273189750226666, zeta_lag=0.012007661727356372, zeta_torsion=0.0,
             span=2.44576820468772, chord=1.2027660473322304, rho=0.9963453717894417)
    check(wing, truth=(NOT_FOUND, None))


# --- found by benchmarks/campaign.py (quasi-steady, 3-3-1, seed 1; 5-3-3, seed 2) ---------

def wing_331_1():
    return W(mu=26.04748911607558, r_alpha=0.3822459064394973, a_h=-0.3327613233814107,
             x_alpha=0.3753282053670473, omega_flap=30.988780484821117,
             omega_lag=327.23953682511996, omega_torsion=1765.4183300313446,
             zeta_flap=0.048082859683189344, zeta_lag=0.02706134277737171,
             zeta_torsion=0.008032600438756343, span=2.6204945380286704,
             chord=0.07666438682210094, rho=0.8481877066450004)


def test_qs_331_high_frequency_crossing_reported_not_found():
    # wing 1. truth: 87.5911305834 m/s at 4923.67408542 rad/s (a higher torsion mode)
    check(wing_331_1(), (3, 3, 1), truth=(FOUND, 87.59113058341624))


def test_qs_331_not_converged_on_very_low_speed_crossing():
    # wing 12. truth: 0.292877276049 m/s at 5625.18257754 rad/s (undamped torsion: just
    # above the lowest searched speed, 0.0626 m/s)
    wing = W(mu=8.431384355083017, r_alpha=0.3946294628650771, a_h=0.08687222613959311,
             x_alpha=0.04899220409035854, omega_flap=160.65629490264908,
             omega_lag=492.0848408617594, omega_torsion=1175.9130076242084,
             zeta_flap=0.036618041866280225, zeta_lag=0.014380780109799785, zeta_torsion=0.0,
             span=17.111905598365063, chord=0.36652225586526654, rho=1.0286731570597736)
    check(wing, (3, 3, 1), truth=(FOUND, 0.2928772760489611))


def wing_331_15():
    return W(mu=33.68757734942894, r_alpha=0.3098578276979255, a_h=0.18445306908386183,
             x_alpha=0.25474541198541917, omega_flap=13.933417959123139,
             omega_lag=979.1319444569538, omega_torsion=912.79054496393,
             zeta_flap=0.04576541343076543, zeta_lag=0.03464311161676117, zeta_torsion=0.0,
             span=17.227042428433386, chord=0.5413203695675008, rho=1.2362879997920888)


def test_qs_331_not_converged_on_low_speed_crossing():
    # wing 15. truth: 7.57859211402 m/s at 6180.80734724 rad/s
    check(wing_331_15(), (3, 3, 1), truth=(FOUND, 7.578592114021054))


def test_qs_331_flutter_frequency_of_the_wrong_eigenvalue():
    # wing 65. truth: 47.5159626539 m/s at 4965.30615703 rad/s (aerojax gave the speed
    # but 4965.81 rad/s)
    wing = W(mu=10.418126610269178, r_alpha=0.27404242514392785, a_h=0.3760186103944314,
             x_alpha=-0.22483386356976587, omega_flap=99.84994796170149,
             omega_lag=427.1712827602132, omega_torsion=777.3416784497947,
             zeta_flap=0.0471945631501004, zeta_lag=0.024130204634797498, zeta_torsion=0.0,
             span=0.5356271548350588, chord=1.5544975816833717, rho=1.0473102436182409)
    check(wing, (3, 3, 1), truth=(FOUND, 47.5159626538704))


def test_qs_331_flutter_near_u_max_reported_not_found():
    # wing 81. truth: 2628.20078803 m/s at 506.992217175 rad/s (0.98 u_max)
    wing = W(mu=145.75538493150603, r_alpha=0.5133603354520718, a_h=-0.18108016647434144,
             x_alpha=-0.1805751407467112, omega_flap=205.842563830641,
             omega_lag=197.08385637574054, omega_torsion=566.7885118947313,
             zeta_flap=0.025858273945058775, zeta_lag=0.012781699111218715,
             zeta_torsion=0.03948161285607401, span=9.517330390767063,
             chord=0.39191456237093775, rho=0.22422288326327683)
    check(wing, (3, 3, 1), truth=(FOUND, 2628.2007880271026))


@pytest.mark.slow  # moved out of the 5-minute default tier (~9 s there)
def test_qs_533_crossing_reported_not_found_undamped_torsion():
    # wing 77. truth: 189.933181542 m/s at 1288.94283103 rad/s
    wing = W(mu=30.52367543642978, r_alpha=0.603356951427886, a_h=0.08726144825024018,
             x_alpha=0.48078460439378373, omega_flap=12.884007155841795,
             omega_lag=78.77404438351854, omega_torsion=899.0051329631243,
             zeta_flap=0.013761558685252485, zeta_lag=0.007266899427603335, zeta_torsion=0.0,
             span=13.483539295590793, chord=0.43992258567810405, rho=0.40470685988110033)
    check(wing, (5, 3, 3), truth=(FOUND, 189.93318154207282))


@pytest.mark.slow  # moved out of the 5-minute default tier (~8 s there)
def test_qs_533_low_frequency_crossing_reported_not_found_pitch_rate_moment():
    # wing 78. truth: 27.3195733003 m/s at 47.5848457876 rad/s
    wing = W(mu=7.288688047758546, r_alpha=0.26953818909979416, a_h=0.5136504488290303,
             x_alpha=-0.19065944579617028, omega_flap=25.514608532309914,
             omega_lag=414.62118627301214, omega_torsion=78.76978610754304,
             zeta_flap=0.0360958262060032, zeta_lag=0.032462147762742734,
             zeta_torsion=0.014202921586702194, span=18.437194620274127,
             chord=0.4500701629138875, rho=1.19599252430682, pitch_rate_moment=True)
    check(wing, (5, 3, 3), truth=(FOUND, 27.31957330028769))


# --- found by tests/test_campaign.py (hypothesis, default run) -----------------------------

def test_qs_lightest_wing_crossing_reported_not_found():
    # truth: 1445.46862810 m/s at 889.754201904 rad/s (μ = 5, ζ_torsion = 0)
    wing = W(mu=4.999999999999999, r_alpha=0.5, a_h=0.03898239313905816,
             x_alpha=-0.029048126210899028, omega_flap=12.566370614359172,
             omega_lag=493.2718985870566, omega_torsion=1342.9716770522077,
             zeta_flap=0.0005912764327032473, zeta_lag=8.660774060441404e-141,
             zeta_torsion=0.0, span=12.566370614359172, chord=1.9209618873116105,
             rho=0.31603210716190455, pitch_rate_moment=True)
    check(wing, truth=(FOUND, 1445.4686280955505))


#: A stack whose third wing the vmapped call reported not_converged while the single call
#: found the speed (with a frequency 1.2e-5 off). truth, per wing: not_found; 332.265245790
#: m/s at 95.1862445607 rad/s; 334.445894656 m/s at 1689.85998055 rad/s; not_found.
STACK = [
    W(mu=105.35057697220263, r_alpha=0.8398398489294622, a_h=-0.6968975014511515,
      x_alpha=-4.465294265809791e-87, omega_flap=22.21576429548667,
      omega_lag=311.9403441383363, omega_torsion=1115.7770411632146,
      zeta_flap=0.023180374229701657, zeta_lag=0.04663003161954389,
      zeta_torsion=0.004901044044725013, span=6.242919191342304, chord=0.6008113963890954,
      rho=0.6932268164083507),
    W(mu=50.31636925695849, r_alpha=0.6444093320205866, a_h=-0.00042921579250143616,
      x_alpha=-0.3, omega_flap=28.225624731059973, omega_lag=662.726504178826,
      omega_torsion=125.07534170664377, zeta_flap=9.951482223343037e-141,
      zeta_lag=0.040617135661994534, zeta_torsion=0.0005906375655929221, span=1.0,
      chord=1.0, rho=0.8340973458554858),
    W(mu=213.67505634552063, r_alpha=0.3619952132340979, a_h=0.6935172278509769,
      x_alpha=-0.2669956854211942, omega_flap=28.52150916393851,
      omega_lag=171.44316983052028, omega_torsion=386.0854456566103,
      zeta_flap=0.048588552431999325, zeta_lag=0.027781808862212806,
      zeta_torsion=1.1754943508222875e-38, span=0.5025338999233513,
      chord=0.9999999999999999, rho=0.7872454686973225),
    W(mu=7.365794210263046, r_alpha=0.3389496397968509, a_h=-0.4784834848121802,
      x_alpha=1.9016731630025388e-144, omega_flap=71.71119398118242,
      omega_lag=76.86328135607404, omega_torsion=1884.9555921538754, zeta_flap=0.05,
      zeta_lag=0.02265519826612263, zeta_torsion=1.1754943508222875e-38,
      span=2.756339247018366, chord=0.6333039966140739, rho=0.41035389009505985),
]
STACK_TRUTH = [(NOT_FOUND, None), (FOUND, 332.2652457902733), (FOUND, 334.4458946556299),
               (NOT_FOUND, None)]


def test_qs_flutter_frequency_off_undamped_torsion():
    check(STACK[2], truth=STACK_TRUTH[2])


def _check_batched(wings, modes, truths=None):
    """The vmapped call over ``wings`` against the reference, wing by wing (``truths``:
    the stored reference statuses, default all found)."""
    stack = jax.tree_util.tree_map(lambda *x: jnp.stack(x), *wings)
    batched = jax.vmap(lambda w: aerojax.flutter(w, modes))(stack)
    for j, wing in enumerate(wings):
        ref = reference_flutter(wing, modes, "quasi_steady", float(batched.u_max[j]),
                                n=20000)
        want = FOUND if truths is None else truths[j][0]
        assert not ref.ambiguous and ref.status == want, f"reference changed: {ref}"
        one = jax.tree_util.tree_map(lambda x, j=j: x[j], batched)
        msg = f"wing {j} of the stack: " + describe(one, ref)
        assert int(one.status) == ref.status, msg
        if ref.status == FOUND:
            assert math.isclose(float(one.speed), ref.speed, rel_tol=1e-8), msg
            assert math.isclose(float(one.frequency), ref.frequency, rel_tol=1e-7), msg


@pytest.mark.slow  # moved out of the 5-minute default tier (~10 s there)
def test_vmapped_flutter_not_converged_where_single_call_finds_it():
    _check_batched(STACK, (4, 2, 2), STACK_TRUTH)


@pytest.mark.slow  # moved out of the 5-minute default tier (~9 s there)
def test_vmapped_flutter_not_converged_on_campaign_wings():
    # campaign 4-2-2 seed 0 at 0e18903: the vmapped call (chunks of 32) reported
    # not_converged on wings 271, 307 and 392, which the single calls find
    _check_batched([wing_271(), wing_307(), wing_392()], (4, 2, 2))


@pytest.mark.slow  # moved out of the 5-minute default tier (~12 s there)
def test_vmapped_flutter_not_converged_on_campaign_wings_331():
    # campaign 3-3-1 seed 1 at 0e18903: likewise wings 1 and 15
    _check_batched([wing_331_1(), wing_331_15()], (3, 3, 1))
