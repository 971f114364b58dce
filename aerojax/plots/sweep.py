"""Parameter-study figures (the paper's §3.4, Fig. 33) from :func:`aerojax.studies.sweep.sweep`.

:func:`sweep_figure` draws a 1-D sweep as a line (Fig. 33(b): U_F over x_α) and a 2-D
sweep as filled contours (Fig. 33(a): μ × a_h; Fig. 33(c): x_α × a_h). Points where
flutter was not found below u_max are hatched grey (never silently blank), points where
divergence comes first are marked with ×. :func:`sensitivity_figure` maps ∂U_F/∂p.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from aerojax.studies.sweep import SweepResult

_LABELS = {"mu": "μ", "a_h": "a_h", "x_alpha": "x_α (aft of EA)", "r_alpha": "r_α",
           "omega_flap": "ω_ζ [rad/s]", "omega_torsion": "ω_α [rad/s]"}


def _label(name: str) -> str:
    return _LABELS.get(name, name)


def _arrays(result: SweepResult):
    speed = np.asarray(result.speed, dtype=float)
    found = np.asarray(result.found)
    div_first = np.asarray(result.divergence_first)
    return speed, found, div_first


def sweep_figure(result: SweepResult, *, title: str | None = None,
                 path=None) -> Figure:
    """Flutter speed over a 1-D or 2-D sweep (Fig. 33 (a)–(c)); returns the Figure."""
    speed, found, div_first = _arrays(result)
    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    ax = fig.add_subplot()
    axes = [np.asarray(a) for a in result.axes]
    if len(axes) == 1:
        x = axes[0]
        ax.plot(x, np.where(found, speed, np.nan), "-o", ms=3, label="flutter speed U_F")
        if (~found).any():
            ax.plot(x[~found], np.zeros((~found).sum()), "x", color="grey",
                    label="no flutter below u_max")
        if div_first.any():
            ax.plot(x[div_first], np.asarray(result.divergence_speed)[div_first], "x",
                    color="darkorange", label="divergence first (U_D)")
        ax.set_xlabel(_label(result.names[0]))
        ax.set_ylabel("U_F [m/s]")
        ax.legend()
    elif len(axes) == 2:
        X, Y = np.meshgrid(axes[0], axes[1], indexing="ij")
        cs = ax.contourf(X, Y, np.where(found, speed, np.nan), levels=20, cmap="viridis")
        ax.contour(X, Y, np.where(found, speed, np.nan), levels=cs.levels[::4],
                   colors="k", linewidths=0.5)
        fig.colorbar(cs, ax=ax, label="U_F [m/s]")
        if (~found).any():
            ax.scatter(X[~found], Y[~found], s=8, color="grey", marker="s",
                       label="no flutter below u_max")
        if div_first.any():
            ax.scatter(X[div_first], Y[div_first], s=12, color="darkorange", marker="x",
                       label="divergence first")
        if (~found).any() or div_first.any():
            ax.legend(loc="upper right", fontsize="small")
        ax.set_xlabel(_label(result.names[0]))
        ax.set_ylabel(_label(result.names[1]))
    else:
        raise ValueError(f"sweep_figure draws 1-D or 2-D sweeps, not {len(axes)}-D")
    ax.set_title(title or "Flutter speed (Fig. 33)")
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def sensitivity_figure(result: SweepResult, *, path=None) -> Figure:
    """Maps of ∂U_F/∂p over a 2-D sweep, one panel per computed sensitivity."""
    names = list(result.sensitivities)
    if len(result.axes) != 2 or not names:
        raise ValueError("sensitivity_figure needs a 2-D sweep with sensitivities")
    fig = Figure(figsize=(4.2 * len(names), 3.8), layout="constrained")
    X, Y = np.meshgrid(*[np.asarray(a) for a in result.axes], indexing="ij")
    found = np.asarray(result.found)
    for i, n in enumerate(names):
        ax = fig.add_subplot(1, len(names), i + 1)
        d = np.where(found, np.asarray(result.sensitivities[n]), np.nan)
        cs = ax.contourf(X, Y, d, levels=20, cmap="RdBu_r")
        fig.colorbar(cs, ax=ax)
        ax.set_title(f"∂U_F/∂{_label(n)} [m/s per unit]")
        ax.set_xlabel(_label(result.names[0]))
        ax.set_ylabel(_label(result.names[1]))
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig
