"""Input validation shared by the wing model, the solvers and the CLI."""

import math

import jax


class AerojaxInputError(ValueError):
    """Bad user input: the message names the parameter, its value and what is allowed."""


def is_concrete(x) -> bool:
    """True when ``x`` is a concrete value (not a tracer inside jit/vmap/grad)."""
    return not isinstance(x, jax.core.Tracer)


def check_scalar(name: str, value, *, positive=False, nonnegative=False, lower=None,
                 upper=None, allowed: str | None = None) -> None:
    """Check one concrete scalar (or array of them); tracers pass unchecked.

    Raises :class:`AerojaxInputError` naming ``name``, the offending value and the range.
    """
    if not is_concrete(value):
        return
    import numpy as np

    arr = np.asarray(value, dtype=float)
    for v in arr.ravel():
        bad = None
        if not math.isfinite(v):
            bad = "a finite number"
        elif positive and not v > 0:
            bad = "> 0"
        elif nonnegative and not v >= 0:
            bad = ">= 0"
        elif lower is not None and not v > lower:
            bad = allowed or f"> {lower}"
        elif upper is not None and not v < upper:
            bad = allowed or f"< {upper}"
        if bad is not None:
            raise AerojaxInputError(f"{name} = {float(v)!r} is not allowed: it must be {bad}")
