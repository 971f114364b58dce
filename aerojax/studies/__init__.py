"""Floor 4: studies built on the solvers — parameter sweeps, tuning, the validation table
(docs/theory.md §9–§10).
"""
