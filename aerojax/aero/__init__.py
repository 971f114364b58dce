"""Floor 2: the aerodynamic models — quasi-steady strip theory, Theodorsen's C(k), Wagner–Jones lag
states — and the aeroelastic systems they make with a structural model (docs/theory.md §5).
"""
