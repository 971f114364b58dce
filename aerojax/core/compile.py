"""XLA compiler options for aerojax's jit-compiled programs.

aerojax's kernels (Routh tables, La Budde's recurrence) are small unrolled scalar
recurrences that ``vmap`` turns into long chains of elementwise array operations. On the
CPU, XLA's classic emitters compile such programs in 20–40 % less time than its newer
"fusion emitters", and the compiled code runs as fast (measured on the 2-core CI machine, 4-2-2
wing: one flutter solve compiles in 2.9 s instead of 4.5 s, its gradient in 4.5 s
instead of 7.3 s, the 1681-wing ``vmap`` of Fig. 33(a) in 4.2 s instead of 5.4 s; both
run at 0.08 ms per wing). Every ``jit`` of aerojax therefore
asks for the classic emitters — as a per-program compiler option, so other JAX code in
the process is unaffected — where the installed XLA knows the option
(:func:`compiler_options`). Pass the same options to your own ``jax.jit`` around aerojax
calls: ``jax.jit(f, compiler_options=aerojax.compiler_options())``.

Three profiles (:data:`LATENCY`, :data:`BALANCED`, :data:`THROUGHPUT`). A program that is
compiled to run once or a few times — one wing's flutter or divergence search, its
eigenvalues, a tuning step — waits on its compilation, not on its run: it is compiled with
LLVM's optimisations off (``xla_backend_optimization_level=0``; measured on the 2-core
machine, 4-2-2 wing: one flutter solve compiles in 2.7 s instead of 4.4 s and runs in
1.1 ms instead of 0.6 ms; its value and gradient compile in 4.2 s instead of 8.2 s and run
in 2.6 instead of 1.2 ms; the answers agree to 1e-13 relative). A program whose run
dominates — the batched sweep chunks, time integration and LCO — keeps XLA's full
optimisation (the 1681-wing sweep of Fig. 33(a) would run 3× slower without it). Between
them, a program that is compiled per wing but runs long loops — the root count that
certifies every Theodorsen answer (docs/theory.md §6.9) — is compiled at level 1
(:data:`BALANCED`; Goland wing, the certificate's three counts: compiled in about 2.5 s
instead of 1.3 s at level 0, run in about 10–13 ms instead of 63 ms).
"""

import functools

import jax

#: The options asked for, where supported. Single-threaded Eigen: a second guard for
#: vmapped programs that wedge XLA's CPU intra-op thread pool (the first: aerojax's
#: programs hold no batched LAPACK call, see :mod:`aerojax.core.dense`); aerojax's programs
#: are small and batched, so they lose nothing measurable by it.
_WANTED = {"xla_cpu_use_fusion_emitters": False, "xla_cpu_multi_thread_eigen": False}
#: Profiles: LLVM's optimisation level for programs that run once (compile-bound), for
#: programs compiled per wing that run long loops, and for programs whose run dominates
#: (3 is XLA's default; explicit, so that it also holds in a process whose ``XLA_FLAGS``
#: ask for less, as the test suite's do).
LATENCY, BALANCED, THROUGHPUT = "latency", "balanced", "throughput"
_LEVELS = {LATENCY: 0, BALANCED: 1, THROUGHPUT: 3}
#: jaxlib versions known to accept the same choice as an ``XLA_FLAGS`` entry (XLA aborts
#: the process on an unknown flag, so it is never guessed).
_FLAG_VERSIONS = ("0.10.",)


def _profile_options(profile: str) -> dict:
    """The options of ``profile`` (what :func:`compiler_options` and :func:`process_flag`
    ask for); a clear error for an unknown profile."""
    if profile not in _LEVELS:
        raise ValueError(f"profile = {profile!r} is not allowed: it must be one of "
                         f"{sorted(_LEVELS)}")
    return {**_WANTED, "xla_backend_optimization_level": _LEVELS[profile]}


