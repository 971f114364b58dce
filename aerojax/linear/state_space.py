"""The linear flap–torsion system of a wing or typical section at one speed in
first-order form (docs/theory.md §6.1): quasi-steady ``x = (q, q̇)`` or Wagner/Jones
``x = (q, q̇, z₁, z₂)``."""

from jaxtyping import Array, Float

from aerojax.aero.unsteady import quasi_steady_system, split_system
from aerojax.aero.wagner import wagner_state_matrix
from aerojax.core.errors import AerojaxInputError
from aerojax.model.assembly import ModalSystem, Modes, state_matrix
from aerojax.model.wing import Wing


def linear_system(wing: Wing, speed, modes: Modes) -> ModalSystem:
    """Quasi-steady ``M, C(U), K(U)`` of the flap–torsion system (the paper's Eqs. of motion) of a
    :class:`Wing` or :class:`~aerojax.TypicalSection` (``q = (h, α)``)."""
    return quasi_steady_system(wing, speed, modes, include_lag=False)


def linear_state_matrix(wing: Wing, speed, modes: Modes,
                        aero: str = "quasi_steady") -> Float[Array, "k k"]:
    """State matrix of the flap–torsion system at ``speed``.

    ``aero="quasi_steady"`` (strip theory): ``x = (q, q̇)``, 2n states. ``aero="wagner"``:
    Wagner/Jones augmented states ``x = (q, q̇, z₁, z₂)``, 4n states
    (:mod:`aerojax.aero.wagner`). ``wing`` may also be a :class:`~aerojax.TypicalSection`.
    Theodorsen's C(k) has no state matrix (frequency domain; see :mod:`aerojax.linear.pk`).
    """
    if aero == "quasi_steady":
        return state_matrix(linear_system(wing, speed, modes))
    if aero == "wagner":
        return wagner_state_matrix(split_system(wing, speed, modes))
    raise AerojaxInputError(
        f"aero = {aero!r} is not allowed here: a state matrix exists for 'quasi_steady' and "
        "'wagner' (Theodorsen's C(k) is frequency-domain: use the p-k search)")
