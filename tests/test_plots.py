"""Figures (aerojax.plots): structure, marks and file output; cheap configurations."""

import math

import jax.numpy as jnp
import numpy as np
import pytest
from matplotlib.figure import Figure

import aerojax
from aerojax.linear.results import DivergenceResult, FlutterResult, Status
from aerojax.model.paper_data import TABLE2_DIVERGENCE, TABLE2_FLUTTER, TABLE2_MODES
from aerojax.plots.linear import distinct_branches, stability_figure, table2_figure

MODES = (4, 2, 2)


@pytest.fixture(scope="module")
def case1():
    wing = aerojax.paper_wing(1)
    branches = aerojax.eigenvalues(wing, jnp.linspace(0.0, 240.0, 121), MODES)
    return branches, aerojax.flutter(wing, MODES), aerojax.divergence(wing, MODES)


def _vertical_lines_at(ax):
    return [line.get_xdata()[0] for line in ax.get_lines()
            if len(line.get_xdata()) == 2 and line.get_xdata()[0] == line.get_xdata()[1]]


def test_stability_figure_panels_and_marks(case1, tmp_path):
    branches, fl, dv = case1
    fig = stability_figure(branches, flutter=fl, divergence=dv, title="case 1")
    assert isinstance(fig, Figure)
    ax_re, ax_im, ax_rl = fig.axes[:3]
    assert len(fig.axes) == 4  # + the colour bar of U
    assert "Re" in ax_re.get_ylabel() and "Hz" in ax_im.get_ylabel()
    assert "Re" in ax_rl.get_xlabel()
    for ax in (ax_re, ax_im):
        marks = _vertical_lines_at(ax)
        assert any(math.isclose(x, float(fl.speed)) for x in marks)
        assert any(math.isclose(x, float(dv.speed)) for x in marks)
        assert ax.get_xlim() == (0.0, 240.0)
    # the flutter star sits at Re λ = 0 and the flutter frequency in the root locus
    stars = [line for line in ax_rl.get_lines() if line.get_marker() == "*"]
    assert len(stars) == 1
    assert stars[0].get_xdata()[0] == 0.0
    assert stars[0].get_ydata()[0] == pytest.approx(float(fl.frequency_hz), rel=1e-12)
    assert fig.get_suptitle() == "case 1"
    path = tmp_path / "stability.png"
    fig.savefig(path, dpi=40)
    assert path.read_bytes()[:4] == b"\x89PNG"


def test_marks_only_when_found_and_in_range(case1):
    branches, fl, dv = case1
    fig = stability_figure(branches)
    assert _vertical_lines_at(fig.axes[0]) == []
    not_found = FlutterResult(speed=jnp.inf, frequency=jnp.nan, eigenvalue=jnp.nan + 0j,
                              eigenvector=jnp.full(6, jnp.nan + 0j),
                              status=jnp.int32(Status.NOT_FOUND), u_max=jnp.float64(50.0))
    fig = stability_figure(branches, flutter=not_found, divergence=dv)
    assert _vertical_lines_at(fig.axes[0]) == [pytest.approx(float(dv.speed))]
    short = aerojax.EigenBranches(branches.speeds[:40], branches.values[:40])  # U <= 78 m/s
    fig = stability_figure(short, flutter=fl, divergence=dv)
    assert _vertical_lines_at(fig.axes[0]) == []
    assert isinstance(dv, DivergenceResult)


def test_distinct_branches_drop_conjugates(case1):
    branches = case1[0]
    low = aerojax.EigenBranches(branches.speeds[:20], branches.values[:20])  # all complex
    kept = distinct_branches(low)
    assert len(kept) == MODES[0] + MODES[1]  # one of each conjugate pair
    values = np.asarray(low.values)
    for j in range(values.shape[1]):  # every branch is kept or the conjugate of a kept one
        assert any(np.allclose(values[:, j], values[:, k]) or
                   np.allclose(values[:, j], np.conj(values[:, k])) for k in kept)


def test_table2_figure():
    rows = [{"case": c, "modes": "-".join(map(str, m)), "flutter": TABLE2_FLUTTER[c][m],
             "divergence": TABLE2_DIVERGENCE[c][m], "paper_flutter": TABLE2_FLUTTER[c][m],
             "paper_divergence": TABLE2_DIVERGENCE[c][m]} for c in (1, 2) for m in TABLE2_MODES]
    fig = table2_figure(rows)
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    labels = [t.get_text() for t in fig.axes[0].get_xticklabels()]
    assert labels == ["2-1-1", "2-2-1", "3-2-2", "4-2-2", "4-3-2", "5-3-3"]


def test_plots_package_is_light():
    import subprocess
    import sys

    code = "import sys, aerojax.plots; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "False"
