"""Test configuration: aerojax enables float64 on import; import it first everywhere."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")
# One persistent compilation cache for the whole session, inherited by the notebook
# kernels and CLI subprocesses the tests start: identical programs compile once.
if "JAX_COMPILATION_CACHE_DIR" not in os.environ:
    import tempfile

    os.environ["JAX_COMPILATION_CACHE_DIR"] = tempfile.mkdtemp(prefix="aerojax-test-jit-")

import aerojax  # noqa: E402,F401  (enables jax_enable_x64 before any test runs)
