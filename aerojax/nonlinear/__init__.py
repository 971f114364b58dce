"""Floor 3 (beside linear): the nonlinear time response and the limit-cycle solver (docs/theory.md
§7).
"""
