"""The aerodynamic models as objects (docs/theory.md §5), in the style of diffrax's
solvers: ``aerojax.flutter(wing, aero=aerojax.Wagner())``.

Each model is an equinox Module with static fields only (it is a static argument of the
jitted searches) and answers what the solvers ask: the circulatory lift-deficiency factor
of harmonic motion ``C(k)`` (the p-k and matched-point equations, docs/theory.md §6.4), a
linear first-order state matrix where one exists (the eigenvalue searches), and the
first-order equations of motion where the model lives in the time domain (simulate, LCO).
The public functions also take the names ``"quasi_steady"``, ``"theodorsen"`` and
``"wagner"``, mapped to the objects by :func:`as_aero` — the one place that reads them.
"""

from __future__ import annotations

import abc
from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Complex, Float

from aerojax.aero import quasi_steady, wagner
from aerojax.aero.theodorsen import (
    JONES_EPS,
    JONES_PSI,
    jones_approximation,
    theodorsen,
    theodorsen_either,
    theodorsen_laplace,
)
from aerojax.aero.unsteady import harmonic_assembly
from aerojax.core.errors import AerojaxInputError
from aerojax.model.assembly import state_matrix


class AerodynamicModel(eqx.Module):
    """Base of the aerodynamic models.

    Class attributes:
        name: the string the API and the CLI accept for it.
        label: a title for figures and tables.
        lag_states: aerodynamic states per flap–torsion coordinate in the first-order
            form (0: none).
        polynomial_in_speed: the quasi-steady flutter determinant is a polynomial in U,
            which the Routh search needs (docs/theory.md §6.3).
        has_state_matrix: the linear model has a finite first-order form (eigenvalues).
        time_domain: the model integrates in time (simulate, LCO).
    """

    name: ClassVar[str]
    label: ClassVar[str]
    lag_states: ClassVar[int] = 0
    polynomial_in_speed: ClassVar[bool] = False
    has_state_matrix: ClassVar[bool] = True
    time_domain: ClassVar[bool] = True

    @abc.abstractmethod
    def lift_deficiency(self, k: Float[Array, ...]) -> Complex[Array, ...]:
        """The circulatory factor 𝒞(k) of harmonic motion at reduced frequency k = ωb/U."""

    def laplace_deficiency(self, s: Float[Array, ...]) -> Float[Array, ...]:
        """𝒞 continued to a real Laplace variable ``s = pb/U ≥ 0`` (k = −is; real): the
        factor of the divergence-type roots p > 0 (docs/theory.md §6.9); only the root
        count (:mod:`aerojax.linear.root_count`) asks for it."""
        raise AerojaxInputError(
            f"aero = {self.name!r} has no continuation of its lift deficiency to real "
            "Laplace variables (laplace_deficiency): the root count needs one")

    def deficiency_on(self, x: Float[Array, ...], real) -> Complex[Array, ...]:
        """:meth:`laplace_deficiency` of x where ``real`` (a boolean array), else
        :meth:`lift_deficiency`: both axes of the root count in one call."""
        return jnp.where(real, self.laplace_deficiency(x) + 0j, self.lift_deficiency(x))

    def assembled_state(self, model, modes):
        """``state(U)``: :meth:`state_matrix` of ``model`` at any speed, from what is
        assembled once here (the searches call it at every speed they visit)."""
        return lambda speed: self.state_matrix(model, speed, modes)

    def state_matrix(self, model, speed, modes) -> Float[Array, "k k"]:
        """First-order matrix of the linear flap–torsion system at ``speed`` [m/s]."""
        raise AerojaxInputError(
            f"aero = {self.name!r} is not allowed here: a state matrix exists for "
            "'quasi_steady' and 'wagner' (Theodorsen's C(k) is frequency-domain: use the "
            "p-k search)")

    def state_size(self, model, modes) -> int:
        """Length of the time-domain state ``y = (q, q̇[, lag states])`` on all coordinates:
        2N plus :attr:`lag_states` per flap–torsion coordinate and strip part."""
        layout = model.layout(modes)
        return 2 * layout.total + self.lag_states * model.strip_count * layout.linear

    def first_order_rhs(self, model, speed, modes, *, nonlinear: bool = True, force=None):
        """``(f(t, y), N)``: the time-domain equations of motion on all N coordinates, with
        a constant generalized force ``force`` (static loads) where given."""
        raise AerojaxInputError(
            f"aero = {self.name!r} is not allowed for time integration (C(k) is a "
            "frequency-domain model): use 'wagner', its time-domain counterpart")


