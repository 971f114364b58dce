"""Input validation shared by the wing model, the solvers and the CLI.

Structural models declare their constraints once, as a table of :class:`Bound` per field
and :class:`Coupled` rules between fields; :class:`Validated` applies the table both as
the constructor's concrete check (raising :class:`AerojaxInputError`) and as the traced
mask :meth:`Validated.invalid_input`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from functools import partial
from typing import ClassVar

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Bool

from aerojax.core.precision import require_x64


class AerojaxInputError(ValueError):
    """Bad user input: the message names the parameter, its value and what is allowed."""


def is_concrete(x) -> bool:
    """True when ``x`` is a concrete value (not a tracer inside jit/vmap/grad)."""
    return not isinstance(x, jax.core.Tracer)


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def real_array(name: str, value) -> np.ndarray:
    """``value`` as a float64 numpy array, if it is a real number or an array of them.

    Strings (even numeric ones), booleans, ``None``, containers of other things and
    complex numbers raise :class:`AerojaxInputError` naming ``name``.
    """
    bad = isinstance(value, (str, bytes, bool, np.bool_, dict, set)) or value is None
    if not bad:
        try:
            arr = np.asarray(value)
        except Exception:  # noqa: BLE001 - ragged lists and other objects are refused
            bad = True
        else:
            bad = arr.dtype.kind not in "iuf"
    if bad:
        raise AerojaxInputError(
            f"{name} = {_short(value)} is not allowed: it must be a real number "
            "(or an array of them)")
    return arr.astype(np.float64)


@dataclasses.dataclass(frozen=True)
class Bound:
    """The allowed values of one number: finite, above ``lower`` (or at it when
    ``closed``) and below ``upper``; ``text`` says so in messages. ``neutral`` is an
    allowed value that stands in for a bad one where a solver must keep running."""

    lower: float | None = None
    upper: float | None = None
    closed: bool = False
    text: str = "a finite number"
    neutral: float = 0.0

    def holds(self, x, xp=np):
        """Elementwise truth of the rule (``xp`` = numpy or jax.numpy)."""
        ok = xp.isfinite(x)
        if self.lower is not None:
            ok = ok & ((x >= self.lower) if self.closed else (x > self.lower))
        if self.upper is not None:
            ok = ok & (x < self.upper)
        return ok

    def check(self, name: str, value, *, scalar: bool = False) -> None:
        """Raise naming ``name`` and the first offending element (tracers pass); with
        ``scalar`` also for an array (concrete or traced) that is not a single number."""
        arr = real_array(name, value) if is_concrete(value) else value
        if scalar and jnp.ndim(arr) != 0:
            raise AerojaxInputError(
                f"{name} = {_short(value)} (shape {jnp.shape(arr)}) is not allowed: it "
                "must be a single number (jax.vmap over a batch)")
        if not is_concrete(value):
            return
        bad = ~self.holds(arr)
        if bad.any():
            v = float(arr[bad].ravel()[0]) if arr.ndim else float(arr)
            text = self.text if np.isfinite(v) else "a finite number"
            where = "" if arr.ndim == 0 else f" (an element of an array of shape {arr.shape})"
            raise AerojaxInputError(f"{name} = {v!r}{where} is not allowed: it must be {text}")


FINITE = Bound()
POSITIVE = Bound(0.0, text="> 0", neutral=1.0)
NONNEGATIVE = Bound(0.0, closed=True, text=">= 0")
INSIDE_UNIT = Bound(-1.0, 1.0, text="inside (-1, 1)")


def scalar_bound(*, positive=False, nonnegative=False, lower=None, upper=None,
                 allowed: str | None = None) -> Bound:
    """The :class:`Bound` of :func:`check_scalar`'s keywords."""
    if positive or nonnegative:
        lower = 0.0
    parts = [">= 0" if nonnegative else f"> {lower}" if lower is not None else None,
             f"< {upper}" if upper is not None else None]
    text = allowed or " and ".join(p for p in parts if p) or "a finite number"
    return Bound(lower, upper, closed=nonnegative, text=text,
                 neutral=1.0 if positive else 0.0)


