"""Results and statuses of the flutter and divergence searches (docs/theory.md §6.2)."""

import math

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Complex, Float, Int

from aerojax.core.status import Status

__all__ = ["DivergenceResult", "FlutterResult", "Status", "status_label"]


#: Readable name of an integer :class:`Status` code.
status_label = Status.label_of


class FlutterResult(eqx.Module):
    """Flutter boundary of a wing (the paper's §3.1).

    Attributes:
        speed: flutter speed U_F [m/s]; inf unless ``status == FOUND``.
        frequency: flutter frequency ω_F = Im λ [rad/s] (nan unless found).
        reduced_frequency: k_F = ω_F b / U_F [-] (nan unless found).
        eigenvalue: the critical eigenvalue λ at U_F [1/s].
        eigenvector: its modal shape (W, Θ) normalized to unit largest entry, real there.
        status: a :class:`Status` code (int array; vmapped results carry one each).
        u_max: the upper end of the search [m/s].
        static_tip: the static tip deflection at U_F — (flap w [m, down], twist θ [rad],
            lag v [m]) of the equilibrium the wing is linearized about (zero for the
            straight wing; with ``loads``, docs/theory.md §13.3).
    """

    speed: Float[Array, "..."]
    frequency: Float[Array, "..."]
    eigenvalue: Complex[Array, "..."]
    eigenvector: Complex[Array, "... n"]
    status: Int[Array, "..."]
    u_max: Float[Array, "..."]
    reduced_frequency: Float[Array, "..."] = math.nan
    static_tip: Float[Array, "... 3"] = eqx.field(default_factory=lambda: jnp.zeros(3))

    @property
    def frequency_hz(self) -> Float[Array, "..."]:
        """Flutter frequency [Hz]."""
        return self.frequency / (2 * jnp.pi)

    @property
    def found(self) -> Array:
        return self.status == Status.FOUND

    @property
    def static_tip_deflection(self) -> Float[Array, "..."]:
        """Static tip deflection at U_F, positive up [m]."""
        return -self.static_tip[..., 0]

    @property
    def static_tip_twist(self) -> Float[Array, "..."]:
        """Static elastic tip twist at U_F, nose up [rad]."""
        return self.static_tip[..., 1]


class DivergenceResult(eqx.Module):
    """Static divergence boundary: the lowest U with det K(U) = 0.

    Attributes: ``speed`` [m/s] (inf unless found), ``status`` (:class:`Status`), ``u_max``.
    """

    speed: Float[Array, "..."]
    status: Int[Array, "..."]
    u_max: Float[Array, "..."]

    @property
    def found(self) -> Array:
        return self.status == Status.FOUND
