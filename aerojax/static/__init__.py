"""Floor between the aerodynamics and the stability analyses: the static aeroelastic
equilibrium of a loaded wing, about which the deformed wing is linearized
(docs/theory.md §13).
"""
