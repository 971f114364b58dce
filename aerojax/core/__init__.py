"""Floor 0: numerics and plumbing shared by every layer (precision, errors, statuses, dense linear
algebra, compilation, root finding, implicit derivatives).
"""
