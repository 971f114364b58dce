"""Matplotlib figures of aerojax results, one module per topic.

* :mod:`aerojax.plots.linear` — linear stability: damping, frequency and root locus
  versus speed (the paper's Figs. 3–8), Table 2 convergence.
* :mod:`aerojax.plots.nonlinear` — time histories, phase portraits, LCO amplitude versus
  speed, spanwise envelopes, cross-section motion and the nodal line (Figs. 9–32).

Every function returns a :class:`matplotlib.figure.Figure` built without pyplot (no global
state, any backend); save it with ``fig.savefig(path)``. Importing this package imports
nothing heavy: each topic module imports matplotlib itself.
"""
