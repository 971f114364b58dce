"""Small dense linear algebra in pure JAX: no LAPACK call, so it vectorizes under
``vmap`` into plain fused array code and never meets jaxlib 0.10's CPU LAPACK thread-pool
deadlock (two batched LAPACK calls running at once, e.g. on several host devices).
Meant for the 2–40-dimensional modal systems of aerojax, not for large matrices."""

import jax
import jax.numpy as jnp


def spd_inverse(m):
    """Inverse of a symmetric positive definite matrix (a mass or stiffness matrix) by
    Gauss–Jordan elimination without pivoting, which is stable for SPD matrices."""
    n = m.shape[0]

    def step(k, aug):
        row = aug[k] / aug[k, k]
        return (aug - jnp.outer(aug[:, k], row)).at[k].set(row)

    aug = jnp.concatenate([m, jnp.eye(n, dtype=m.dtype)], axis=1)
    return jax.lax.fori_loop(0, n, step, aug)[:, n:]


def lu_factor(a):
    """``(lu, perm)``: Gaussian elimination with partial pivoting, ``a[perm] = L U`` (unit
    lower L below the diagonal of ``lu``, U on and above it)."""
    n = a.shape[0]
    rows = jnp.arange(n)

    def step(k, carry):
        a, perm = carry
        p = jnp.argmax(jnp.where(rows >= k, jnp.abs(a[:, k]), -1.0))
        a = a.at[p].set(a[k]).at[k].set(a[p])
        perm = perm.at[p].set(perm[k]).at[k].set(perm[p])
        factors = jnp.where(rows > k, a[:, k] / a[k, k], 0.0)
        a = a - factors[:, None] * jnp.where(rows > k, a[k], 0.0)[None, :]
        return a.at[:, k].set(jnp.where(rows > k, factors, a[:, k])), perm  # L's column k

    return jax.lax.fori_loop(0, n, step, (a, rows))


def lu_solve(factors, b):
    """``a⁻¹ b`` from :func:`lu_factor` (linear in ``b``, so it transposes for ``grad``)."""
    lu, perm = factors
    n = lu.shape[0]
    rows = jnp.arange(n)

    def forward(k, y):
        return y.at[k].add(-jnp.sum(jnp.where(rows < k, lu[k] * y, 0.0)))

    def backward(i, x):
        k = n - 1 - i
        return x.at[k].set((x[k] - jnp.sum(jnp.where(rows > k, lu[k] * x, 0.0))) / lu[k, k])

    y = jax.lax.fori_loop(0, n, forward, b[perm].astype(jnp.result_type(lu, b)))
    return jax.lax.fori_loop(0, n, backward, y)


def solve(a, b):
    """``a⁻¹ b`` (real or complex, ``b`` a vector) by Gaussian elimination with partial
    pivoting."""
    return lu_solve(lu_factor(a), b)


def solve_matrix(a, b):
    """``a⁻¹ b`` for a matrix ``b`` (column by column, one factorization)."""
    factors = lu_factor(a)
    return jax.vmap(lambda col: lu_solve(factors, col), in_axes=1, out_axes=1)(b)


def det(a):
    """``det a`` from :func:`lu_factor`: the product of U's diagonal, signed by the
    permutation's parity."""
    lu, perm = lu_factor(a)
    n = a.shape[0]
    # parity of the permutation: n minus its number of cycles (a cycle of length l is
    # l − 1 transpositions); counted by following each index to the smallest of its cycle
    visits = jnp.arange(n)
    smallest = visits
    for _ in range(n):
        visits = perm[visits]
        smallest = jnp.minimum(smallest, visits)
    cycles = jnp.sum(smallest == jnp.arange(n))
    sign = jnp.where((n - cycles) % 2 == 0, 1.0, -1.0)
    return sign * jnp.prod(jnp.diagonal(lu))


# Eigenvalues have no short pure-JAX form, so they stay LAPACK's, one matrix per call:
# jaxlib 0.10's batched CPU LAPACK kernels (``ParallelBatchMap``) fan a large batch out
# to XLA's intra-op thread pool and block a pool thread until it is done, which wedges
# the pool when two such calls run at once (seen in vmapped Wagner searches: every
# thread in a futex wait). A batch of one always runs inline on the calling thread, so
# under ``vmap`` these are mapped one matrix at a time (``sequential_vmap``; measured:
# no slower than the batched kernel on aerojax's 8–40-state matrices).


@jax.custom_batching.sequential_vmap
def eig(a):
    """``(values, right vectors)`` of a square matrix (``jnp.linalg.eig``), one matrix per
    LAPACK call under ``vmap``. Not differentiable (see
    :func:`aerojax.core.implicit.eigenpair` for the derivative of one eigenpair)."""
    return jnp.linalg.eig(a)


@jax.custom_batching.sequential_vmap
def _eigvals(a):
    return jnp.linalg.eigvals(a)


@jax.custom_jvp
def eigvals(a):
    """Eigenvalues of a square matrix (``jnp.linalg.eigvals``), one matrix per LAPACK call
    under ``vmap``; differentiable (simple eigenvalues: ``dλ = diag(V⁻¹ dA V)``)."""
    return _eigvals(a)


@eigvals.defjvp
def _eigvals_jvp(primals, tangents):
    (a,), (d_a,) = primals, tangents
    values, vectors = eig(a)
    d_values = jnp.diagonal(solve_matrix(vectors, d_a.astype(vectors.dtype) @ vectors))
    return values, d_values
