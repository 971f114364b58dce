"""V-g / V-f figures with every branch named by the in-vacuo mode it starts from
(docs/theory.md §11.6): :func:`labelled_vg_figure` draws the
:class:`~aerojax.LabelledBranches` of :func:`aerojax.labelled_branches`, optionally over
published curves (:func:`aerojax.model.real_wings.pazy_published_vg`)."""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure

from aerojax.linear.mode_tracking import LabelledBranches
from aerojax.plots.linear import FLUTTER_STYLE, found_speed

#: Legend text of the published curves of :func:`aerojax.model.real_wings.pazy_published_vg`.
PUBLISHED_LABEL = "published (UM/NAST beam, 2-D strip)"


def _flutter_point(flutter) -> tuple[float, float] | None:
    """``(U_F [m/s], f_F [Hz])`` of a found FlutterResult or a ``(speed, frequency_hz)``
    pair; None when not found or not given."""
    if flutter is None:
        return None
    if isinstance(flutter, tuple | list):
        speed, hz = (float(v) for v in flutter)
        return (speed, hz) if math.isfinite(speed) and math.isfinite(hz) else None
    speed = found_speed(flutter)
    return None if speed is None else (speed, float(np.asarray(flutter.frequency_hz)))


def _styles(count: int):
    """One (colour, line style) per branch: tab10 colours, then dashed repeats."""
    styles = ("-", "--", "-.", ":")
    return [(f"C{i % 10}", styles[(i // 10) % len(styles)]) for i in range(count)]


def labelled_vg_figure(branches: LabelledBranches, *, reference: dict | None = None,
                       flutter=None, title: str | None = None,
                       max_frequency_hz: float | None = None,
                       reference_label: str = PUBLISHED_LABEL) -> Figure:
    """Two panels against speed U [m/s]: damping Re λ [1/s] and frequency Im λ/2π [Hz],
    one colour per branch with its label ("OOP2", "T1", …) in the legend.

    Args:
        branches: from :func:`aerojax.labelled_branches`.
        reference: ``{branch: (speed, damping, frequency_hz)}`` curves (e.g.
            :func:`~aerojax.model.real_wings.pazy_published_vg`), drawn as grey markers on
            thin lines under one legend entry, ``reference_label``; a branch key that is a
            string (e.g. "OOP2") is written at the curve's last point in the V-f panel.
        flutter: a :class:`~aerojax.FlutterResult` or a ``(speed, frequency_hz)`` pair to
            mark (dashed line, stars), when found.
        title: the figure title.
        max_frequency_hz: draw only the branches whose in-vacuo frequency is at most this
            [Hz] (default: all).
    Returns:
        A matplotlib Figure (no pyplot).
    """
    speeds = np.asarray(branches.speeds)
    values = np.asarray(branches.values)
    shown = [j for j, hz in enumerate(np.asarray(branches.vacuum_frequency_hz))
             if max_frequency_hz is None or hz <= max_frequency_hz]
    fig = Figure(figsize=(12.5, 5.0), layout="constrained")
    ax_g, ax_f = fig.subplots(1, 2, sharex=True)
    if reference:
        for n, (name, (u, damping, hz)) in enumerate(reference.items()):
            style = dict(color="0.55", lw=0.7, marker="o", ms=2.5, mfc="none", zorder=1,
                         label=reference_label if n == 0 else None)
            ax_g.plot(np.asarray(u), np.asarray(damping), **style)
            ax_f.plot(np.asarray(u), np.asarray(hz), **style)
            inside = np.flatnonzero((np.asarray(u) >= speeds.min())
                                    & (np.asarray(u) <= speeds.max()))
            if isinstance(name, str) and inside.size:  # its name at its last point shown
                ax_f.annotate(name, (float(np.asarray(u)[inside[-1]]),
                                     float(np.asarray(hz)[inside[-1]])),
                              xytext=(-4, 3), textcoords="offset points", fontsize=7,
                              color="0.4", ha="right")
    for (color, line), j in zip(_styles(len(shown)), shown):
        label = f"{branches.labels[j]} ({float(branches.vacuum_frequency_hz[j]):.4g} Hz)"
        ax_g.plot(speeds, values[:, j].real, color=color, ls=line, lw=1.5, zorder=2,
                  label=label)
        ax_f.plot(speeds, values[:, j].imag / (2 * np.pi), color=color, ls=line, lw=1.5,
                  zorder=2)
    ax_g.axhline(0.0, color="black", lw=0.8)
    point = _flutter_point(flutter)
    if point is not None:
        u_f, f_f = point
        text = f"flutter $U_F$ = {u_f:.4g} m/s, {f_f:.4g} Hz"
        for ax in (ax_g, ax_f):
            ax.axvline(u_f, **FLUTTER_STYLE, label=text if ax is ax_g else None)
        ax_g.plot([u_f], [0.0], "*", color="crimson", ms=12, zorder=3)
        ax_f.plot([u_f], [f_f], "*", color="crimson", ms=12, zorder=3)
    ax_g.set(xlabel="U [m/s]", ylabel=r"damping Re $\lambda$ [1/s]", title="(a) V-g")
    ax_f.set(xlabel="U [m/s]", ylabel=r"frequency Im $\lambda$ / 2$\pi$ [Hz]",
             title="(b) V-f")
    for ax in (ax_g, ax_f):
        ax.grid(True, alpha=0.3)
    if speeds.size > 1:
        ax_g.set_xlim(float(speeds.min()), float(speeds.max()))
    ax_g.legend(loc="best", fontsize=7, ncol=2 if len(shown) > 6 else 1)
    if title is not None:
        fig.suptitle(title)
    return fig
