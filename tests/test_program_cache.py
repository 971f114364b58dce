"""The command line's caches never break a run (aerojax/cli/program_cache.py): kept
programs reload, a kept program that fails to load or to run is dropped and compiled again,
an unreadable persistent-cache entry is dropped, and processes sharing one folder leave no
broken entry. The CLI runs here are fresh processes at small mode counts."""

import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import jax
import jax.numpy as jnp
import pytest

from aerojax.cli import program_cache

ROOT = Path(__file__).resolve().parent.parent


def _aerojax(cache, *args, env=None):
    """``aerojax args…`` in a fresh process with ``cache`` as its cache folder."""
    return subprocess.Popen(
        [sys.executable, "-m", "aerojax.cli", *args], cwd=ROOT, text=True,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        env={**os.environ, "AEROJAX_CACHE_DIR": str(cache), **(env or {})})


def _finish(proc):
    out, err = proc.communicate(timeout=600)
    return proc.returncode, out, err


def _run(cache, *args):
    return _finish(_aerojax(cache, *args))


@pytest.fixture(autouse=True)
def _no_persistent_cache():
    """The in-process tests compile their small programs afresh: an in-process CLI run of
    another test file on this worker may have turned JAX's persistent cache on with no
    minimum compile time, and a program JAX takes from it is (by design) not kept. (JAX
    decides once per process whether its cache is used, so the cache stays on; nothing
    compiled here is written to it.)"""
    name = "jax_persistent_cache_min_compile_time_secs"
    before = getattr(jax.config, name)
    jax.config.update(name, 1e9)
    yield
    jax.config.update(name, before)


def test_cached_program_keeps_reloads_and_replaces(tmp_path, monkeypatch):
    def double(x):
        return 2 * x

    x = jnp.arange(3.0)
    assert list(program_cache.cached_program(tmp_path, "double", double, x)(x)) == [0, 2, 4]
    (kept,) = (tmp_path / "aot").glob("*.pkl")
    with monkeypatch.context() as patch:
        patch.setattr(jax, "jit", None)  # loaded, not traced or compiled
        again = program_cache.cached_program(tmp_path, "double", double, x)
        assert list(again(x)) == [0.0, 2.0, 4.0]
    assert list((tmp_path / "aot").glob("*.pkl")) == [kept]
    kept.write_bytes(b"not a program")  # unreadable: dropped with a warning, compiled again
    with pytest.warns(program_cache.KeptProgramWarning, match="could not be loaded"):
        program = program_cache.cached_program(tmp_path, "double", double, x)
    assert list(program(x)) == [0.0, 2.0, 4.0]
    assert kept.read_bytes() != b"not a program"
    monkeypatch.setattr(program_cache, "_source_digest", lambda: "f" * 64)  # aerojax edited
    program_cache.cached_program(tmp_path, "double", double, x)
    (newer,) = (tmp_path / "aot").glob("*.pkl")
    assert newer != kept and newer.name.startswith("f" * 16)
    assert not list((tmp_path / "aot").glob("*.part"))  # written to a private file, renamed

    def calls_back(x):
        jax.debug.callback(print, x)
        return x

    program_cache.cached_program(tmp_path / "cb", "cb", calls_back, x)
    assert not (tmp_path / "cb").exists()  # a program with a host callback is not kept


def test_a_kept_program_that_fails_to_run_is_dropped_and_compiled_again(tmp_path, monkeypatch):
    def triple(x):
        return 3 * x

    x = jnp.arange(2.0)
    program_cache.cached_program(tmp_path, "triple", triple, x)
    (kept,) = (tmp_path / "aot").glob("*.pkl")

    class Broken:  # what a loaded but incomplete executable does on its first run
        def __call__(self, *args):
            raise jax.errors.JaxRuntimeError("NOT_FOUND: Function iota.84_kernel not found")

    monkeypatch.setattr(program_cache, "_load", lambda path: Broken())
    program = program_cache.cached_program(tmp_path, "triple", triple, x)
    with pytest.warns(program_cache.KeptProgramWarning, match="failed to run"):
        assert list(program(x)) == [0.0, 3.0]
    assert list(program(x)) == [0.0, 3.0]
    (rewritten,) = (tmp_path / "aot").glob("*.pkl")
    assert rewritten == kept and rewritten.stat().st_size > 0


