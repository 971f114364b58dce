"""Scalar design parameters of a model, by name — what :func:`aerojax.sweep` sweeps and
:func:`aerojax.tune` tunes.

A name is a numeric field of the model (``"mu"``, ``"a_h"``, ``"gj"``: a table column
given one value for every element) or one entry of a table column: ``"gj[3]"`` (element
3 of a :class:`~aerojax.SpanwiseWing`), ``"masses.mass[0]"`` (concentrated mass 0).
Changed models are rebuilt through their constructors, so a concrete value is validated
as any other input and a traced one flows through jit, vmap and grad.
"""

from __future__ import annotations

import dataclasses
import re

import jax.numpy as jnp
import numpy as np

from aerojax.core.errors import AerojaxInputError
from aerojax.model.spanwise import ELEMENT_RULES, SECTION_RULES

#: Columns with one entry per element of a station table (one given: the same for all).
_ELEMENT_COLUMNS = frozenset(ELEMENT_RULES) | frozenset(SECTION_RULES)

_NAME = re.compile(r"^(?:(?P<owner>[a-z_]+)\.)?(?P<field>[a-z_0-9]+)(?:\[(?P<index>\d+)\])?$")


def _numeric_fields(obj) -> list[str]:
    return [f.name for f in dataclasses.fields(obj)
            if not f.metadata.get("static", False)
            and isinstance(getattr(obj, f.name), float | int | jnp.ndarray | np.ndarray)
            and not isinstance(getattr(obj, f.name), bool)]


def _tables(model) -> dict[str, object]:
    """Nested modules whose columns can be addressed as ``owner.field[i]``."""
    return {f.name: getattr(model, f.name) for f in dataclasses.fields(model)
            if dataclasses.is_dataclass(getattr(model, f.name))}


def describe(model) -> str:
    """The names ``model`` accepts, for error messages."""
    fields = _numeric_fields(model)
    columns = [n for n in fields if jnp.ndim(getattr(model, n)) >= 1]
    text = ", ".join(fields)
    if columns or _tables(model):
        columns = sorted(columns, key=lambda n: n not in _ELEMENT_COLUMNS)
        example = f"{columns[0]}[0]" if columns else ""
        nested = [f"{k}.{_numeric_fields(v)[0]}[0]" for k, v in _tables(model).items()
                  if _numeric_fields(v)]
        text += "; or a table entry, e.g. " + ", ".join(x for x in [example, *nested] if x)
    return text


def _parse(model, name: str, what: str):
    """``(owner module name or None, field, index or None)`` of a valid name."""
    reason = problem(model, name)
    if reason:
        raise AerojaxInputError(f"{what} = {name!r} is not allowed: {reason}")
    match = _NAME.match(name)
    index = None if match["index"] is None else int(match["index"])
    return match["owner"], match["field"], index


def problem(model, name) -> str | None:
    """Why ``name`` is not a parameter of ``model`` (None if it is)."""
    match = _NAME.match(name) if isinstance(name, str) else None
    owner = match and match["owner"]
    target = _tables(model).get(owner) if owner else model
    if not match or target is None or match["field"] not in _numeric_fields(target):
        return f"it must be a parameter of {type(model).__name__} ({describe(model)})"
    if match["index"] is not None:
        size = _column_length(model, target, match["field"])
        if jnp.ndim(getattr(target, match["field"])) == 0 or int(match["index"]) >= size:
            return f"{match['field']} has {size} entries (indices 0..{size - 1})"
    return None


def _column_length(model, target, field: str) -> int:
    """Entries of a column: one per element (or per concentrated mass) even where the
    table gives one value for all."""
    value = getattr(target, field)
    n = int(jnp.shape(value)[-1]) if jnp.ndim(value) else 1
    if n != 1:
        return n
    if target is model:
        return model.n_elements if field in _ELEMENT_COLUMNS else 1
    return max(int(jnp.shape(getattr(target, f))[-1]) for f in _numeric_fields(target))


def check_name(model, name: str, what: str) -> None:
    """A clear error unless ``name`` is a parameter of ``model``."""
    _parse(model, name, what)


def get(model, name: str):
    """The value of parameter ``name`` (a scalar)."""
    owner, field, index = _parse(model, name, "parameter")
    target = _tables(model)[owner] if owner else model
    value = getattr(target, field)
    if index is None:
        return value
    size = _column_length(model, target, field)
    return jnp.broadcast_to(value, (size,))[index]


def with_values(model, values: dict):
    """``model`` with parameters set: ``{name: value}``, rebuilt (and so validated)."""
    changes: dict[str | None, dict] = {}
    for name, value in values.items():
        owner, field, index = _parse(model, name, "parameter")
        target = _tables(model)[owner] if owner else model
        bucket = changes.setdefault(owner, {})
        if index is None:
            bucket[field] = value
            continue
        size = _column_length(model, target, field)
        column = bucket.get(field, jnp.broadcast_to(getattr(target, field), (size,)))
        bucket[field] = jnp.asarray(column, dtype=jnp.float64).at[index].set(value)
    top = changes.pop(None, {})
    for owner, bucket in changes.items():
        top[owner] = dataclasses.replace(_tables(model)[owner], **bucket)
    return dataclasses.replace(model, **top)
