"""Floor 3: linear stability — state matrices, eigenvalues, the flutter and divergence searches
(Routh, eigenvalue grid, p-k), their results and statuses (docs/theory.md §6).
"""