@functools.cache
def _accepted() -> bool:
    """Whether this XLA accepts the options (checked once by compiling a trivial program)."""
    try:
        jax.jit(lambda x: x + 1, compiler_options=_profile_options(LATENCY)).lower(1.0).compile()
    except Exception:  # an XLA without the option: compile with its defaults
        return False
    return True


def compiler_options(profile: str = THROUGHPUT) -> dict:
    """XLA compiler options for aerojax programs: ``{"xla_cpu_use_fusion_emitters":
    False, "xla_cpu_multi_thread_eigen": False, "xla_backend_optimization_level": 3}``
    (``profile="throughput"``, for programs whose run dominates, such as your own
    ``jit(vmap(...))`` of a parameter sweep) or the same with level 0
    (``profile="latency"``, for programs that run once; ``"balanced"``: level 1, for
    programs compiled per wing that run long loops), where this XLA accepts them,
    else ``{}``; the numerics are the same to rounding."""
    options = _profile_options(profile)
    return options if _accepted() else {}


def process_flag(profile: str = THROUGHPUT) -> str | None:
    """The same choice for every program of a process, as an ``XLA_FLAGS`` entry to set
    before JAX starts its backend (the test suite sets the latency profile: its programs
    run once), or None where this jaxlib is not known to accept it. aerojax's own
    programs still get their profile by their per-program options."""
    import jaxlib

    options = _profile_options(profile)
    if not jaxlib.__version__.startswith(_FLAG_VERSIONS):
        return None
    return " ".join(f"--{name}={str(value).lower()}" for name, value in options.items())


def jit(fun, *, profile: str = LATENCY, **jit_kwargs):
    """``jax.jit(fun, **jit_kwargs)``, compiled with ``compiler_options(profile)`` when
    called at top level (``profile``: :data:`LATENCY` for programs that run once,
    :data:`BALANCED` for those that run long loops, :data:`THROUGHPUT` where the run
    dominates). JAX accepts compiler options only on the outermost ``jit``: called with
    traced arguments (under another transformation) or from inside another ``jit``, the
    plain version runs, and the enclosing program's options apply."""
    _profile_options(profile)  # an unknown profile fails here, where it is named
    plain = jax.jit(fun, **jit_kwargs)
    optioned = None

    @functools.wraps(fun)
    def call(*args, **kwargs):
        nonlocal optioned
        if optioned is None:
            options = compiler_options(profile)  # first call: the backend is up by now
            optioned = jax.jit(fun, compiler_options=options, **jit_kwargs) if options else plain
        leaves = jax.tree_util.tree_leaves((args, kwargs))
        if optioned is plain or any(isinstance(x, jax.core.Tracer) for x in leaves):
            return plain(*args, **kwargs)
        try:
            return optioned(*args, **kwargs)
        except ValueError as error:  # concrete arguments, but inside another jit
            if "compiler_options" not in str(error):
                raise
        return plain(*args, **kwargs)

    return call


#: The process-wide form of the single-threaded-Eigen choice (see :data:`_WANTED`).
_EIGEN_FLAG = "--xla_cpu_multi_thread_eigen=false"


def single_threaded_eigen_for_the_process() -> bool:
    """Ask for single-threaded Eigen in every program of this process (``XLA_FLAGS``),
    so that a user's own ``jax.jit(jax.vmap(...))`` around aerojax's eigenvalue searches
    cannot wedge XLA's CPU thread pool either (the per-program option reaches only
    aerojax's top-level ``jit``s). Done at import, and only while JAX's backends are not
    yet started and ``XLA_FLAGS`` does not already choose; set
    ``AEROJAX_KEEP_XLA_FLAGS=1`` to leave ``XLA_FLAGS`` alone. Returns whether it was set.
    """
    import os

    from jax._src import xla_bridge

    flags = os.environ.get("XLA_FLAGS", "")
    if (os.environ.get("AEROJAX_KEEP_XLA_FLAGS") or "xla_cpu_multi_thread_eigen" in flags
            or xla_bridge.backends_are_initialized()):
        return False
    os.environ["XLA_FLAGS"] = f"{flags} {_EIGEN_FLAG}".strip()
    return True
