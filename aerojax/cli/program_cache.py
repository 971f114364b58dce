"""The command line's two caches of compiled programs, and the rules that keep them from
ever breaking a run (docs/architecture.md, "Caches").

1. JAX's persistent compilation cache in ``$AEROJAX_CACHE_DIR`` (default
   ``~/.cache/aerojax/jax``; ``off`` disables it): repeat runs skip XLA compilation. Its
   reads and writes hold a file lock (JAX does so once the cache has a size limit:
   :data:`CACHE_LIMIT_BYTES`), so processes sharing the folder never read a half-written
   entry. An entry JAX cannot read (truncated, corrupted) is dropped after the run with a
   one-line warning (:func:`drop_unreadable_entries`): the next run rebuilds it.
2. Whole jobs kept as one executable in ``$AEROJAX_CACHE_DIR/aot`` (:func:`cached_program`):
   repeat runs skip tracing and lowering too. A kept program that fails to load *or to run*
   is deleted, compiled again and the run goes on, with one warning line; entries are
   written to a private file and renamed into place (atomic).

Why a kept program is compiled under a name of its own (:func:`cached_program`): an
executable that JAX took from its persistent cache (compiled by an earlier process) is
incomplete when serialized again on the CPU — loading it later fails with
``NOT_FOUND: Function <kernel> not found``. Each kept program is therefore compiled as a
module named after its own entry, which no other program shares, and a program that still
came from JAX's cache (its entry was lost, the cache was not) is used but not kept.
"""

from __future__ import annotations

import functools
import glob
import hashlib
import os
import pickle
import re
import threading
import warnings
from pathlib import Path

#: Size limit of the persistent compilation cache [bytes]: JAX evicts the least recently
#: used entries past it, and (what aerojax needs) locks the folder for each read and write.
CACHE_LIMIT_BYTES = 4 * 2**30
#: Values of ``$AEROJAX_CACHE_DIR`` that turn both caches off.
OFF = ("", "0", "off", "none", "false")


class KeptProgramWarning(UserWarning):
    """A kept or cached program could not be used and was dropped (the run goes on)."""


def enable_compilation_cache() -> str | None:
    """Turn on JAX's persistent compilation cache for this process; return its folder.

    The folder is ``$AEROJAX_CACHE_DIR`` or ``~/.cache/aerojax/jax``; ``off``, ``0`` or an
    empty value disables it, as does a folder that cannot be created. Every compiled
    program is cached (no minimum compile time or size), under a file lock
    (:data:`CACHE_LIMIT_BYTES`).
    """
    setting = os.environ.get("AEROJAX_CACHE_DIR")
    if setting is not None and setting.strip().lower() in OFF:
        return None
    folder = Path(setting).expanduser() if setting else Path.home() / ".cache" / "aerojax" / "jax"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    import jax

    jax.config.update("jax_compilation_cache_dir", str(folder))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    jax.config.update("jax_compilation_cache_max_size", CACHE_LIMIT_BYTES)  # filelock
    return str(folder)


#: JAX's warning for a persistent-cache entry it could not read (it then compiles).
_UNREADABLE = re.compile(r"Error reading persistent compilation cache entry for '([^']+)'")


def drop_unreadable_entries(folder, caught) -> list[str]:
    """Delete the persistent-cache entries of the modules that JAX, in ``caught`` (warnings
    recorded during a run), could not read, so that the next run rebuilds them; re-emit the
    other warnings. Returns the one-line messages to print."""
    lines = []
    for warning in caught:
        match = _UNREADABLE.search(str(warning.message))
        if folder is None or match is None:
            warnings.showwarning(warning.message, warning.category, warning.filename,
                                 warning.lineno)
            continue
        module = match.group(1)
        for entry in Path(folder).glob(f"{glob.escape(module)}-*"):
            entry.unlink(missing_ok=True)
        lines.append(f"aerojax: warning: dropped an unreadable compilation-cache entry of "
                     f"{module!r} (compiled this run, kept next run)")
    return lines


# Whole jobs kept as one executable --------------------------------------------------

def cached_program(folder, key, fun, *args, profile: str | None = None):
    """``fun`` (arrays in, arrays out) compiled for ``args`` and kept in ``folder/aot``: a
    later run loads the executable instead of tracing, lowering and compiling ``fun`` again
    (JAX's persistent cache skips only the compilation). ``key``: what else the program
    depends on (closed-over options); the file name also hashes the argument types, JAX's
    version, ``XLA_FLAGS`` and aerojax's source (programs kept for an older source are
    removed). ``profile``: its compiler options (:func:`aerojax.compiler_options`; default
    the latency profile).

    Returns a callable: the program. A loaded program that fails on its first call is
    deleted and compiled again (:class:`KeptProgramWarning`), so a broken entry costs one
    recompilation, never the run."""
    import jax
    import jaxlib

    from aerojax.core.compile import LATENCY

    profile = LATENCY if profile is None else profile
    types = [(jax.numpy.shape(a), str(jax.numpy.result_type(a))) for a in args]
    text = repr((key, profile, types, jax.__version__, jaxlib.__version__,
                 os.environ.get("XLA_FLAGS"), jax.devices()[0].device_kind))
    source = _source_digest()[:16]
    name = f"{source}-{hashlib.sha256(text.encode()).hexdigest()[:32]}"
    path = Path(folder) / "aot" / f"{name}.pkl"
    compile_fresh = functools.partial(_compile_and_keep, path, name, fun, args, profile)
    loaded = _load(path)
    if loaded is None:
        return compile_fresh()
    return _FirstCallChecked(loaded, path, compile_fresh)


