"""Aeroelastic branches labelled by their in-vacuo modes and tracked by MAC
(docs/theory.md §11.6): the Pazy wing's V-g against aerojax's flutter and the published
UM/NAST curves, a frequency crossing that ordering by frequency gets wrong, every aero
model and structural model, bad input, the figure and ``aerojax vg``."""

import csv
import json

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import aerojax as aj
from aerojax.aero.unsteady import frequency_matrix, split_system
from aerojax.linear.mode_tracking import mac_matrix
from aerojax.model.real_wings import PAZY_VG_BRANCHES, pazy_published_vg, pazy_wing

PAZY_MODES = (8, 4, 1)
#: Theodorsen flutter of the Pazy wing on these modes (tests/test_spanwise.py, docs §11.4).
PAZY_FLUTTER = 83.23
#: Speeds of the Pazy V-g [m/s]: labels read at 1 mm/s, then every 2 m/s.
PAZY_SPEEDS = np.r_[1e-3, np.arange(2.0, 101.0, 2.0)]
#: aerojax.flutter of the Hodges–Pierce section [U* = U/(bω_θ)] (the slow test checks them).
SECTION_FLUTTER = {"quasi_steady": 0.9376, "wagner": 2.1704, "theodorsen": 2.1839}
SECTION_SPEEDS = np.linspace(0.05, 3.0, 60)


def pazy_labels():
    return ("OOP1", "OOP2", "T1", "OOP3", "T2", "OOP4", "OOP5", "T3", "OOP6", "T4", "OOP7",
            "OOP8")


@pytest.fixture(scope="module")
def pazy():
    return aj.labelled_branches(pazy_wing(), PAZY_SPEEDS, PAZY_MODES, aero="theodorsen")


@pytest.mark.slow  # moved out of the 5-minute default tier (~16 s there)
def test_pazy_branches_start_at_their_in_vacuo_modes(pazy):
    # columns by in-vacuo frequency (aerojax.vacuum_modes: tests/test_spanwise.py)
    assert pazy.labels == pazy_labels()
    np.testing.assert_allclose(pazy.vacuum_frequency_hz[:4], [4.1876, 28.334, 41.882, 81.920],
                               rtol=1e-4)
    assert float(jnp.min(pazy.start_mac)) >= 0.99  # measured: 0.9929 (T2/OOP4), others 0.9999+
    # in air at U → 0 the frequencies sit below the in-vacuo ones by the air's added mass
    # πρb² (no circulation at U = 0): measured −0.51 % OOP1, −0.70 % OOP2, −0.17 % T1
    shift = np.asarray(pazy.frequency_hz[0] / pazy.vacuum_frequency_hz) - 1
    assert np.all((shift < 0) & (shift > -0.01))
    assert np.asarray(pazy.damping[0]) == pytest.approx(0.0, abs=1e-3)
    assert pazy.values.shape == (PAZY_SPEEDS.size, 12)
    assert pazy.shapes.shape == (PAZY_SPEEDS.size, 12, 12)
    assert float(jnp.min(pazy.consecutive_mac())) > 0.95  # measured 0.973 (OOP2 near 80 m/s)
    g = np.asarray(pazy.g)
    np.testing.assert_allclose(g, 2 * np.asarray(pazy.damping) / np.abs(pazy.values.imag))


def test_without_air_the_branches_are_the_in_vacuo_modes():
    """ρ = 0: the roots are ±iω of the in-vacuo modes and the shapes their eigenvectors."""
    lb = aj.labelled_branches(pazy_wing(rho=0.0), [1e-3, 1.0], PAZY_MODES,
                              aero="quasi_steady")
    assert lb.labels == pazy_labels()
    # vacuum_frequency_hz: aerojax.vacuum_modes' frequency of each branch's mode
    np.testing.assert_allclose(lb.frequency_hz[0], lb.vacuum_frequency_hz, rtol=1e-6)
    np.testing.assert_allclose(lb.start_mac, 1.0, atol=1e-9)
    assert float(jnp.max(jnp.abs(lb.damping))) < 1e-6


