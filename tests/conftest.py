"""Test configuration: aerojax enables float64 on import; import it first everywhere."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")
# One persistent compilation cache for the whole session, inherited by the notebook
# kernels and CLI subprocesses the tests start: identical programs compile once. Each
# pytest-xdist worker gets its own folder: JAX writes cache entries without a lock (none
# without a size limit), so two processes must never read and write one entry at once.
if "JAX_COMPILATION_CACHE_DIR" not in os.environ:
    import tempfile

    os.environ["JAX_COMPILATION_CACHE_DIR"] = tempfile.mkdtemp(prefix="aerojax-test-jit-")
_WORKER = os.environ.get("PYTEST_XDIST_WORKER")
if _WORKER and os.path.basename(os.environ["JAX_COMPILATION_CACHE_DIR"]) != _WORKER:
    os.environ["JAX_COMPILATION_CACHE_DIR"] = os.path.join(
        os.environ["JAX_COMPILATION_CACHE_DIR"], _WORKER)
    os.makedirs(os.environ["JAX_COMPILATION_CACHE_DIR"], exist_ok=True)

import aerojax  # noqa: E402,F401  (enables jax_enable_x64 before any test runs)
import jax  # noqa: E402

# in case a plugin imported JAX before the folder was chosen
jax.config.update("jax_compilation_cache_dir", os.environ["JAX_COMPILATION_CACHE_DIR"])

from aerojax.core.compile import process_flag  # noqa: E402

# XLA's classic CPU emitters for every program of the session, including the eager
# gradients and user-level jits that aerojax's per-program option does not reach
# (aerojax/core/compile.py: 20–40 % less compile time, same numerics to rounding), and the
# latency profile (LLVM optimisations off): the tests' own programs run once, so they
# wait on compilation, not on the run. aerojax's throughput programs (sweep chunks, time
# integration) keep their full optimisation by their per-program options. Set before JAX
# starts its backend; inherited by notebook kernels and CLI subprocesses.
_FLAG = process_flag("latency")
if _FLAG and "xla_cpu_use_fusion_emitters" not in os.environ.get("XLA_FLAGS", ""):
    os.environ["XLA_FLAGS"] = f"{os.environ.get('XLA_FLAGS', '')} {_FLAG}".strip()