class QuasiSteady(AerodynamicModel):
    """Quasi-steady strip theory, 𝒞 = 1 (docs/theory.md §5.1; the paper's model)."""

    name: ClassVar[str] = "quasi_steady"
    label: ClassVar[str] = "quasi-steady"
    polynomial_in_speed: ClassVar[bool] = True

    def lift_deficiency(self, k):
        return jnp.ones_like(k) + 0j

    def laplace_deficiency(self, s):
        return jnp.ones_like(s)

    def assembled_state(self, model, modes):
        system = quasi_steady.quasi_steady_assembly(model, modes, include_lag=False)
        return lambda speed: state_matrix(system.at(speed))

    def state_matrix(self, model, speed, modes):
        return self.assembled_state(model, modes)(speed)

    def first_order_rhs(self, model, speed, modes, *, nonlinear: bool = True, force=None):
        return quasi_steady.first_order_rhs(model, speed, modes, nonlinear=nonlinear,
                                            force=force)


class Theodorsen(AerodynamicModel):
    """Theodorsen's exact C(k) for harmonic motion (docs/theory.md §5.3): frequency domain
    only — flutter by the p-k search refined to the matched point."""

    name: ClassVar[str] = "theodorsen"
    label: ClassVar[str] = "Theodorsen C(k) (p-k)"

    has_state_matrix: ClassVar[bool] = False
    time_domain: ClassVar[bool] = False

    def lift_deficiency(self, k):
        return theodorsen(k)

    def laplace_deficiency(self, s):
        return theodorsen_laplace(s)

    def deficiency_on(self, x, real):
        return theodorsen_either(x, real)


def _coefficients(name: str, value) -> tuple[float, float]:
    """Two finite positive floats (an indicial coefficient pair), or a clear error."""
    try:
        pair = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        pair = ()
    if len(pair) != 2 or not all(np.isfinite(pair)) or min(pair) <= 0:
        raise AerojaxInputError(
            f"{name} = {value!r} is not allowed: it must be two finite positive numbers")
    return pair


class Wagner(AerodynamicModel):
    """Wagner's indicial lift in a two-lag exponential approximation, as augmented states
    (docs/theory.md §5.4): ``φ(s) = 1 − ψ₁e^{−ε₁s} − ψ₂e^{−ε₂s}``, s = Ut/b.

    Attributes:
        psi: (ψ₁, ψ₂), default R.T. Jones' (0.165, 0.335); ψ₁ + ψ₂ < 1.
        eps: (ε₁, ε₂), default (0.0455, 0.3).
    """

    psi: tuple[float, float] = eqx.field(
        static=True, default=JONES_PSI, converter=lambda v: _coefficients("psi", v))
    eps: tuple[float, float] = eqx.field(
        static=True, default=JONES_EPS, converter=lambda v: _coefficients("eps", v))

    name: ClassVar[str] = "wagner"
    label: ClassVar[str] = "Wagner / Jones (state space)"
    lag_states: ClassVar[int] = 2

    def __check_init__(self):
        if sum(self.psi) >= 1:
            raise AerojaxInputError(
                f"psi = {self.psi!r} is not allowed: ψ₁ + ψ₂ = {sum(self.psi)!r} must be < 1 "
                "(φ(0) = 1 − ψ₁ − ψ₂ > 0)")

    def lift_deficiency(self, k):
        return jones_approximation(k, self.psi, self.eps)

    def laplace_deficiency(self, s):
        return 1.0 - sum(p * s / (s + e) for p, e in zip(self.psi, self.eps))

    def split_state_matrix(self, split) -> Float[Array, "k k"]:
        """The state matrix of a :class:`~aerojax.aero.unsteady.SplitSystem`."""
        return wagner.wagner_state_matrix(split, self.psi, self.eps)

    def assembled_state(self, model, modes):
        system = harmonic_assembly(model, modes)
        return lambda speed: self.split_state_matrix(system.at(speed))

    def state_matrix(self, model, speed, modes):
        return self.assembled_state(model, modes)(speed)

    def first_order_rhs(self, model, speed, modes, *, nonlinear: bool = True, force=None):
        return wagner.first_order_rhs(model, speed, modes, nonlinear=nonlinear,
                                      psi=self.psi, eps=self.eps, force=force)


#: The names the API and the CLI accept, and the model each stands for.
AERO_MODELS = {cls.name: cls for cls in (QuasiSteady, Theodorsen, Wagner)}


def as_aero(aero) -> AerodynamicModel:
    """An aerodynamic model from its object or its name (the one place that reads names)."""
    if isinstance(aero, AerodynamicModel):
        return aero
    if isinstance(aero, str) and aero in AERO_MODELS:
        return AERO_MODELS[aero]()
    raise AerojaxInputError(
        f"aero = {aero!r} is not allowed: it must be one of {', '.join(AERO_MODELS)} or an "
        "aerodynamic model (aerojax.QuasiSteady(), aerojax.Theodorsen(), aerojax.Wagner())")


def as_time_domain_aero(aero) -> AerodynamicModel:
    """:func:`as_aero`, refused for a frequency-domain model (Theodorsen's C(k))."""
    aero = as_aero(aero)
    if not aero.time_domain:
        aero.first_order_rhs(None, 0.0, None)  # raises the model's own explanation
    return aero
