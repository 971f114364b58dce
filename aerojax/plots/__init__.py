"""Matplotlib figures of aerojax results, one module per topic.

* :mod:`aerojax.plots.linear` — linear stability: damping, frequency and root locus
  versus speed (the paper's Figs. 3–8), Table 2 convergence.
* :mod:`aerojax.plots.nonlinear` — time histories, phase portraits, LCO amplitude versus
  speed, spanwise envelopes, cross-section motion and the nodal line (Figs. 9–32).
* :mod:`aerojax.plots.vg` — V-g / V-f figures with every branch named by the in-vacuo
  mode it starts from, over published curves: :func:`labelled_vg_figure` (also
  ``aerojax.plots.labelled_vg_figure``).

Every function returns a :class:`matplotlib.figure.Figure` built without pyplot (no global
state, any backend); save it with ``fig.savefig(path)``. Importing this package imports
nothing heavy: each topic module imports matplotlib itself, and the names exported here
are imported on first use.
"""

import importlib

#: Module of each name exported here, imported on first use.
_LAZY = {"labelled_vg_figure": "vg"}

__all__ = list(_LAZY)


def __getattr__(name: str):
    """Import an exported figure function on first use (matplotlib with it)."""
    if name in _LAZY:
        value = getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
