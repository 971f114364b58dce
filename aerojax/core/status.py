"""aerojax's result statuses: integer codes that travel through jit/vmap, one family
(:class:`StatusCode`) whose members carry their readable ``label`` and ``message`` (the
one place statuses are explained); the stability searches' :class:`Status` here (the root
finder of this floor reports it); the time-domain statuses with their solvers
(:mod:`aerojax.nonlinear.response`, :mod:`aerojax.nonlinear.lco`)."""

import enum


class StatusCode(enum.IntEnum):
    """An integer status with a readable lower-case ``label`` and a ``message``.

    Members are declared as ``NAME = code, "what it means"``.
    """

    def __new__(cls, value: int, message: str = ""):
        member = int.__new__(cls, value)
        member._value_ = value
        member.message = message
        return member

    @property
    def label(self) -> str:
        return self.name.lower()

    @classmethod
    def label_of(cls, code) -> str:
        """The label of an integer code (a concrete scalar array or int)."""
        return cls(int(code)).label


class Status(StatusCode):
    """Outcome of a stability search."""

    FOUND = 0, "the boundary was found and refined to tolerance"
    NOT_FOUND = 1, "stable over the whole search range (0, u_max]"
    UNSTABLE_AT_START = 2, "already unstable at the lowest searched speed"
    NOT_CONVERGED = 3, ("bracketed but not refined to rtol, or the fast search could not "
                        "certify its answer (aerojax.flutter then falls back to the grid)")
    INVALID_INPUT = 4, "a traced parameter (inside jit/vmap) is non-finite or out of range"