@pytest.mark.slow  # moved out of the 5-minute default tier (~13 s there)
def test_the_oop2_branch_flutters_first_at_aerojax_flutter_speed(pazy):
    first = pazy.crossings()[0]
    assert first[0] == "OOP2"
    assert first[1] == pytest.approx(PAZY_FLUTTER, rel=0.01)  # measured 83.23 (grid, 2 m/s)
    assert first[2] == pytest.approx(18.08, rel=0.01)
    oop2 = np.asarray(pazy.frequency_hz[:, pazy.index("OOP2")])
    assert oop2[0] == pytest.approx(28.1, abs=0.1) and oop2[-1] < 14  # falls from 28 Hz


@pytest.mark.slow
def test_the_crossings_match_aerojax_flutter_directly(pazy):
    """The constants the fast tests use are aerojax.flutter's (measured)."""
    res = aj.flutter(pazy_wing(), PAZY_MODES, aero="theodorsen", method="grid")
    assert pazy.crossings()[0][1] == pytest.approx(float(res.speed), rel=0.01)
    assert pazy.crossings()[0][2] == pytest.approx(float(res.frequency_hz), rel=0.01)
    for aero, speed in SECTION_FLUTTER.items():
        assert float(aj.flutter(aj.hodges_pierce_section(), aero=aero).speed) == (
            pytest.approx(speed, rel=1e-3))


def test_shapes_are_null_vectors_of_the_frequency_matrix(pazy):
    """Theodorsen: each shape solves (p²M + pC(C(k)) + K(C(k)))φ = 0 at its root p."""
    layout = pazy_wing().layout(PAZY_MODES)

    def residual(wing, speed, p, phi):
        split = split_system(wing.prepared(layout), speed, layout)
        k = jnp.abs(p.imag) * split.semichord / speed
        z = frequency_matrix(split, -1j * p, aj.theodorsen(k))  # Z(ω = p/i)
        return jnp.linalg.norm(z @ phi) / jnp.linalg.norm(z)

    i = int(np.searchsorted(PAZY_SPEEDS, 60.0))
    residuals = jax.jit(jax.vmap(residual, in_axes=(None, None, 0, 1)))(
        pazy_wing(), PAZY_SPEEDS[i], pazy.values[i], pazy.shapes[i])
    assert float(jnp.max(residuals)) < 1e-8
    norms = jnp.einsum("ik,ij,jk->k", pazy.shapes[i].conj(), pazy.mass, pazy.shapes[i])
    np.testing.assert_allclose(norms, 1.0, atol=1e-12)


def test_pazy_frequencies_agree_with_the_published_v_g(pazy):
    """UM/NAST beam, 2-D strip (Riso & Cesnik 2023). Measured on 2..100 m/s: OOP2 within
    3.5 % up to flutter (5.9 % at 100 m/s, past it), T1 within 2.1 %; OOP1 within 1.4 % up
    to 40 m/s — beyond, the p-k root of this heavily damped branch leaves the published
    state-space one (docs/theory.md §11.6)."""
    published = pazy_published_vg()
    assert [PAZY_VG_BRANCHES[b] for b in sorted(published)] == [
        "real", "OOP1", "OOP2", "T1", "OOP3", "IP1"]
    speeds = np.asarray(pazy.speeds)
    for label, u_max, tolerance in (("OOP1", 40, 0.02), ("OOP2", 84, 0.04), ("T1", 100, 0.03),
                                    ("OOP3", 100, 0.03)):
        branch = {v: k for k, v in PAZY_VG_BRANCHES.items()}[label]
        u, _, hz = published[branch]
        keep = (u >= speeds[1]) & (u <= u_max)
        ours = np.interp(u[keep], speeds, np.asarray(pazy.frequency_hz[:, pazy.index(label)]))
        assert np.max(np.abs(ours / hz[keep] - 1)) < tolerance, label
    u, damping, _ = published[3]  # the published OOP2 branch flutters at 83.6 m/s
    assert np.interp(0.0, damping[80:86], u[80:86]) == pytest.approx(83.6, abs=0.1)


