"""aerojax.plots.branch: the LCO branch figure from a hand-made LCOBranch (no solve)."""

import types

import numpy as np
from matplotlib.figure import Figure

import aerojax
from aerojax.plots.branch import _segments, branch_figure
from aerojax.studies.lco_branch import LCOBranch


def fake_branch():
    """Hopf at 1 U_F (unstable, bending back), fold at 0.998, stable up to a fold at
    1.16, then unstable again."""
    ratio = np.array([1.0, 0.999, 0.998, 1.02, 1.1, 1.16, 1.15, 1.12])
    u_f = 100.0
    twist = np.radians([0.0, 1.0, 4.0, 5.0, 4.0, 3.8, 5.5, 7.0])
    amp = np.stack([1e-3 * np.array([0, 1, 3, 4.8, 4.9, 7, 10, 14]), twist,
                    np.zeros(8)], axis=1)
    stable = np.array([False, False, True, True, True, True, False, False])
    n = len(ratio)
    return LCOBranch(
        speed=ratio * u_f, speed_ratio=ratio, tip_amplitude=amp, tip_mean=np.zeros((n, 3)),
        frequency_hz=np.full(n, 80.0), max_multiplier=np.where(stable, 0.9, 1.2),
        stable=stable, status=np.zeros(n, dtype=int), closure=np.zeros(n),
        events=("hopf", None, "fold", None, None, "fold", None, None), orbits=(None,) * n,
        hopf_speed=u_f, hopf_frequency_hz=80.0, criticality="subcritical", stop="test")


def fake_marching():
    s = aerojax.LCOStatus
    ratios = np.array([0.99, 1.05, 1.1, 1.18, 1.2])
    amp = np.array([[0.0, 0.0, 0.0], [4.8e-3, np.radians(4.5), 0], [4.9e-3, np.radians(4), 0],
                    [np.nan] * 3, [np.nan] * 3])
    status = np.array([s.DECAYED, s.LCO, s.LCO, s.RUNAWAY, s.RUNAWAY])
    return ratios, types.SimpleNamespace(tip_amplitude=amp, status=status)


def test_segments_share_their_boundary_points():
    assert _segments([False, False, True, True, False]) == [
        (0, 2, False), (2, 3, True), (3, 4, False)]
    assert _segments([True, True]) == [(0, 1, True)]


def test_branch_figure_solid_dashed_folds_and_runaways(tmp_path):
    branch = fake_branch()
    fig = branch_figure(branch, fake_marching(), title="t")
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    twist_ax, flap_ax = fig.axes
    branch_lines = [ln for ln in twist_ax.lines if ln.get_color() == "tab:blue"]
    styles = [ln.get_linestyle() for ln in branch_lines]
    assert styles == ["--", "-", "--"]  # unstable, stable, unstable
    np.testing.assert_allclose(branch_lines[1].get_xdata(), branch.speed_ratio[2:6])
    np.testing.assert_allclose(branch_lines[1].get_ydata(),
                               np.degrees(branch.tip_amplitude[2:6, 1]))
    np.testing.assert_allclose(
        [ln for ln in flap_ax.lines if ln.get_color() == "tab:blue"][1].get_ydata(),
        1e3 * branch.tip_amplitude[2:6, 0])
    folds = [ln for ln in twist_ax.lines if ln.get_marker() == "D" and len(ln.get_xdata())]
    np.testing.assert_allclose(sorted(float(ln.get_xdata()[0]) for ln in folds),
                               [0.998, 1.16])
    texts = [t.get_text() for t in twist_ax.texts]
    assert "fold 0.9980 U_F" in texts and "fold 1.1600 U_F" in texts
    assert "Hopf 1.0000 U_F" in texts and "runs away" in texts
    # runaways sit on the top edge (axes coordinates), never at zero amplitude
    runaway = [c for c in twist_ax.collections
               if c.get_label() == "time marching: runs away (unbounded)"][0]
    offsets = runaway.get_offsets()
    np.testing.assert_allclose(offsets[:, 0], [1.18, 1.2])
    np.testing.assert_allclose(offsets[:, 1], 0.97)
    decayed = [c for c in twist_ax.collections if c.get_label() == "time marching: decayed"][0]
    np.testing.assert_allclose(decayed.get_offsets()[:, 1], 0.0)
    labels = twist_ax.get_legend_handles_labels()[1]
    assert {"stable LCO", "unstable LCO", "Hopf (flutter)", "time marching: LCO"} <= set(labels)
    fig.savefig(tmp_path / "b.png", dpi=40)


def test_hopf_point_drawn_as_its_neighbours():
    # a supercritical branch: the neutral Hopf orbit (stable False) starts the solid line
    b = fake_branch()
    stable = np.array([False, True, True, True, True, True, False, False])
    fig = branch_figure(type(b)(**{**b.__dict__, "stable": stable}))
    lines = [ln for ln in fig.axes[0].lines if ln.get_color() == "tab:blue"]
    assert [ln.get_linestyle() for ln in lines] == ["-", "--"]
    assert lines[0].get_xdata()[0] == 1.0


def test_branch_figure_without_marching_and_with_lag():
    fig = branch_figure(fake_branch())
    assert not any("time marching" in t for t in fig.axes[0].get_legend_handles_labels()[1])
    fig = branch_figure(fake_branch(), fake_marching(), lag=True)
    assert len(fig.axes) == 3 and fig.axes[2].get_ylabel() == "tip lag amplitude [mm]"
