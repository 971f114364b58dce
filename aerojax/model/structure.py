"""What every structural model gives the solvers (docs/architecture.md).

A structural model is an equinox Module of section data that the aerodynamics and the
solvers read through one interface, :class:`StructuralModel`: its coordinate layout for
requested mode counts, its structural mass, damping and stiffness, the Galerkin projection
of a strip operator on its coordinates, its nonlinear potential and force, its reference
length, its default disturbance and runaway threshold. The solvers never ask which model
they hold; a new model (e.g. a wing with spanwise-varying properties) is one more
implementation. Every model also carries the strip's aerodynamic data, read by
:mod:`aerojax.aero`: ``semichord`` b [m], ``a_h``, ``rho`` [kg/m³], ``pitch_rate_moment``
and ``name``, and a speed scale ``reference_speed()`` [m/s] that sizes the searches.

:class:`ModelDescription` is the wider family the public functions accept: a structural
model, or a description that converts to one (:class:`~aerojax.NondimensionalWing`).
"""

from __future__ import annotations

import abc
from typing import ClassVar, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from aerojax.core.errors import AerojaxInputError, Validated
from aerojax.model.assembly import ModalSystem, Modes


class StripParts(NamedTuple):
    """The span as G parts of constant section (docs/theory.md §3.3, §11.1): part g has
    semichord ``semichord[g]`` [m] and elastic axis ``a_h[g]`` [semi-chords]; ``project``
    maps strip operators on (w, θ) per unit span, one per part, shape (G, 2, 2), to the
    flap–torsion coordinates integrated over each part, shape (G, n, n)."""

    semichord: Float[Array, " g"]
    a_h: Float[Array, " g"]
    project: object


class ModelDescription(Validated):
    """Anything the public functions accept as a wing: it converts to a
    :class:`StructuralModel` by :meth:`to_model`."""

    @abc.abstractmethod
    def to_model(self) -> StructuralModel:
        """The dimensional structural model this describes."""