def test_published_curves_reader():
    published = pazy_published_vg(trailing_edge_mass=False)
    for u, damping, hz in published.values():
        assert u.shape == damping.shape == hz.shape == (121,)
        assert np.all(np.diff(u) > 0) and u[0] == 0.0 and u[-1] == 120.0
    assert published[2][2][0] == pytest.approx(4.1906, abs=1e-4)
    with pytest.raises(aj.AerojaxInputError, match="trailing-edge mass"):
        pazy_published_vg(trailing_edge_mass=True)
    with pytest.raises(aj.AerojaxInputError, match="trailing_edge_mass"):
        pazy_published_vg(trailing_edge_mass="no")


def _crossing_wing():
    """Goland's wing with 16× its torsional stiffness and the elastic axis at 40 % chord:
    T1 (55.4 Hz) starts above OOP2 (49.4 Hz) and falls through it towards divergence
    (737 m/s), the two at dampings 31 1/s apart when their frequencies cross (~460 m/s)."""
    return aj.Wing(span=6.096, chord=1.8288, a_h=-0.2, x_alpha=0.0, mass=35.71,
                   inertia=8.64, ei_flap=9.77e6, ei_lag=9.77e8, gj=16 * 0.987e6, rho=1.225)


def test_mac_tracking_follows_branches_through_a_frequency_crossing():
    speeds = np.linspace(1.0, 700.0, 140)
    lb = aj.labelled_branches(_crossing_wing(), speeds, (3, 2, 1), aero="quasi_steady")
    hz = np.asarray(lb.frequency_hz)
    oop2, t1 = lb.index("OOP2"), lb.index("T1")
    assert hz[0, t1] > hz[0, oop2] and hz[-1, t1] < hz[-1, oop2]  # they cross
    i = int(np.argmax(hz[:, t1] < hz[:, oop2]))
    assert 400 < speeds[i] < 500
    assert abs(lb.damping[i, t1] - lb.damping[i, oop2]) > 10  # a crossing, not a coalescence
    assert float(jnp.min(lb.consecutive_mac())) >= 0.9  # measured 0.99968
    # ordering by frequency instead swaps the two shapes at the crossing
    order = np.argsort(hz, axis=1)
    shapes = np.take_along_axis(np.asarray(lb.shapes), order[:, None, :], axis=2)
    sorted_mac = np.abs(np.einsum("sik,ij,sjk->sk", shapes[:-1].conj(), lb.mass,
                                  shapes[1:])) ** 2
    assert sorted_mac.min() < 0.9  # measured 0.59


@pytest.mark.parametrize("aero", ["quasi_steady", "wagner", "theodorsen"])
@pytest.mark.slow  # moved out of the 5-minute default tier (~11 s there)
def test_every_aero_model_on_a_typical_section(aero):
    section = aj.hodges_pierce_section()
    speeds = SECTION_SPEEDS
    lb = aj.labelled_branches(section, speeds, aero=aero)
    assert lb.labels == ("plunge", "pitch")
    assert float(jnp.min(lb.start_mac)) > 0.999
    assert float(jnp.min(lb.values.imag)) >= 0.0
    assert float(jnp.min(lb.consecutive_mac())) > 0.9
    if aero == "wagner":  # the structural roots of the 8-state matrix, lag roots left out
        a = aj.Wagner().state_matrix(section, speeds[10], section.layout())
        lam = np.linalg.eigvals(np.asarray(a))
        for root in np.asarray(lb.values[10]):
            assert np.min(np.abs(lam - root)) < 1e-9 * abs(root)
    crossings = [c for c in lb.crossings() if c[2] > 0]
    assert crossings[0][0] == "pitch"
    assert crossings[0][1] == pytest.approx(SECTION_FLUTTER[aero], rel=0.01)


def test_a_section_whose_modes_are_both_plunge_dominated_numbers_them():
    section = aj.typical_section(mu=20.0, a_h=0.0, x_alpha=-0.2, r_alpha=0.5,
                                 frequency_ratio=0.8)
    lb = aj.labelled_branches(section, [0.01, 0.5], aero="quasi_steady")
    assert lb.labels == ("plunge1", "plunge2")


