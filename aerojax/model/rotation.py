"""Finite rotations for the geometrically exact beam (docs/theory.md §14.1).

A node's rotation is stored as its Wiener–Milenković parameters (conformal rotation
vector) ``c = 4 tan(φ/4) n`` for a rotation by φ about the unit axis n: three numbers,
rational in every formula below, smooth through φ = 0 and singular only at φ = 2π, far
outside the range of a wing (Bauchau, *Flexible Multibody Dynamics*, 2011, §13.5).
Compositions and interpolations go through the unit quaternion (Euler parameters)

    e₀ = (16 − cᵀc)/(16 + cᵀc),    e = 8c/(16 + cᵀc),

so no trigonometric function is evaluated except in :func:`rotation_vector`, whose
``atan`` is written so that its derivatives are finite at zero rotation.
"""

from __future__ import annotations

import jax.numpy as jnp
from jaxtyping import Array, Float

Vector = Float[Array, "... 3"]
Quaternion = Float[Array, "... 4"]


def skew(v: Vector) -> Float[Array, "... 3 3"]:
    """ṽ, the matrix with ṽ u = v × u."""
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    zero = jnp.zeros_like(x)
    return jnp.stack([jnp.stack([zero, -z, y], -1), jnp.stack([z, zero, -x], -1),
                      jnp.stack([-y, x, zero], -1)], -2)


def axial(matrix: Float[Array, "... 3 3"]) -> Vector:
    """The vector v of the skew-symmetric part of ``matrix`` (inverse of :func:`skew`)."""
    return 0.5 * jnp.stack([matrix[..., 2, 1] - matrix[..., 1, 2],
                            matrix[..., 0, 2] - matrix[..., 2, 0],
                            matrix[..., 1, 0] - matrix[..., 0, 1]], -1)


def quaternion(c: Vector) -> Quaternion:
    """The unit quaternion (e₀, e) of the Wiener–Milenković parameters ``c``."""
    s = jnp.sum(c * c, axis=-1, keepdims=True)
    return jnp.concatenate([16.0 - s, 8.0 * c], -1) / (16.0 + s)


def parameters(q: Quaternion) -> Vector:
    """The Wiener–Milenković parameters of the unit quaternion ``q`` (e₀ > −1):
    c = 4 e/(1 + e₀), the inverse of :func:`quaternion`."""
    return 4.0 * q[..., 1:] / (1.0 + q[..., :1])


def multiply(p: Quaternion, q: Quaternion) -> Quaternion:
    """The quaternion of the rotation ``p`` followed, in its own frame, by ``q``:
    R(p ⊗ q) = R(p) R(q)."""
    p0, pv = p[..., :1], p[..., 1:]
    q0, qv = q[..., :1], q[..., 1:]
    return jnp.concatenate([p0 * q0 - jnp.sum(pv * qv, -1, keepdims=True),
                            p0 * qv + q0 * pv + jnp.cross(pv, qv)], -1)


def conjugate(q: Quaternion) -> Quaternion:
    """The inverse rotation."""
    return jnp.concatenate([q[..., :1], -q[..., 1:]], -1)


def matrix(q: Quaternion) -> Float[Array, "... 3 3"]:
    """The rotation matrix R = (e₀² − eᵀe) I + 2 e eᵀ + 2 e₀ ẽ of a unit quaternion."""
    e0, e = q[..., 0, None, None], q[..., 1:]
    eye = jnp.eye(3)
    return ((e0**2 - jnp.sum(e * e, -1)[..., None, None]) * eye
            + 2.0 * e[..., :, None] * e[..., None, :] + 2.0 * e0 * skew(e))


def rotation_matrix(c: Vector) -> Float[Array, "... 3 3"]:
    """R(c), the rotation matrix of Wiener–Milenković parameters."""
    return matrix(quaternion(c))


def half(q: Quaternion) -> Quaternion:
    """The quaternion of half the rotation ``q`` (same axis, half the angle; e₀ > −1):
    (1 + e₀, e)/√(2(1 + e₀))."""
    return jnp.concatenate([1.0 + q[..., :1], q[..., 1:]], -1) / jnp.sqrt(
        2.0 * (1.0 + q[..., :1]))


def _atan_ratio(u):
    """atan(√u)/√u for u ≥ 0, with finite derivatives of every order at u = 0 (its
    Taylor series below 1e-8, where the next term is under 1e-32)."""
    small = u < 1e-8
    safe = jnp.where(small, 1.0, u)
    root = jnp.sqrt(safe)
    return jnp.where(small, 1.0 - u / 3.0 + u * u / 5.0, jnp.arctan(root) / root)


def rotation_vector(q: Quaternion) -> Vector:
    """φ n, the rotation vector of a unit quaternion with e₀ > 0 (a rotation below π):
    2 atan(|e|/e₀) e/|e|."""
    e0, e = q[..., :1], q[..., 1:]
    u = jnp.sum(e * e, -1, keepdims=True) / e0**2
    return 2.0 * e / e0 * _atan_ratio(u)
