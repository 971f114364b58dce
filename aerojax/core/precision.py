"""The float64 guarantee.

Flutter is the crossing of an eigenvalue's real part through zero, and high-order
clamped–free mode shapes cancel large exponentials: both need double precision.
Importing :mod:`aerojax` therefore switches JAX to 64-bit mode
(``jax_enable_x64 = True``), and every public entry point calls :func:`require_x64`,
which refuses to run — with a clear message — if that setting was turned off again.
All arrays aerojax creates are float64 (complex128 for eigen-data); float32 inputs are
promoted to float64 on entry, never computed in single precision.
"""

import jax

jax.config.update("jax_enable_x64", True)


class PrecisionError(RuntimeError):
    """Raised when JAX's 64-bit mode has been disabled after importing aerojax."""


def require_x64() -> None:
    """Raise :class:`PrecisionError` unless JAX runs in 64-bit mode."""
    if not jax.config.jax_enable_x64:
        raise PrecisionError(
            "aerojax needs float64: jax_enable_x64 is False. aerojax enables it on import; "
            "do not set jax.config.update('jax_enable_x64', False) while using aerojax."
        )
