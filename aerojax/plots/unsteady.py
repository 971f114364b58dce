"""Figures comparing the aerodynamic models (docs/theory.md §5; notebook 05).

:func:`vg_comparison_figure` puts the V-g data of several aerodynamic models side by side:
one column per model, damping ``Re p`` [1/s] versus U on top and frequency
``Im p/2π`` [Hz] versus U below, the flutter speed of each model marked.
:func:`theodorsen_figure` draws C(k) = F + iG against R.T. Jones' approximation.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from aerojax.aero.models import as_aero
from aerojax.core.errors import AerojaxInputError
from aerojax.linear.stability import EigenBranches
from aerojax.plots.linear import FLUTTER_STYLE, found_speed


def _title(name) -> str:
    """The aerodynamic model's label (its name, or an object), else the key itself."""
    try:
        return as_aero(name).label
    except AerojaxInputError:
        return str(name)


def vg_comparison_figure(branches: dict[str, EigenBranches], *, flutter: dict | None = None,
                         title: str | None = None, speed_unit: str = "m/s") -> Figure:
    """V-g / V-f plots, one column per aerodynamic model.

    Args:
        branches: model name → :func:`aerojax.eigenvalues` result (``aero=`` that model).
        flutter: model name → :class:`~aerojax.FlutterResult` to mark (optional).
        title: figure title.
        speed_unit: axis label of the speed (``"m/s"``, or ``"U*"`` for a typical section).
    Only oscillatory roots (Im p > 0) are drawn; Wagner's real aerodynamic-lag roots and
    the mirror images of conjugate pairs are left out.
    """
    flutter = flutter or {}
    fig = Figure(figsize=(4.2 * len(branches), 6.4), layout="constrained")
    axes = fig.subplots(2, len(branches), sharex="col", squeeze=False)
    for col, (name, br) in enumerate(branches.items()):
        u = np.asarray(br.speeds)
        values = np.asarray(br.values)
        scale = np.max(np.abs(values.imag)) if values.size else 1.0
        keep = values.imag > 1e-6 * scale
        for j in range(values.shape[1]):
            if not keep[:, j].any():
                continue
            mask = np.where(keep[:, j], 1.0, np.nan)
            axes[0, col].plot(u, values[:, j].real * mask, lw=1.4)
            axes[1, col].plot(u, values[:, j].imag / (2 * np.pi) * mask, lw=1.4)
        axes[0, col].axhline(0.0, color="k", lw=0.6)
        u_f = found_speed(flutter.get(name))
        for ax in axes[:, col]:
            if u_f is not None:
                ax.axvline(u_f, **FLUTTER_STYLE, label=f"flutter {u_f:.4g} {speed_unit}")
            ax.grid(alpha=0.3)
        axes[0, col].set_title(_title(name))
        axes[0, col].set_ylabel("damping Re p [1/s]")
        axes[1, col].set_ylabel("frequency Im p / 2π [Hz]")
        axes[1, col].set_xlabel(f"speed U [{speed_unit}]")
        if u_f is not None:
            axes[0, col].legend(loc="lower left", fontsize=8)
    if title:
        fig.suptitle(title)
    return fig


def theodorsen_figure(k, exact, approximation, *, title: str | None = None) -> Figure:
    """Real and imaginary parts of C(k): exact (``exact``) and approximated values."""
    k = np.asarray(k)
    fig = Figure(figsize=(6.4, 4.0), layout="constrained")
    ax = fig.subplots()
    exact, approximation = np.asarray(exact), np.asarray(approximation)
    ax.plot(k, exact.real, "C0", label="F(k), exact")
    ax.plot(k, exact.imag, "C1", label="G(k), exact")
    ax.plot(k, approximation.real, "C0--", label="F(k), R.T. Jones")
    ax.plot(k, approximation.imag, "C1--", label="G(k), R.T. Jones")
    ax.set_xlabel("reduced frequency k = ωb/U")
    ax.set_ylabel("C(k) = F + iG")
    ax.grid(alpha=0.3)
    ax.legend()
    if title:
        ax.set_title(title)
    return fig
