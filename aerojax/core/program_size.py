"""The size of a traced program: its jaxpr equations, those of every sub-jaxpr (loop
bodies, branches, custom derivatives, inner ``jit``\\ s) counted, and its loops. What the
program-size budgets of ``tests/test_program_size.py`` and ``benchmarks/latency.py``
measure (docs/architecture.md, "Program size"): compile time grows with the equations, so
a budget keeps a search from growing unnoticed."""

from collections.abc import Iterator

import jax

#: The primitives that are loops.
LOOPS = ("while", "scan")


def _sub_jaxprs(eqn) -> Iterator:
    for param in eqn.params.values():
        for value in param if isinstance(param, list | tuple) else (param,):
            if isinstance(value, jax.extend.core.ClosedJaxpr):
                yield value.jaxpr
            elif isinstance(value, jax.extend.core.Jaxpr):
                yield value


def _equations(jaxpr) -> Iterator:
    jaxpr = getattr(jaxpr, "jaxpr", jaxpr)
    for eqn in jaxpr.eqns:
        yield eqn
        for sub in _sub_jaxprs(eqn):
            yield from _equations(sub)


def equation_count(jaxpr) -> int:
    """Equations of ``jaxpr`` (a ``ClosedJaxpr`` or ``Jaxpr``), sub-jaxprs included."""
    return sum(1 for _ in _equations(jaxpr))


def loop_count(jaxpr) -> int:
    """``while`` and ``scan`` equations of ``jaxpr``, nested ones included."""
    return sum(eqn.primitive.name in LOOPS for eqn in _equations(jaxpr))


def while_count(jaxpr) -> int:
    """``while`` equations of ``jaxpr`` (loops of data-dependent length: the searches'),
    nested ones included."""
    return sum(eqn.primitive.name == "while" for eqn in _equations(jaxpr))
