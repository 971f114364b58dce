"""Timing one method in a fresh Python process, for the benchmarks that compare aerojax
with a baseline as a user waits for them (import, compile, first call, whole process):
the child prints JSON records (:func:`emit`), the parent launches it with the persistent
compilation cache off and the aerojax next to this folder (:func:`run_child`)."""

import json
import os
import pathlib
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent


def emit(record: dict) -> None:
    """One JSON line on stdout, flushed: the parent's clock stops at the first."""
    print(json.dumps(record), flush=True)


def run_child(script, method: str, child_args: list[str]) -> dict:
    """Run ``script --child method child_args…`` in a fresh process: its last JSON record,
    with ``process_s`` the time from launch to its first line (aerojax children print
    one as soon as they answer, before the repeats)."""
    env = dict(os.environ, AEROJAX_CACHE_DIR="off")
    env.pop("JAX_COMPILATION_CACHE_DIR", None)
    root = str(HERE.parent)  # the aerojax next to this script
    env["PYTHONPATH"] = os.pathsep.join([root] + [p for p in env.get(
        "PYTHONPATH", "").split(os.pathsep) if p])
    cmd = [sys.executable, str(pathlib.Path(script).resolve()), "--child", method,
           *child_args]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env, cwd=HERE)
    first_line = proc.stdout.readline()
    process_s = time.perf_counter() - t0
    out, err = proc.communicate()
    if proc.returncode != 0:
        raise RuntimeError(f"{method} process failed:\n{err[-3000:]}")
    record = json.loads((first_line + out).strip().splitlines()[-1])
    record["process_s"] = process_s
    return record


def ratio(a, b) -> str:
    """``a / b`` as a speed-up, e.g. ``"3.6x"``."""
    return f"{a / b:.1f}x"
