"""The linear flap–torsion system of a structural model at one speed in first-order form
(docs/theory.md §6.1): quasi-steady ``x = (q, q̇)`` or Wagner/Jones ``x = (q, q̇, z₁, z₂)``."""

from jaxtyping import Array, Float

from aerojax.aero.models import as_aero
from aerojax.aero.quasi_steady import assemble
from aerojax.model.assembly import ModalSystem, Modes


def linear_system(wing, speed, modes: Modes) -> ModalSystem:
    """Quasi-steady ``M, C(U), K(U)`` of the flap–torsion system (the paper's equations of
    motion) of a structural model (a typical section: ``q = (h, α)``)."""
    return assemble(wing, speed, modes, include_lag=False)


def linear_state_matrix(wing, speed, modes: Modes, aero="quasi_steady") -> Float[Array, "k k"]:
    """State matrix of the flap–torsion system at ``speed`` for an aerodynamic model
    (object or name, :func:`aerojax.aero.models.as_aero`).

    Quasi-steady: ``x = (q, q̇)``, 2n states. Wagner/Jones: augmented states
    ``x = (q, q̇, z₁, z₂)``, 4n states (:mod:`aerojax.aero.wagner`). Theodorsen's C(k) has
    no state matrix (frequency domain; see :mod:`aerojax.linear.pk`).
    """
    return as_aero(aero).state_matrix(wing, speed, modes)
