"""Block-tridiagonal Jacobians, solves and Newton (aerojax/core/block_tridiagonal.py)
against dense autodiff and numpy on random chains."""

import jax
import jax.numpy as jnp
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from aerojax.core import block_tridiagonal as bt


def chain(n, m, seed):
    """A nonlinear function whose row block k depends on blocks k − 1, k, k + 1."""
    rng = np.random.default_rng(seed)
    mask = np.kron(np.abs(np.subtract.outer(np.arange(n), np.arange(n))) <= 1, np.ones((m, m)))
    a = jnp.asarray(rng.normal(size=(n * m, n * m)) * mask + 4 * n * m * np.eye(n * m))
    shift = jnp.asarray(rng.normal(size=(n, m)))

    def fun(x):
        return (a @ x.reshape(-1)).reshape(n, m) + jnp.sin(x) + 0.1 * x**3 - shift

    return fun, rng


@settings(max_examples=3, deadline=None)
@given(st.integers(1, 7), st.integers(1, 4), st.integers(0, 1000))
def test_the_coloured_jacobian_and_the_block_solve_equal_the_dense_ones(n, m, seed):
    fun, rng = chain(n, m, seed)
    x = jnp.asarray(rng.normal(size=(n, m)))
    dense = jax.jacfwd(lambda v: fun(v.reshape(n, m)).reshape(-1))(x.reshape(-1))
    blocks = bt.jacobian(fun, x)
    np.testing.assert_allclose(np.asarray(blocks.dense()), np.asarray(dense), atol=1e-12)
    b = rng.normal(size=(n, m))
    np.testing.assert_allclose(np.asarray(bt.solve(blocks, jnp.asarray(b))).reshape(-1),
                               np.linalg.solve(np.asarray(dense), b.reshape(-1)), rtol=1e-10,
                               atol=1e-12)


def test_newton_finds_the_root_and_returns_its_jacobian():
    fun, _ = chain(6, 3, 0)
    result = bt.newton(fun, jnp.zeros((6, 3)), rtol=1e-12, atol=1e-12, max_steps=30)
    assert bool(result.converged)
    assert float(jnp.max(jnp.abs(fun(result.value)))) < 1e-12
    np.testing.assert_allclose(np.asarray(result.jacobian.dense()),
                               np.asarray(bt.jacobian(fun, result.value).dense()), atol=1e-12)
    short = bt.newton(fun, jnp.full((6, 3), 50.0), rtol=1e-12, atol=1e-12, max_steps=1)
    assert not bool(short.converged) and int(short.steps) == 1