def check_scalar(name: str, value, *, positive=False, nonnegative=False, lower=None,
                 upper=None, allowed: str | None = None, scalar: bool = False) -> None:
    """Check one concrete real number (or array of them); tracers pass unchecked.

    Raises :class:`AerojaxInputError` naming ``name``, the offending value and the range;
    with ``scalar`` also for an array (concrete or traced) that is not a single number.
    """
    scalar_bound(positive=positive, nonnegative=nonnegative, lower=lower, upper=upper,
                 allowed=allowed).check(name, value, scalar=scalar)


def check_static_number(name: str, value, *, integer: bool = False, minimum=None) -> None:
    """Check a concrete Python number that sets array sizes or loop counts: a float > 0
    (or, with ``integer``, an int ≥ ``minimum``); bools, strings and arrays are refused."""
    if integer:
        ok = (isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
              and (minimum is None or value >= minimum))
        what = f"an integer >= {minimum}" if minimum is not None else "an integer"
    else:
        ok = (isinstance(value, (int, float, np.integer, np.floating))
              and not isinstance(value, (bool, np.bool_)) and np.isfinite(value) and value > 0)
        what = "a positive number (a Python float: it sets array sizes)"
    if not ok:
        raise AerojaxInputError(f"{name} = {_short(value)} is not allowed: it must be {what}")


@dataclasses.dataclass(frozen=True)
class Coupled:
    """A rule between fields: ``holds(*values)`` elementwise, with numpy or jax arrays.

    ``blame`` is the field reported by :meth:`Validated.invalid_fields`; ``message``
    gets the offending scalar values (in ``fields`` order) and returns the error text.
    """

    fields: tuple[str, ...]
    holds: Callable
    blame: str
    message: Callable[..., str]


@partial(jax.jit, static_argnames="bounds")
def _any_invalid(model, values, bounds):
    bad = jnp.any(model.invalid_input())
    for value, bound in zip(values, bounds):
        bad = bad | jnp.any(~bound.holds(value, jnp))
    return bad


def any_invalid(model, *checks: tuple[object, Bound]) -> Bool[Array, ""]:
    """True when ``model.invalid_input()`` is True anywhere or a ``(value, bound)`` of
    ``checks`` fails: the traced counterpart of the concrete argument checks."""
    values = tuple(jnp.asarray(v, dtype=jnp.float64) for v, _ in checks)
    return _any_invalid(model, values, tuple(b for _, b in checks))


class _Refused:
    """A field value a converter refused; reported by the constructor's check."""

    def __init__(self, value):
        self.value = value

    def __repr__(self):
        return _short(self.value)


class Label(str):
    """A wing's name: shown in reports, invisible to compilation caches.

    It is static PyTree metadata, and all labels compare equal to each other as such, so
    wings that differ only by name share compiled code (and can be stacked for ``vmap``).
    Against a plain ``str`` it compares as a string.
    """

    __slots__ = ()

    def __eq__(self, other):
        return isinstance(other, Label) or str.__eq__(self, other)

    def __ne__(self, other):
        return not self.__eq__(other)

    def __hash__(self):
        return 0


def to_flag(x):
    """Field converter for a static switch: a ``bool``, or a marker for the check."""
    return bool(x) if isinstance(x, (bool, np.bool_)) else _Refused(x)


def to_label(x):
    """Field converter for a name: a :class:`Label`, or a marker for the check."""
    return Label(x) if isinstance(x, str) else _Refused(x)


def to_f64(x):
    """Field converter: a float64 array, or a marker for the check to report."""
    if not is_concrete(x):
        return jnp.asarray(x, dtype=jnp.float64)
    if isinstance(x, jax.Array) and jnp.issubdtype(x.dtype, jnp.number) \
            and not jnp.issubdtype(x.dtype, jnp.complexfloating) and x.dtype != jnp.bool_:
        return jnp.asarray(x, dtype=jnp.float64)
    try:
        return jnp.asarray(real_array("", x))
    except AerojaxInputError:
        return _Refused(x)


