"""Test configuration: aerojax enables float64 on import; import it first everywhere."""

import os

import pytest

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

import jax  # noqa: E402

import aerojax  # noqa: E402,F401  (enables jax_enable_x64 before any test runs)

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


def _resident_bytes() -> int:
    """This process's resident memory (Linux /proc; 0 elsewhere)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return 0


#: Above this resident size a worker drops JAX's compiled programs between test files.
_CLEAR_ABOVE = float(os.environ.get("AEROJAX_TEST_CLEAR_GB", "2")) * 2**30


@pytest.fixture(autouse=True, scope="module")
def _bounded_compilation_memory():
    """Each test file compiles its own programs and JAX keeps them all: a worker that ran
    hundreds of files holds many GB. Past :data:`_CLEAR_ABOVE` the compiled programs are
    dropped after a file (the persistent cache brings back the slow ones)."""
    yield
    if os.environ.get("AEROJAX_TEST_MEMLOG"):
        print(f"\n[rss {_resident_bytes() / 2**30:.2f} GB]")
    if _resident_bytes() > _CLEAR_ABOVE:
        jax.clear_caches()
