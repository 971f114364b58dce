"""Exact derivatives of the stability boundaries by the implicit function theorem.

Two pieces, both ``jax.custom_jvp`` functions whose JVP rules are themselves plain,
differentiable JAX code, so that ``grad``, ``jacfwd``, ``jacrev`` and ``hessian`` of any
order work, under ``jit`` and ``vmap``:

* :func:`eigenpair` — one simple eigenvalue λ of a real matrix ``A`` and its right
  eigenvector ``x`` (normalized so that a fixed entry ``x_j = 1``). Its tangent solves the
  bordered system of the differentiated eigen-equation ``(A − λI)x = 0``, ``e_jᵀx = 1``:

      [[A − λI, −x], [e_jᵀ, 0]] · [ẋ; λ̇] = [−Ȧ x; 0],

  whose λ̇ is the classical ``yᴴȦx / yᴴx`` (y the left eigenvector). JAX's own
  ``jnp.linalg.eig`` cannot be differentiated twice (no eigenvector derivatives).

* :func:`implicit_root` — a root ``y*(p)`` of a condition ``g(y, p) = 0`` found by any
  (non-differentiable) search, scalar or vector. Its tangent is the implicit function
  theorem,

      ẏ* = −(∂g/∂y)⁻¹ (∂g/∂p · ṗ),

  evaluated with ``g`` itself; the search loop is never differentiated. For flutter
  ``g = Re λ_c(A(U, p))`` (the critical eigenvalue crosses the imaginary
  axis), for divergence ``g`` is the divergence determinant, for Theodorsen's p-k
  matched point ``y = (U_F, ω_F)`` and ``g = (Re, Im) det Z(U, ω)``.

Where the search reports no root (status ≠ FOUND) the root has no derivative: its
tangent is NaN — never a silent 0 — and the status field says why.
"""

from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from aerojax.core import dense


@partial(jax.custom_jvp, nondiff_argnums=(0,))
def eigenpair(selector, matrix):
    """The eigenvalue picked by ``selector`` and its right eigenvector, differentiably.

    Args:
        selector: ``eigenvalues -> index`` (e.g. the oscillatory eigenvalue of largest
            real part); piecewise constant, so it fixes the branch being differentiated.
        matrix: real square matrix ``A`` (n × n).

    Returns:
        ``(λ, x)``: complex eigenvalue and eigenvector, ``x`` scaled so that its entry of
        largest modulus equals 1 (a gauge that stays fixed under differentiation).
    """
    values, vectors = dense.eig(matrix)
    k = selector(values)
    x = vectors[:, k]
    return values[k], x / x[jnp.argmax(jnp.abs(x))]


@eigenpair.defjvp
def _eigenpair_jvp(selector, primals, tangents):
    (matrix,), (d_matrix,) = primals, tangents
    lam, x = eigenpair(selector, matrix)
    d_lam, d_x = _bordered_tangent(matrix, d_matrix, lam, x, dense.solve)
    return (lam, x), (d_lam, d_x)


def _bordered(matrix, lam, x):
    """``[[A − λI, −x], [e_jᵀ, 0]]``: the Jacobian of ``((A − λI)x, x_j − 1)`` in (x, λ),
    ``j`` the entry of largest modulus (the normalization gauge)."""
    n = matrix.shape[0]
    j = jnp.argmax(jnp.abs(jax.lax.stop_gradient(x)))
    e_j = jax.nn.one_hot(j, n, dtype=matrix.dtype)
    return jnp.block([
        [matrix - lam * jnp.eye(n, dtype=matrix.dtype), -x[:, None]],
        [e_j[None, :].astype(x.dtype), jnp.zeros((1, 1), x.dtype)],
    ])


def _bordered_tangent(matrix, d_matrix, lam, x, solve):
    """``(λ̇, ẋ)``: the bordered system of the differentiated eigen-equation."""
    rhs = jnp.concatenate([-(d_matrix @ x), jnp.zeros(1, x.dtype)])
    sol = solve(_bordered(matrix, lam, x), rhs)
    return sol[-1], sol[:-1]


