"""The deformed-wing comparisons of docs/theory.md §13.5 against the published data shipped
in aerojax/model/data/ (README there): the Tang–Dowell frequencies about the trim, the Pazy
flutter onset vs root angle and the Patil HALE wing's sag under its weight. Each band is
stated with the figure it guards; the known deviations of the second-order model (§13.2)
are asserted as such, so that a change in either direction shows.

The Pazy test is slow (a vmap of four deformed-wing Wagner flutter searches, about a
minute): ``pytest -m slow tests/test_deformed_validation.py``; the other two take about
10 s and 5 s and run by default.
"""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import aerojax as aj
from aerojax import EquilibriumStatus, StaticLoads, Status
from aerojax.model.real_wings import read_table
from aerojax.studies.validation import DEFORMED_MODES, TANG_DOWELL_GRAVITY

CONVERGED = int(EquilibriumStatus.CONVERGED)


@pytest.mark.slow  # moved out of the 5-minute default tier (~16 s there)
def test_tang_dowell_frequencies_about_the_trim_against_arena_lacarbonara():
    """Tang–Dowell wing at root angle 1° with gravity (8-4-4, quasi-steady), the frequencies
    of ``eigenvalues(..., loads=)`` at every speed of tang_dowell_frequencies_vs_airspeed.csv
    (Arena & Lacarbonara 2013, 1–40 m/s; docs/theory.md §13.5):

    - the equilibrium exists (converged) at every tabulated speed, so no row is skipped;
    - chordwise bending (IP1) within 5 % of theirs at every speed (aerojax: −3.5 % at
      1–10 m/s, −0.4 % at 40 m/s; 13.88 → 15.00 → 14.18 Hz against 14.38 → 15.17 → 14.24);
    - torsion (T1) within 6 % (aerojax −4.5 % at 1 m/s to −2.6 % at 25 m/s);
    - flap bending (OOP1) within 10 % up to 34 m/s (aerojax +4 % to +8.7 %);
    - the known deviation above it: their flap frequency drops towards zero (1.44 Hz at
      37 m/s, 0.080 Hz at 40 m/s), ours does not: more than 1.2 × theirs at 37 m/s and
      more than 10 × at 40 m/s, where ours is 1.356 Hz (theory.md: 1.36; within 5 %).
      Theirs is a geometrically exact model near its static limit; the second-order
      model's softening of the flap mode is slower (§13.2).
    """
    wing = aj.tang_dowell_wing()
    ref = read_table("tang_dowell_frequencies_vs_airspeed.csv")
    speeds = np.asarray(ref["airspeed_m_s"])
    loads = StaticLoads(root_angle=math.radians(1.0), gravity=TANG_DOWELL_GRAVITY)

    trim = aj.equilibrium(wing, speeds, DEFORMED_MODES, loads)
    assert (np.asarray(trim.status) == CONVERGED).all()

    branches = aj.eigenvalues(wing, speeds, DEFORMED_MODES, loads=loads)
    hz = np.asarray(branches.frequency_hz)
    hz = np.sort(np.where(np.asarray(branches.values).imag > 0, hz, np.inf), axis=1)
    # the lowest four are, by their in-vacuo labels, OOP1 2.28, IP1 15.00, OOP2 17.89 and
    # T1 22.66 Hz (aerojax.vacuum_modes(wing, DEFORMED_MODES).labels()); they keep that
    # order from 1 to 40 m/s (OOP2 16.4–17.8 Hz stays between IP1 and T1)
    flap, chord, _, torsion = hz[:, :4].T

    np.testing.assert_allclose(chord, ref["chordwise_bending_hz"], rtol=0.05)
    np.testing.assert_allclose(torsion, ref["torsion_hz"], rtol=0.06)

    agree = speeds <= 34.0
    np.testing.assert_allclose(flap[agree], ref["flapwise_bending_hz"][agree], rtol=0.10)
    at_37, at_40 = (int(np.flatnonzero(speeds == u)[0]) for u in (37.0, 40.0))
    assert flap[at_37] > 1.2 * ref["flapwise_bending_hz"][at_37]
    assert flap[at_40] > 10 * ref["flapwise_bending_hz"][at_40]
    assert flap[at_40] == pytest.approx(1.36, rel=0.05)