class StructuralModel(ModelDescription):
    """The interface of a structural model (docs/architecture.md).

    ``modes`` below is the coordinate layout returned by :meth:`layout` (a
    :class:`~aerojax.Modes`, whose methods give the fields' shapes along the span).
    """

    #: Default runaway threshold of the time integration: |deflection|/reference_length
    #: and |rotation| [rad] (docs/theory.md §7).
    runaway_limit: ClassVar[float]

    def to_model(self) -> StructuralModel:
        return self

    @abc.abstractmethod
    def layout(self, modes) -> Modes:
        """The validated coordinate layout for the requested mode counts ``modes``."""

    @property
    @abc.abstractmethod
    def reference_length(self) -> Float[Array, ""]:
        """The length that scales deflections in the runaway and decay tests [m]."""

    @abc.abstractmethod
    def structural_system(self, modes, *, include_lag: bool = True) -> ModalSystem:
        """Structural ``M, C, K`` on the coordinates (``include_lag=False``: the
        flap–torsion block, which the linear aerodynamics couple)."""

    @abc.abstractmethod
    def strip_projection(self, modes):
        """The function projecting a 2×2 strip operator on (w, θ), the same along the
        span, onto the flap–torsion coordinates (docs/theory.md §3.3)."""

    @property
    def strip_count(self) -> int:
        """How many parts :meth:`strips` returns (static): one where the
        section is the same along the span."""
        return 1

    def strips(self, modes) -> StripParts:
        """The span as :attr:`strip_count` parts of constant section
        (:class:`StripParts`); by default one, the model's ``semichord`` and ``a_h`` with
        :meth:`strip_projection`."""
        project = self.strip_projection(modes)
        return StripParts(jnp.reshape(self.semichord, (1,)), jnp.reshape(self.a_h, (1,)),
                          lambda sections: project(sections[0])[None])

    def weight(self, modes) -> Float[Array, "2 n"]:
        """Generalized weight per unit acceleration [kg]: row 0 the virtual work, per unit
        of each coordinate, of a unit acceleration of gravity along +w (down), row 1 along
        +v (aft) (docs/theory.md §13.1). Models without one refuse static loads."""
        raise AerojaxInputError(
            f"loads = ... are not allowed for {self.name}: its structural model gives no "
            "weight (static loads need StructuralModel.weight and line_loads)")

    def line_loads(self, modes):
        """The function projecting strip loads per unit span, one row per part of
        :meth:`strips`, shape (G, 2): force along +w [N/m] and nose-up moment [N·m/m],
        onto all the coordinates, shape (n,) (docs/theory.md §13.1)."""
        raise AerojaxInputError(
            f"loads = ... are not allowed for {self.name}: its structural model gives no "
            "projection of strip loads (StructuralModel.line_loads)")

    @abc.abstractmethod
    def nonlinear_potential(self, q: Float[Array, " n"], modes) -> Float[Array, ""]:
        """``V_nl(q)``, the structural potential beyond the linear stiffness [J]."""

    def nonlinear_force(self, q: Float[Array, " n"], modes) -> Float[Array, " n"]:
        """``f_nl(q) = ∂V_nl/∂q``, the structural force beyond the linear stiffness."""
        return jax.grad(lambda q_: self.nonlinear_potential(q_, modes))(q)

    @abc.abstractmethod
    def rest_state(self, modes) -> Float[Array, " 2n"]:
        """The default initial state ``(q, q̇)`` of a time integration."""

    def prepared(self, modes) -> StructuralModel:
        """The model with whatever its Galerkin functions cost computed once, for a
        solver's loops (by default itself)."""
        return self

    def section_geometry(self, xi) -> tuple[Float[Array, " k"], Float[Array, " k"]]:
        """``(semichord b [m], elastic axis a_h)`` at the span fractions ``xi``: by default
        the model's one section."""
        ones = jnp.ones(jnp.shape(xi))
        return self.semichord * ones, self.a_h * ones

    def field_shapes(self, modes, xi) -> Float[Array, "3 k n"]:
        """``S[f, s, :] @ q`` is field f (flap [m], twist [rad], lag [m]) at the span
        fractions ``xi``: by default the layout's (:meth:`Modes.field_shapes`)."""
        return modes.field_shapes(xi)

    def tip_shapes(self, modes) -> Float[Array, "3 n"]:
        """Rows mapping ``q`` to the tip flap [m], twist [rad] and lag [m]."""
        return self.field_shapes(modes, np.ones(1))[:, 0, :]


def as_model(model) -> StructuralModel:
    """The structural model of ``model`` (a :class:`StructuralModel` or a
    :class:`ModelDescription`); a clear error for anything else."""
    if isinstance(model, ModelDescription):
        return model.to_model()
    raise AerojaxInputError(
        f"wing = {model!r} is not allowed: it must be an aerojax.Wing, "
        "aerojax.NondimensionalWing or aerojax.TypicalSection")


def model_and_layout(model, modes) -> tuple[StructuralModel, Modes]:
    """``(structural model, its validated coordinate layout)`` of a public call's
    ``(wing, modes)`` arguments."""
    model = as_model(model)
    return model, model.layout(modes)


def structural_system(model, modes=(4, 2, 2), *, include_lag: bool = True) -> ModalSystem:
    """Structural mass, damping and stiffness of any structural model (docs/theory.md §3.4)."""
    model, modes = model_and_layout(model, modes)
    return model.structural_system(modes, include_lag=include_lag)


def nonlinear_potential(model, q: Float[Array, " n"], modes=(4, 2, 2)) -> Float[Array, ""]:
    """``V_nl(q)`` of any structural model: the Hodges–Dowell potential of a wing
    (docs/theory.md §3.5) [J], the cubic pitch potential of a section [J/m]."""
    model, modes = model_and_layout(model, modes)
    return model.nonlinear_potential(q, modes)


def nonlinear_force(model, q: Float[Array, " n"], modes=(4, 2, 2)) -> Float[Array, " n"]:
    """``f_nl(q) = ∂V_nl/∂q`` of any structural model (docs/theory.md §1.4, §3.5)."""
    model, modes = model_and_layout(model, modes)
    return model.nonlinear_force(q, modes)