def test_a_program_from_the_persistent_cache_is_used_but_not_kept(tmp_path, monkeypatch):
    # an executable JAX took from its own cache serializes incompletely on the CPU
    def square(x):
        return x * x

    x = jnp.arange(2.0)
    compile_ = jax.stages.Lowered.compile

    def compile_from_the_cache(self, *args, **kwargs):  # what JAX reports on a cache hit
        for listener in jax._src.monitoring.get_event_listeners():
            listener("/jax/compilation_cache/cache_hits")
        return compile_(self, *args, **kwargs)

    monkeypatch.setattr(jax.stages.Lowered, "compile", compile_from_the_cache)
    assert list(program_cache.cached_program(tmp_path, "square", square, x)(x)) == [0.0, 1.0]
    assert not (tmp_path / "aot").exists()


def test_unreadable_persistent_cache_entries_are_dropped(tmp_path):
    entry = tmp_path / "jit_job-abc-cache"
    entry.write_bytes(b"torn")
    other = tmp_path / "jit_other-def-cache"
    other.write_bytes(b"fine")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        warnings.warn("Error reading persistent compilation cache entry for 'jit_job': "
                      "error: Error -5 while decompressing data")
    (line,) = program_cache.drop_unreadable_entries(tmp_path, caught)
    assert "jit_job" in line and not entry.exists() and other.exists()


def _flutter_json(out):
    report = json.loads(out)
    return report["flutter_speed"], report["status"]


@pytest.mark.parametrize("command", [
    # moved out of the 5-minute default tier (~18 s there: six fresh processes)
    pytest.param(("flutter",), marks=pytest.mark.slow),
    pytest.param(("lco", "--speed-ratio", "1.05"), marks=pytest.mark.slow),  # the issue's
])
def test_case_1_then_case_2_twice_runs_every_time(tmp_path, command):
    # case 1's kept flutter job, then case 2's twice: case 2's program equals case 1's to
    # XLA, so it came from JAX's persistent cache — kept, it was incomplete and the third
    # command failed with NOT_FOUND: Function ... not found, every time after
    small = ("--modes", "2", "1", "1", "--json")
    runs = [_run(tmp_path, command[0], "--case", "1", *command[1:], *small)]
    runs += [_run(tmp_path, command[0], "--case", "2", *command[1:], *small)
             for _ in range(2)]
    for code, out, err in runs:
        assert code == 0, err
        assert "Traceback" not in err and "warning" not in err, err
    assert runs[1][1] == runs[2][1]
    assert len(list((tmp_path / "aot").glob("*.pkl"))) == 2  # both jobs kept, both whole


@pytest.mark.slow  # four CLI processes at once, twice, then two more (~50 s on 2 cores)
def test_four_processes_on_one_folder_and_a_corrupted_entry(tmp_path):
    commands = [("flutter", "--case", "1"), ("flutter", "--case", "2"),
                ("lco", "--case", "1", "--speed-ratio", "1.05"),
                ("equilibrium", "--case", "1", "--speed", "50", "--root-angle", "1")]
    small = ("--modes", "2", "1", "1", "--json")

    def all_at_once():
        procs = [_aerojax(tmp_path, *command, *small) for command in commands]
        return [_finish(proc) for proc in procs]

    first = all_at_once()
    for code, _, err in first:
        assert code == 0, err
    assert not list(tmp_path.rglob("*.part"))
    second = all_at_once()  # every entry the first round left is whole
    for (code, out, err), (_, out_before, _) in zip(second, first, strict=True):
        assert code == 0, err
        assert "warning" not in err, err
        assert out == out_before
    # corrupt one kept program and one persistent-cache entry: each is dropped with one line
    kept = sorted((tmp_path / "aot").glob("*.pkl"))
    assert kept
    for path in kept:
        path.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])
    entries = sorted(tmp_path.glob("jit_*-cache"))
    assert entries
    for path in entries:
        path.write_bytes(path.read_bytes()[:100])
    code, out, err = _run(tmp_path, *commands[0], *small)
    assert code == 0, err
    assert out == first[0][1]
    assert "Traceback" not in err
    assert "aerojax: warning: the kept program" in err and "dropped" in err
    code, out, err = _run(tmp_path, *commands[0], *small)  # rebuilt: a clean run
    assert code == 0 and out == first[0][1]
    assert "warning" not in err, err
