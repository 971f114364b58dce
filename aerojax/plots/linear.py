"""Linear-stability figures (the paper's Figs. 3–5 for case 1, 6–8 for case 2).

:func:`stability_figure` draws the eigenvalue branches of :func:`aerojax.eigenvalues`:
damping Re λ versus U (Figs. 3/6), frequency |Im λ|/2π versus U (Figs. 5/8) and the root
locus |Im λ|/2π versus Re λ coloured by U (Figs. 4/7), with the flutter and divergence
points marked. :func:`table2_figure` shows the convergence of Table 2 in mode counts.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure

from aerojax.linear.flutter import DivergenceResult, FlutterResult, Status
from aerojax.linear.stability import EigenBranches

FLUTTER_STYLE = dict(color="crimson", linestyle="--", linewidth=1.2)
_DIVERGENCE_STYLE = dict(color="darkorange", linestyle=":", linewidth=1.5)


def found_speed(result) -> float | None:
    """The boundary speed of a Flutter/DivergenceResult, or None when not found."""
    if result is None:
        return None
    if int(np.asarray(result.status)) != Status.FOUND:
        return None
    speed = float(np.asarray(result.speed))
    return speed if math.isfinite(speed) else None


def distinct_branches(branches: EigenBranches) -> np.ndarray:
    """Indices of the branches to draw: one of each complex-conjugate pair.

    Eigenvalues of the real state matrix come in conjugate pairs with the same damping and
    opposite frequency; a column that is the conjugate of an earlier one over the whole
    speed grid is dropped, and the figures show ``|Im λ|``. Branches that become real
    (a pair splitting into two real roots) are kept, each drawn separately.
    """
    values = np.asarray(branches.values)
    scale = max(float(np.max(np.abs(values))), 1.0)
    keep: list[int] = []
    for j in range(values.shape[1]):
        if not any(np.max(np.abs(values[:, j] - np.conj(values[:, k]))) < 1e-7 * scale
                   and np.max(np.abs(values[:, k].imag)) > 0 for k in keep):
            keep.append(j)
    return np.asarray(keep, dtype=int)


def stability_figure(branches: EigenBranches, *, flutter: FlutterResult | None = None,
                     divergence: DivergenceResult | None = None,
                     title: str | None = None) -> Figure:
    """Three-panel linear-stability figure of tracked eigenvalue branches.

    Args:
        branches: eigenvalues over a speed grid, from :func:`aerojax.eigenvalues`
            (with ``track=True`` each column is one continuous branch).
        flutter: optional :class:`~aerojax.FlutterResult`; when found, U_F is marked by a
            dashed line in the U panels and the critical eigenvalue by a star in all three
            (only if U_F lies inside the plotted speed range; likewise divergence).
        divergence: optional :class:`~aerojax.DivergenceResult`; when found, U_D is marked
            by a dotted line and the root λ = 0 by a diamond on the root locus.
        title: figure title (suptitle).

    Returns:
        A matplotlib Figure with panels (a) Re λ [1/s] vs U [m/s], (b) |Im λ|/2π [Hz] vs U,
        (c) root locus |Im λ|/2π vs Re λ coloured by U.
    """
    speeds = np.asarray(branches.speeds)
    values = np.asarray(branches.values)
    cols = distinct_branches(branches)
    u_lo, u_hi = float(speeds.min()), float(speeds.max())
    # boundaries outside the plotted speed range are not marked
    u_f = found_speed(flutter)
    u_f = u_f if u_f is not None and u_lo <= u_f <= u_hi else None
    u_d = found_speed(divergence)
    u_d = u_d if u_d is not None and u_lo <= u_d <= u_hi else None

    fig = Figure(figsize=(15, 4.6), layout="constrained")
    ax_re, ax_im, ax_rl = fig.subplots(1, 3)
    colors = [f"C{i % 10}" for i in range(len(cols))]
    for color, j in zip(colors, cols):
        ax_re.plot(speeds, values[:, j].real, color=color, linewidth=1.3)
        ax_im.plot(speeds, np.abs(values[:, j].imag) / (2 * np.pi), color=color, linewidth=1.3)
    sel = values[:, cols]
    points = ax_rl.scatter(sel.real.ravel(), np.abs(sel.imag.ravel()) / (2 * np.pi),
                           c=np.repeat(speeds, len(cols)), cmap="viridis", s=6)
    fig.colorbar(points, ax=ax_rl, label="U [m/s]")

    ax_re.axhline(0.0, color="black", linewidth=0.8)
    ax_rl.axvline(0.0, color="black", linewidth=0.8)
    if u_f is not None:
        lam = complex(np.asarray(flutter.eigenvalue))
        f_hz = lam.imag / (2 * np.pi)
        label = f"flutter $U_F$ = {u_f:.3f} m/s, {f_hz:.2f} Hz"
        for ax in (ax_re, ax_im):
            ax.axvline(u_f, **FLUTTER_STYLE, label=label)
        ax_re.plot([u_f], [0.0], "*", color="crimson", markersize=12)
        ax_im.plot([u_f], [f_hz], "*", color="crimson", markersize=12)
        ax_rl.plot([0.0], [f_hz], "*", color="crimson", markersize=14, label=label)
    if u_d is not None:
        label = f"divergence $U_D$ = {u_d:.3f} m/s"
        for ax in (ax_re, ax_im):
            ax.axvline(u_d, **_DIVERGENCE_STYLE, label=label)
        ax_rl.plot([0.0], [0.0], "D", color="darkorange", markersize=8, label=label)

    ax_re.set(xlabel="U [m/s]", ylabel=r"Re $\lambda$ [1/s]", title="(a) damping vs speed")
    ax_im.set(xlabel="U [m/s]", ylabel=r"|Im $\lambda$| / 2$\pi$ [Hz]",
              title="(b) frequency vs speed")
    ax_rl.set(xlabel=r"Re $\lambda$ [1/s]", ylabel=r"|Im $\lambda$| / 2$\pi$ [Hz]",
              title="(c) root locus")
    for ax in (ax_re, ax_im, ax_rl):
        ax.grid(True, alpha=0.3)
    for ax in (ax_re, ax_im):
        ax.set_xlim(u_lo, u_hi)
    for ax in (ax_re, ax_rl):
        if u_f is not None or u_d is not None:
            ax.legend(loc="best", fontsize=8)
    if title is not None:
        fig.suptitle(title)
    return fig


def table2_figure(rows, *, title: str | None = "Table 2: convergence in mode counts") -> Figure:
    """Flutter and divergence speed versus mode combination, aerojax beside the paper.

    Args:
        rows: iterable of mappings with keys ``modes`` (e.g. ``"4-2-2"``), ``case``
            (1 or 2), ``flutter``, ``divergence`` (aerojax, m/s), ``paper_flutter``,
            ``paper_divergence`` (the paper's Table 2, m/s) — as produced by
            :func:`aerojax.cli.table2.table2_rows`.
        title: figure title.
    """
    rows = list(rows)
    fig = Figure(figsize=(11, 4.2), layout="constrained")
    axes = fig.subplots(1, 2)
    for ax, (key, label) in zip(axes, (("flutter", "flutter speed $U_F$"),
                                       ("divergence", "divergence speed $U_D$"))):
        for case, marker in ((1, "o"), (2, "s")):
            sub = [r for r in rows if r["case"] == case]
            if not sub:
                continue
            x = np.arange(len(sub))
            ax.plot(x, [r[key] for r in sub], marker + "-", label=f"case {case}, aerojax")
            ax.plot(x, [r["paper_" + key] for r in sub], marker, fillstyle="none",
                    markersize=10, color="black", label=f"case {case}, paper")
            ax.set_xticks(x, [r["modes"] for r in sub])
        ax.set(xlabel="modes (flap-torsion-lag)", ylabel=f"{label} [m/s]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    if title is not None:
        fig.suptitle(title)
    return fig
