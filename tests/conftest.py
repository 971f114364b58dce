"""Test configuration: aerojax enables float64 on import; import it first everywhere."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import aerojax  # noqa: E402,F401  (enables jax_enable_x64 before any test runs)