class Validated(eqx.Module):
    """Base of the structural models: checks the fields against the class's ``RULES``
    (field name → :class:`Bound`) and ``COUPLED`` (:class:`Coupled` rules); the static
    fields ``pitch_rate_moment`` and ``name`` must be a bool and a string."""

    RULES: ClassVar[dict[str, Bound]] = {}
    COUPLED: ClassVar[tuple[Coupled, ...]] = ()

    def __check_init__(self):
        require_x64()
        for name, kind in (("pitch_rate_moment", "a bool (True or False)"),
                           ("name", "a string")):
            if isinstance(getattr(self, name, None), _Refused):
                raise AerojaxInputError(
                    f"{name} = {getattr(self, name)!r} is not allowed: it must be {kind}")
        for name in self.RULES:
            value = getattr(self, name)
            if isinstance(value, _Refused):
                real_array(name, value.value)  # raises
        for name in self.RULES:
            self.RULES[name].check(name, getattr(self, name))
        self._batch_shape()
        for rule in self.COUPLED:
            values = [getattr(self, f) for f in rule.fields]
            if all(map(is_concrete, values)):
                arrays = np.broadcast_arrays(*(np.asarray(v) for v in values))
                bad = ~np.asarray(rule.holds(*arrays))
                if bad.any():
                    raise AerojaxInputError(rule.message(*(float(a[bad].ravel()[0])
                                                           for a in arrays)))

    def _batch_shape(self) -> tuple[int, ...]:
        """The broadcast shape of the numeric fields (``()`` for one model)."""
        shapes = {name: jnp.shape(getattr(self, name)) for name in self.RULES}
        try:
            return np.broadcast_shapes(*shapes.values())
        except ValueError:
            listed = ", ".join(f"{k} {v}" for k, v in shapes.items() if v)
            raise AerojaxInputError(
                f"field shapes = {listed} are not allowed: array fields must broadcast "
                "together (equal shapes, or scalars)") from None

    def invalid_input(self) -> Bool[Array, "..."]:  # noqa: UP037 (a jaxtyping shape)
        """True where a field is non-finite or outside its allowed range (the same rules as
        the constructor's checks), elementwise over batched fields; usable inside jit/vmap."""
        bad = jnp.zeros(self._batch_shape(), dtype=bool)
        for name, bound in self.RULES.items():
            bad = bad | ~bound.holds(getattr(self, name), jnp)
        for rule in self.COUPLED:
            bad = bad | ~rule.holds(*(getattr(self, f) for f in rule.fields))
        return bad

    def replace(self, **changes) -> Validated:
        """A copy with some fields changed (validated again)."""
        fields = [f.name for f in dataclasses.fields(self)]
        for name in changes:
            if name not in fields:
                raise AerojaxInputError(
                    f"{name} = {_short(changes[name])} is not allowed: {type(self).__name__} "
                    f"has no such field (its fields: {', '.join(fields)})")
        return dataclasses.replace(self, **changes)

    def neutralized(self, where) -> Validated:
        """A copy whose fields are replaced by allowed stand-ins (:attr:`Bound.neutral`)
        where ``where`` is True, so that a solver can run through invalid batch members
        (whose results it then marks) without NaNs or endless loops."""
        return dataclasses.replace(self, **{
            name: jnp.where(where, bound.neutral, getattr(self, name))
            for name, bound in self.RULES.items()})

    def invalid_fields(self) -> tuple[str, ...]:
        """Names of the fields that break a rule anywhere (concrete values only): those of
        ``RULES`` in its order, then the ``blame`` field of each broken coupled rule."""
        bad = [name for name, bound in self.RULES.items()
               if not np.all(bound.holds(np.asarray(getattr(self, name))))]
        for rule in self.COUPLED:
            if not np.all(rule.holds(*(np.asarray(getattr(self, f)) for f in rule.fields))) \
                    and rule.blame not in bad:
                bad.append(rule.blame)
        return tuple(bad)