@pytest.mark.parametrize("speeds, match", [
    ([], "non-empty 1-D"), ([[1.0, 2.0]], "non-empty 1-D"), ([1.0, -2.0], ">= 0"),
    ([0.0, 2.0, 1.0], "strictly increasing"), ([1.0, 1.0], "strictly increasing"),
    ([0.0, np.nan], "finite"), ("fast", "real number")])
def test_bad_speeds_are_refused(speeds, match):
    with pytest.raises(aj.AerojaxInputError, match=match):
        aj.labelled_branches(aj.hodges_pierce_section(), speeds)


def test_bad_model_and_label_are_refused():
    with pytest.raises(aj.AerojaxInputError, match="aero"):
        aj.labelled_branches(aj.hodges_pierce_section(), [0.1, 1.0], aero="vortex")
    with pytest.raises(aj.AerojaxInputError, match="wing"):
        aj.labelled_branches("pazy", [0.1, 1.0])
    lb = aj.labelled_branches(aj.hodges_pierce_section(), [0.1, 1.0], aero="quasi_steady")
    with pytest.raises(aj.AerojaxInputError, match="plunge, pitch"):
        lb.index("OOP1")


def test_mac_matrix_is_mass_weighted():
    mass = np.diag([1.0, 4.0])
    a = np.array([[1.0], [0.0]])
    b = np.array([[1.0, 0.0], [0.5, 1.0]])
    np.testing.assert_allclose(mac_matrix(a, b, mass), [[1 / 2, 0.0]])
    np.testing.assert_allclose(mac_matrix(b, b * 1j, mass).diagonal(), 1.0)
    assert mac_matrix(np.zeros((2, 1)), b, mass).tolist() == [[0.0, 0.0]]


def test_figure_draws_labels_reference_and_flutter(pazy):
    from matplotlib.figure import Figure

    from aerojax.plots import labelled_vg_figure
    from aerojax.plots.vg import PUBLISHED_LABEL

    reference = {PAZY_VG_BRANCHES[k]: v for k, v in pazy_published_vg().items()}
    fig = labelled_vg_figure(pazy, reference=reference, flutter=pazy.crossings()[0][1:],
                             title="Pazy", max_frequency_hz=130.0)
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert legend[0] == PUBLISHED_LABEL
    assert [t.split()[0] for t in legend[1:5]] == ["OOP1", "OOP2", "T1", "OOP3"]
    assert any(t.startswith("flutter") for t in legend) and len(legend) == 6
    assert "OOP2" in [t.get_text() for t in fig.axes[1].texts]


def test_vg_command_writes_csv_and_figure(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("AEROJAX_CACHE_DIR", "off")
    from aerojax.cli import main

    out = tmp_path / "vg"
    assert main(["vg", "--wing", "typical-section-hp", "--speeds", "0.05:3:60",
                 "--aero", "quasi_steady", "--out", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert [b["label"] for b in report["branches"]] == ["plunge", "pitch"]
    assert report["crossings"][0]["label"] == "pitch"
    assert report["crossings"][0]["speed_m_s"] == pytest.approx(0.9376, rel=0.01)
    assert not report["published_overlay"]
    rows = list(csv.DictReader(open(out / "vg.csv")))
    assert len(rows) == 120 and set(rows[0]) == {
        "speed_m_s", "branch", "damping_re_lambda_1_s", "frequency_hz", "g"}
    assert {r["branch"] for r in rows} == {"plunge", "pitch"}
    assert (out / "vg.png").stat().st_size > 10_000


@pytest.mark.parametrize("speeds, reason", [
    ("3:1:10", "START must be < STOP"), ("-1:3:10", "START must be >= 0"),
    ("0:3:1", "STOP must equal START"), ("0:3", "START:STOP:N"), ("1:3:1.5", "N must")])
def test_vg_command_refuses_bad_speeds(tmp_path, capsys, monkeypatch, speeds, reason):
    monkeypatch.setenv("AEROJAX_CACHE_DIR", "off")
    from aerojax.cli import main

    out = tmp_path / "vg"
    assert main(["vg", "--wing", "typical-section-hp", f"--speeds={speeds}",
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("aerojax: error: --speeds") and reason in err[0]
    assert not out.exists()
