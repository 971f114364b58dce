"""No call hangs: aerojax's programs never hold a batched CPU LAPACK call, and the
batched Wagner and Theodorsen searches run to completion in fresh processes.

jaxlib 0.10's batched LAPACK kernels fan a large batch out to XLA's intra-op thread pool
and block a pool thread until it is done; two such calls at once wedge the pool (every
thread in a futex wait). aerojax solves its small systems in pure JAX and maps its
eigenvalue calls one matrix at a time (``aerojax/core/dense.py``); the first tests read the
compiled programs for it, the others run the campaign's wings that used to hang (Wagner,
3-3-1, seed 8) in new interpreters, so a wedge shows as a timeout.
"""

import pathlib
import re
import subprocess
import sys

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import aerojax

_LAPACK = re.compile(
    r'custom_call_target="(lapack_\w+)", operand_layout_constraints=\{(\w+)\[([\d,]*)\]')


def batched_lapack_calls(fn, *args):
    """``(kernel, operand shape)`` of every LAPACK call of ``jax.jit(fn)`` whose first
    operand holds more than one matrix."""
    text = jax.jit(fn).lower(*args).compile().as_text()
    calls = []
    for kernel, _, dims in _LAPACK.findall(text):
        shape = tuple(int(d) for d in dims.split(",") if d)
        if len(shape) > 2 and int(np.prod(shape[:-2])) > 1:
            calls.append((kernel, shape))
    return calls


def test_the_detector_sees_a_batched_lapack_call():
    a = jnp.ones((3, 4, 4)) + jnp.eye(4)
    assert batched_lapack_calls(jax.vmap(jnp.linalg.eigvals), a)
    assert batched_lapack_calls(jax.vmap(lambda m: jnp.linalg.solve(m, m[0])), a)
    assert not batched_lapack_calls(jax.vmap(aerojax.core.dense.eigvals), a)


MODES = (2, 1, 1)
BASE = aerojax.paper_wing_parameters(1)
MUS = jnp.array([20.0, 40.0, 60.0])


@pytest.mark.parametrize("aero", ["quasi_steady", "wagner", "theodorsen"])
@pytest.mark.slow  # moved out of the 5-minute default tier (~75 s there)
def test_vmapped_flutter_and_its_gradient_hold_no_batched_lapack_call(aero):
    def speed(mu):
        return aerojax.flutter(BASE.replace(mu=mu), MODES, aero=aero).speed

    assert batched_lapack_calls(jax.vmap(speed), MUS) == []
    if aero != "theodorsen":  # (the p-k gradient compiles the same kernels once more)
        assert batched_lapack_calls(jax.vmap(jax.value_and_grad(speed)), MUS) == []


@pytest.mark.slow  # moved out of the 5-minute default tier (~10 s there)
def test_eigenvalues_divergence_and_simulate_hold_no_batched_lapack_call():
    speeds = jnp.linspace(1.0, 100.0, 5)
    assert batched_lapack_calls(
        lambda s: aerojax.eigenvalues(BASE, s, MODES, aero="wagner").values, speeds) == []
    assert batched_lapack_calls(
        jax.vmap(lambda mu: aerojax.divergence(BASE.replace(mu=mu), MODES).speed), MUS) == []
    assert batched_lapack_calls(jax.vmap(
        lambda u: aerojax.simulate(BASE, u, MODES, t_end=0.01, n_save=3, aero="wagner").y[-1]),
        speeds[:2]) == []


TESTS = pathlib.Path(__file__).parent
SCRIPT = """
import sys
sys.path.insert(0, sys.argv[1])
import jax, jax.numpy as jnp, numpy as np
import aerojax
import reference as ref
seed, aero, n = int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
rng = np.random.default_rng(seed)
params = [ref.sample(rng, "wing", True) for _ in range(n)]
wings = [ref.build(p) for p in params]
batch = jax.tree_util.tree_map(lambda *x: jnp.stack(x), *wings)
speeds = jax.jit(jax.vmap(lambda w: aerojax.flutter(w, (3, 3, 1), aero=aero).speed))(batch)
print("done", np.isfinite(np.asarray(speeds)).sum())
"""


def _run(seed, aero, n=32):
    done = subprocess.run([sys.executable, "-c", SCRIPT, str(TESTS), str(seed), aero, str(n)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "done" in done.stdout


@pytest.mark.parametrize("seed", [8, 9])
@pytest.mark.slow  # moved out of the 5-minute default tier (~30 s there)
def test_batched_wagner_search_completes_in_fresh_processes(seed):
    _run(seed, "wagner")


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10, 20))
def test_batched_wagner_search_completes_many_times(seed):
    _run(seed, "wagner")


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(3))
def test_batched_theodorsen_search_completes_in_fresh_processes(seed):
    _run(seed, "theodorsen", n=8)