@jax.custom_jvp
def eigenpair_near(matrix, shift):
    """The eigenvalue of ``matrix`` nearest ``shift`` and its right eigenvector (entry of
    largest modulus = 1), by inverse iteration — pure JAX (:mod:`aerojax.core.dense`), no
    LAPACK. ``shift`` must be closer to the wanted eigenvalue than to any other (e.g.
    ``iω`` from the Routh auxiliary polynomial at a flutter crossing); it selects the
    branch and carries no derivative."""
    n = matrix.shape[0]
    shift = jax.lax.stop_gradient(shift)
    x = jnp.ones(n, dtype=jnp.complex128)
    # two rounds: inverse iteration at the given shift, then at the eigenvalue it gives
    # (the shift may be off by more than rounding, e.g. from a nearly degenerate Routh
    # auxiliary row); a tiny offset keeps A − σI invertible when σ is exact. The
    # convergence factor per iteration is |λ − σ|/|λ' − σ|.
    # (loops, not unrolled: one factorization and one solve in the compiled program)
    def solve_step(_, carry):
        factors, x = carry
        x = dense.lu_solve(factors, x)
        return factors, x / x[jnp.argmax(jnp.abs(x))]

    def round_(_, carry):
        shift, x = carry
        sigma = shift + 1e-10 * (1 + 1j) * jnp.maximum(jnp.abs(shift), 1.0)
        factors = dense.lu_factor(matrix - sigma * jnp.eye(n, dtype=jnp.complex128))
        _, x = jax.lax.fori_loop(0, 3, solve_step, (factors, x))
        return (matrix @ x)[jnp.argmax(jnp.abs(x))], x

    shift, x = jax.lax.fori_loop(0, 2, round_, (shift + 0j, x))
    return shift, x  # λ = (A x)_j with x_j = 1


@eigenpair_near.defjvp
def _eigenpair_near_jvp(primals, tangents):
    (matrix, shift), (d_matrix, _) = primals, tangents
    lam, x = eigenpair_near(matrix, shift)
    d_lam, d_x = _bordered_tangent(matrix, d_matrix, lam, x, dense.solve)
    return (lam, x), (d_lam, d_x)


def _float0_like(x):
    return np.zeros(jnp.shape(x), dtype=jax.dtypes.float0)


@partial(jax.custom_jvp, nondiff_argnums=(0, 1))
def implicit_root(search, condition, params):
    """``(y*, status, *aux)`` from ``search(params)``, differentiable by the implicit
    function theorem on ``condition(y*, params, *aux) = 0``: the one rule for every
    boundary of aerojax — a scalar root (flutter or divergence speed) or a vector one (the
    p-k matched point ``(U_F, ω_F)``).

    Args:
        search: ``params -> (y, status, *aux)``; any jit-traceable procedure (never
            differentiated). ``y`` is a scalar or a 1-D array; ``status == 0`` means the
            root was found; ``aux`` (e.g. a crossing frequency or a mode shape) is passed
            through with zero tangent.
        condition: ``(y, params, *aux) -> residual`` of ``y``'s shape, differentiable in
            ``y`` and ``params``, zero at the root with a nonsingular ``∂condition/∂y`` (a
            transversal crossing); it receives the search's ``aux`` (e.g. to pick the
            branch).
        params: a PyTree of parameters (e.g. a :class:`~aerojax.Wing`). Traced values
            must enter through ``params``, never by closure (functions capture nothing).

    Returns:
        ``(y, status, *aux)``; ``y``'s tangent is NaN where ``status != 0``.
    """
    return search(params)


@implicit_root.defjvp
def _implicit_root_jvp(search, condition, primals, tangents):
    (params,), (d_params,) = primals, tangents
    # Re-enter through the custom_jvp so that higher derivatives of this rule recurse.
    y, status, *aux = implicit_root(search, condition, params)
    found = status == 0  # y is finite even when not found (the search's last iterate)
    _, d_p = jax.jvp(lambda p: condition(y, p, *aux), (params,), (d_params,))
    # Linear in the tangents (so it transposes for reverse mode): × 1 where found, × NaN
    # where not, so that grad and jvp alike report "no derivative".
    nan_unless_found = jnp.where(found, 1.0, jnp.nan)
    if jnp.ndim(y) == 0:  # a scalar root: ∂g/∂U by one forward pass, then a division
        _, d_u = jax.jvp(lambda s: condition(s, params, *aux), (y,), (jnp.ones_like(y),))
        d_y = -d_p / jnp.where(found, d_u, jnp.ones_like(d_u)) * nan_unless_found
    else:
        jac = jax.jacfwd(lambda v: condition(v, params, *aux))(y)
        jac = jnp.where(found, jac, jnp.eye(jnp.shape(y)[0]))
        d_y = -dense.solve(jac, d_p) * nan_unless_found
    return (y, status, *aux), (d_y, _float0_like(status),
                               *(jnp.zeros_like(a) for a in aux))


@jax.custom_jvp
def nan_tangent_unless(keep, x):
    """``x`` unchanged, with its tangent NaN where ``keep`` is False (a root that a later
    check rejected has no derivative)."""
    return x


@nan_tangent_unless.defjvp
def _nan_tangent_unless_jvp(primals, tangents):
    keep, x = primals
    return x, tangents[1] * jnp.where(keep, 1.0, jnp.nan)
