"""No call hangs: the batched eigenvalue searches (Wagner's grid, Theodorsen's start from
it) run to completion in fresh processes, as a user's own ``jax.jit(jax.vmap(...))``.

XLA's CPU thread pool could wedge on such programs (every thread in a futex wait); aerojax
compiles its programs with single-threaded Eigen and asks for it process-wide at import
(``aerojax/_compile.py``). Each run is a new interpreter, so a wedge shows as a timeout.
"""

import subprocess
import sys

import pytest

SCRIPT = """
import sys
import jax, jax.numpy as jnp, numpy as np
import aerojax as aj
rng = np.random.default_rng(int(sys.argv[1]))
base = aj.paper_wing_parameters(1).replace(name="hang")
mus = jnp.asarray(rng.uniform(20, 80, 24))
ahs = jnp.asarray(rng.uniform(-0.5, 0.3, 24))
aero = sys.argv[2]
speeds = jax.jit(jax.vmap(lambda m, a: aj.flutter(base.replace(mu=m, a_h=a), aero=aero).speed))(
    mus, ahs)
assert np.all(np.isfinite(np.asarray(speeds))), speeds
print("done", float(speeds[0]))
"""


def _run(seed, aero):
    done = subprocess.run([sys.executable, "-c", SCRIPT, str(seed), aero], capture_output=True,
                          text=True, timeout=240)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "done" in done.stdout


@pytest.mark.parametrize("seed", range(2))
def test_batched_wagner_search_completes_in_fresh_processes(seed):
    _run(seed, "wagner")


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(2, 12))
def test_batched_wagner_search_completes_many_times(seed):
    _run(seed, "wagner")


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(3))
def test_batched_theodorsen_search_completes_in_fresh_processes(seed):
    _run(seed, "theodorsen")