@pytest.mark.slow
def test_pazy_flutter_onset_vs_root_angle_against_um_nast():
    """Pazy wing (skin, no trailing-edge mass), 8-4-2 modes, Wagner, no gravity: the flutter
    onset of the deformed wing at root angles 0°, 0.5°, 1° and 1.5° (one vmap, one
    compilation) against UM/NAST's (Riso & Cesnik, J. Aircraft 2023: source "JA2023" of
    pazy_flutter_onset_vs_aoa.csv; docs/theory.md §13.5):

    - 0°: within 3 % of UM/NAST's 72.40 m/s (aerojax 70.94, −2.0 %);
    - the onset falls monotonically with the root angle;
    - the known deviation: aerojax falls much faster, below UM/NAST at 0.5° and 1°
      (44.28 and 35.96 m/s against 67.66 and 61.73). The figures of theory.md are held to
      3 % so that the documented table stays true;
    - 1.5°: ``not_converged`` and no finite speed (UM/NAST: 57.17 m/s), never ``found``:
      the equilibrium is lost first — continued in speed it converges at 30 m/s and does
      not exist at 35 and 40 m/s (the quadratic truncation's flap-curvature coupling on a
      wing with a large EI_lag/EI_flap, §13.2).
    """
    pazy = aj.pazy_wing()
    modes = (8, 4, 2)
    table = read_table("pazy_flutter_onset_vs_aoa.csv")
    onset = ((table["source"] == "JA2023 (same values in SciTech2022)")
             & (table["quantity"] == "onset"))
    um_nast = dict(zip(table["root_aoa_deg"][onset], table["speed_m_s"][onset]))

    degrees = np.array([0.0, 0.5, 1.0, 1.5])
    result = jax.vmap(lambda a: aj.flutter(pazy, modes, aero="wagner", u_max=120.0, n_grid=96,
                                           loads=StaticLoads(root_angle=a)))(
        jnp.radians(degrees))
    speed, status = np.asarray(result.speed), np.asarray(result.status)

    assert (status[:3] == int(Status.FOUND)).all()
    assert speed[0] == pytest.approx(um_nast[0.0], rel=0.03)
    assert speed[0] > speed[1] > speed[2]
    assert speed[1] < um_nast[0.5]
    assert speed[2] < um_nast[1.0]
    np.testing.assert_allclose(speed[:3], [70.94, 44.28, 35.96], rtol=0.03)

    assert status[3] == int(Status.NOT_CONVERGED)
    assert not np.isfinite(speed[3])
    lost = aj.equilibrium(pazy, np.linspace(0.0, 40.0, 9), modes,
                          StaticLoads(root_angle=math.radians(1.5)))
    lost_status = np.asarray(lost.status)
    assert (lost_status[:7] == CONVERGED).all()  # 0 to 30 m/s
    assert (lost_status[7:] != CONVERGED).all()  # 35 and 40 m/s


@pytest.mark.slow  # moved out of the 5-minute default tier (~9 s there)
def test_hale_sag_under_gravity_and_the_second_order_limit():
    """Patil–Hodges–Cesnik HALE wing at rest (U = 0, root angle 0, 8-4-4), under its weight
    (docs/theory.md §13.2, §13.5):

    - full gravity 9.807 m/s²: the tip sag, 3.01 m (= m g L⁴ / 8 EI_flap: a linear-in-bending
      beam), within 15 % of AeroBeams' geometrically exact 2.65 m (the lowest-speed row,
      U = 0 at 0°, of hale_static_tip_disp_vs_speed.csv; aerojax +13.7 %: at 19 % of the
      span the exact beam's foreshortening lowers the sag). That state solves R(q) = 0
      (residual ≤ 1e-10) but is not stable: ``no_equilibrium``;
    - the documented limit of the second-order model: a stable (converged) equilibrium at
      g/4 (0.753 m of sag, within 1 %), ``no_equilibrium`` at g/2 (the lateral–torsional
      loss of definiteness of the tangent stiffness under flap curvature, §13.2).
    """
    hale = aj.hale_wing()
    table = read_table("hale_static_tip_disp_vs_speed.csv")
    rows = np.flatnonzero(table["root_aoa_deg"] == 0.0)
    lowest = rows[np.argmin(table["airspeed_m_s"][rows])]
    assert table["airspeed_m_s"][lowest] == 0.0
    aerobeams_sag = -float(table["tip_displacement_m"][lowest])  # up positive in the file

    g = 9.807
    e = jax.vmap(lambda gravity: aj.equilibrium(hale, 0.0, DEFORMED_MODES,
                                                StaticLoads(gravity=gravity)))(
        jnp.array([g / 4, g / 2, g]))
    sag, status = -np.asarray(e.tip_deflection), np.asarray(e.status)

    assert sag[2] == pytest.approx(aerobeams_sag, rel=0.15)
    assert sag[2] == pytest.approx(3.01, rel=0.01)
    assert float(e.residual[2]) <= 1e-10
    assert status[2] == int(EquilibriumStatus.NO_EQUILIBRIUM)

    assert status[0] == CONVERGED
    assert sag[0] == pytest.approx(0.753, rel=0.01)
    assert status[1] == int(EquilibriumStatus.NO_EQUILIBRIUM)
