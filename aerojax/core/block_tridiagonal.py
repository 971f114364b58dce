"""Block-tridiagonal Jacobians and solves, and the Newton iteration built on them, for the
equations of a chain of finite elements whose node k couples only to nodes k − 1 and
k + 1 (the exact beam, docs/theory.md §14.2). Pure JAX: no LAPACK call, so nothing
batched under ``vmap`` reaches jaxlib's CPU LAPACK thread pool (see
:mod:`aerojax.core.dense`).

Why not ``optimistix.Newton``: it materializes the Jacobian column by column, 6N
Jacobian-vector products for N nodes, and solves it densely. With the coupling known,
three colours of nodes (k mod 3) give every block from 3 × 6 products and the
block-tridiagonal solve costs O(N); measured on the 32-element HALE beam (16 loads in
one vmap, 2-core machine): the dense route ran 7.7× slower than a numpy/scipy loop with
a banded finite-difference Jacobian.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
from jaxtyping import Array, Bool, Float, Int

from aerojax.core import dense


class Blocks(NamedTuple):
    """A block-tridiagonal matrix of N × N blocks of size m: ``lower[k]`` couples row
    block k to column block k − 1 (``lower[0]`` unused), ``diagonal[k]`` to k, ``upper[k]``
    to k + 1 (``upper[N − 1]`` unused); each of shape (N, m, m)."""

    lower: Float[Array, "n m m"]
    diagonal: Float[Array, "n m m"]
    upper: Float[Array, "n m m"]

    def dense(self) -> Float[Array, "nm nm"]:
        """The full matrix (for eigenvalues and tests)."""
        n, m, _ = self.diagonal.shape
        full = jnp.zeros((n, m, n, m))
        k = jnp.arange(n)
        full = full.at[k, :, k, :].set(self.diagonal)
        full = full.at[k[1:], :, k[:-1], :].set(self.lower[1:])
        full = full.at[k[:-1], :, k[1:], :].set(self.upper[:-1])
        return full.reshape(n * m, n * m)


def jacobian(fun, x: Float[Array, "n m"]) -> Blocks:
    """The Jacobian of ``fun`` (shape (N, m) → (N, m), row block k depending only on
    blocks k − 1, k, k + 1 of its argument) at ``x``, from 3m Jacobian-vector products:
    the nodes of one colour (k mod 3) are seeded together, and each row block reads its
    three neighbours' columns from their colours."""
    n, m = x.shape
    nodes = jnp.arange(n)
    colour = nodes % 3
    seeds = ((colour[None, None, :, None] == jnp.arange(3)[:, None, None, None])
             * jnp.eye(m)[None, :, None, :]).astype(x.dtype)  # (3, m, N, m)

    def product(seed):
        return jax.jvp(fun, (x,), (seed,))[1]

    columns = jax.vmap(jax.vmap(product))(seeds)  # (colour, column j, row node, row dof)

    def block(column_node):
        picked = columns[column_node % 3, :, nodes, :]  # (N, j, row dof)
        return jnp.swapaxes(picked, 1, 2)

    return Blocks(block(nodes - 1), block(nodes), block(nodes + 1))


def solve(blocks: Blocks, b: Float[Array, "n m"]) -> Float[Array, "n m"]:
    """``A⁻¹ b`` for a block-tridiagonal A (block Gaussian elimination without pivoting
    between blocks, partial pivoting within them: stable for the stiffness matrices of a
    stable structure)."""
    lower, diagonal, upper = blocks
    m = b.shape[1]

    def forward(carry, rows):
        gain, offset = carry  # the previous block's D'⁻¹ U and D'⁻¹ y
        low, diag, up, rhs = rows
        pivot = diag - low @ gain
        reduced = rhs - low @ offset
        both = dense.solve_matrix(pivot, jnp.concatenate([up, reduced[:, None]], axis=1))
        return (both[:, :m], both[:, m]), (both[:, :m], both[:, m])

    start = (jnp.zeros((m, m), b.dtype), jnp.zeros(m, b.dtype))
    low0 = lower.at[0].set(0.0)
    _, (gains, offsets) = jax.lax.scan(forward, start, (low0, diagonal, upper, b))

    def backward(following, rows):
        gain, offset = rows
        value = offset - gain @ following
        return value, value

    last = offsets[-1]
    _, earlier = jax.lax.scan(backward, last, (gains[:-1], offsets[:-1]), reverse=True)
    return jnp.concatenate([earlier, last[None]])


class NewtonResult(NamedTuple):
    """The root, whether it converged, the Newton steps taken and the Jacobian at the
    root."""

    value: Float[Array, "n m"]
    converged: Bool[Array, ""]
    steps: Int[Array, ""]
    jacobian: Blocks


def newton(fun, start: Float[Array, "n m"], *, rtol, atol, max_steps: int) -> NewtonResult:
    """Newton's method on ``fun(x) = 0`` with the block-tridiagonal Jacobian: converged
    when a step is below ``atol + rtol·|x|`` and ``|fun(x)|`` below ``atol`` in every
    entry (optimistix's Cauchy test); not converged after ``max_steps`` steps. One more
    pass evaluates the Jacobian at the root and returns it, so that callers take the
    root's derivative by the implicit function theorem without a second trace of the
    Jacobian (it must be the root's own: the equations of a stiff beam have condition
    numbers near 1e10). Not differentiated."""

    def keep_going(state):
        k, converged, finished = state[2], state[3], state[4]
        return (~finished) & ((k < max_steps) | converged)

    def step(state):
        x, fx, k, converged, _, _ = state  # converged: the step into x met the test
        blocks = jacobian(fun, x)
        dx = solve(blocks, -fx)
        moved = x + dx
        f_moved = fun(moved)
        small = jnp.all(jnp.abs(dx) <= atol + rtol * jnp.abs(moved))
        now = small & jnp.all(jnp.abs(f_moved) <= atol)
        broken = ~jnp.all(jnp.isfinite(moved))
        return (jnp.where(converged, x, moved), jnp.where(converged, fx, f_moved),
                k + jnp.where(converged, 0, 1), now | converged, converged | broken, blocks)

    n, m = start.shape
    empty = Blocks(*(jnp.zeros((n, m, m), start.dtype) for _ in range(3)))
    f0 = fun(start)
    x, fx, k, converged, _, blocks = jax.lax.while_loop(
        keep_going, step,
        (start, f0, jnp.array(0), jnp.array(False), jnp.array(False), empty))
    ok = converged & jnp.all(jnp.isfinite(x)) & jnp.all(jnp.abs(fx) <= atol)
    return NewtonResult(x, ok, k, blocks)