def _load(path):
    """The executable kept at ``path``, or None (not kept, unreadable, stale: the caller
    compiles it; an unreadable file is deleted)."""
    from jax.experimental import serialize_executable

    try:
        data = path.read_bytes()
    except OSError:
        return None
    try:
        kept = pickle.loads(data)
        if kept["custom_calls"]:
            _load_kernels()
        return serialize_executable.deserialize_and_load(*kept["program"])
    except Exception as error:  # written by another version, truncated, corrupted
        _discard(path, f"could not be loaded ({type(error).__name__})")
        return None


class _FirstCallChecked:
    """A loaded program whose first call is checked: if it fails (an incomplete
    executable), the entry is deleted and the program compiled and run again."""

    def __init__(self, program, path, compile_fresh):
        self.program, self.path, self.compile_fresh, self.checked = (
            program, path, compile_fresh, False)

    def __call__(self, *args):
        if self.checked:
            return self.program(*args)
        import jax

        try:
            out = jax.block_until_ready(self.program(*args))
        except jax.errors.JaxRuntimeError as error:
            _discard(self.path, f"failed to run ({_one_line(error)[:120]})")
            self.program = self.compile_fresh()
            out = self.program(*args)
        self.checked = True
        return out


def _discard(path, why: str) -> None:
    path.unlink(missing_ok=True)
    warnings.warn(f"the kept program {path.name} {why}: dropped and compiled again",
                  KeptProgramWarning, stacklevel=3)


def _one_line(error) -> str:
    return " ".join(str(error).split())


#: Persistent-cache hits seen in this process (:func:`_count_cache_hits`).
_hits = {"count": 0}
_listening = threading.Lock()


@functools.cache
def _count_cache_hits() -> None:
    """Count JAX's persistent-cache hits (a public monitoring event), once per process."""
    import jax

    def listen(event, **_):
        if event == "/jax/compilation_cache/cache_hits":
            with _listening:
                _hits["count"] += 1

    jax.monitoring.register_event_listener(listen)


def _compile_and_keep(path, name, fun, args, profile):
    """Compile ``fun`` for ``args`` as a module named after its entry and keep it at
    ``path`` (atomically), unless it calls back into this process or came from JAX's
    persistent cache (see the module docstring)."""
    import jax
    from jax.experimental import serialize_executable

    import aerojax

    _count_cache_hits()

    @functools.wraps(fun)
    def program(*leaves):
        return fun(*leaves)

    program.__name__ = program.__qualname__ = f"kept_{name.replace('-', '_')}"
    lowered = jax.jit(program, compiler_options=aerojax.compiler_options(profile)).lower(*args)
    hits = _hits["count"]
    compiled = lowered.compile()  # the only program compiled between the two counts
    hlo = compiled.as_text()
    if "callback" in hlo or _hits["count"] != hits:  # not kept (see the module docstring)
        return compiled
    try:
        kept = {"program": serialize_executable.serialize(compiled),
                "custom_calls": "custom_call_target" in hlo}
        path.parent.mkdir(parents=True, exist_ok=True)
        part = path.with_suffix(f".{os.getpid()}.{threading.get_ident()}.part")
        part.write_bytes(pickle.dumps(kept))
        os.replace(part, path)
        for stale in path.parent.glob("*.pkl"):  # kept for an earlier source of aerojax
            if not stale.name.startswith(path.name.split("-")[0]):
                stale.unlink(missing_ok=True)
    except (OSError, ValueError, NotImplementedError):  # a read-only cache, or not serializable
        pass
    return compiled


def _load_kernels() -> None:
    """Load the kernels (LAPACK's) that a loaded program's custom calls run, else it crashes:
    lowering an eigenvalue call does it, as jax.export does before it runs a serialized
    program."""
    import jax

    jax.jit(jax.numpy.linalg.eigvals).lower(jax.ShapeDtypeStruct((1, 1), "float64"))


@functools.cache
def _source_digest() -> str:
    """A hash of aerojax's source files (a kept program is stale once they change)."""
    import aerojax

    digest = hashlib.sha256()
    for file in sorted(Path(aerojax.__file__).parent.rglob("*.py")):
        digest.update(file.read_bytes())
    return digest.hexdigest()
