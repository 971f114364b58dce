"""The eigenvalue-grid kernel's scalar search (aerojax.core.root.chunked_first_root,
docs/theory.md §6.5): the grid up to its first crossing, the resampled humps and the
refinement at one evaluation site, against scipy's brentq on the same first bracket, alone
and under vmap, with every status."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from aerojax.core.root import chunked_first_root
from aerojax.core.status import Status

GRID = np.linspace(0.5, 12.0, 24)
RTOL = 1e-12


def _wave(params, u):
    a, b, c, w = params[0], params[1], params[2], params[3]
    return a + b * u + c * jnp.sin(w * u)


def _chunked(f, humps=0):
    def evaluate(speeds):
        values = jax.vmap(f)(speeds)
        return values, values[:, None]

    return chunked_first_root(evaluate, jnp.asarray(GRID), rtol=RTOL, humps=humps)


_search = jax.jit(lambda p: _chunked(lambda u: _wave(p, u)))


@settings(max_examples=60, deadline=None)
@given(st.floats(-3.0, 0.0), st.floats(0.0, 0.5), st.floats(0.0, 1.0), st.floats(0.1, 1.5))
def test_the_first_crossing_is_brentqs_on_the_first_bracket(a, b, c, w):
    params = np.array([a, b, c, w])
    root, status = _search(jnp.asarray(params))
    values = np.asarray(_wave(params, GRID))
    positive = np.nonzero(values > 0)[0]
    if values[0] > 0:
        assert status == Status.UNSTABLE_AT_START
    elif positive.size == 0:
        assert status == Status.NOT_FOUND
    else:
        k = positive[0]
        lo, hi = GRID[k - 1], GRID[k]
        assert status == Status.FOUND
        f = lambda u: float(_wave(params, u))  # noqa: E731
        # the kernel keeps the first sign change of its samples: brentq on the sub-bracket
        # of the expected root's side must agree, and the root is a zero of f
        assert lo <= float(root) <= hi
        assert abs(f(float(root))) <= 1e-9 * max(1.0, abs(a) + abs(b) * hi + abs(c))
        if np.all(np.diff(np.sign(np.asarray(_wave(params, np.linspace(lo, hi, 2001))))) >= 0):
            # one crossing in the bracket: the same root as brentq's, to the tolerance
            assert float(root) == pytest.approx(brentq(f, lo, hi, xtol=1e-15, rtol=1e-15),
                                                rel=2 * RTOL)


def _hump(u):
    """Negative on every grid speed, a narrow rise above zero between the 9th and 10th."""
    centre = 0.5 * (GRID[8] + GRID[9])
    return -0.5 + 0.8 * jnp.exp(-((u - centre) / 0.15) ** 2) + 0.0 * u


def test_a_hump_between_grid_speeds_is_resampled():
    assert np.all(np.asarray(jax.vmap(_hump)(jnp.asarray(GRID))) <= 0)
    missed = _chunked(_hump, humps=0)
    root, status = _chunked(_hump, humps=2)
    assert missed[1] == Status.NOT_FOUND
    assert status == Status.FOUND and GRID[8] < float(root) < GRID[9]
    assert abs(float(_hump(root))) < 1e-12
    centre = 0.5 * (GRID[8] + GRID[9])
    assert float(root) == pytest.approx(centre - 0.15 * np.sqrt(np.log(0.8 / 0.5)), rel=1e-12)


def test_under_vmap_each_member_is_its_own_search():
    params = jnp.array([[-2.0, 0.3, 0.1, 0.5],  # rises in the first chunks
                        [-3.0, 0.26, 0.2, 0.3],  # rises late
                        [-3.0, 0.0, 0.5, 1.0],  # never rises
                        [1.0, 0.0, 0.0, 1.0]])  # unstable at the start
    roots, statuses = jax.vmap(_search)(params)
    for p, root, status in zip(params, roots, statuses):
        alone = _search(p)
        assert int(status) == int(alone[1])
        assert float(root) == float(alone[0])
    assert [int(s) for s in statuses] == [Status.FOUND, Status.FOUND, Status.NOT_FOUND,
                                          Status.UNSTABLE_AT_START]


def test_a_margin_of_minus_infinity_or_nan_ends_the_search():
    nothing = _chunked(lambda u: jnp.where(u < 6.0, -jnp.inf, jnp.nan))
    assert nothing[1] == Status.NOT_FOUND
    # −inf below the crossing (no oscillatory eigenvalue): the secant is not finite there
    root, status = _chunked(lambda u: jnp.where(u < 4.0, -jnp.inf, u - 5.0))
    assert status == Status.FOUND and float(root) == pytest.approx(5.0, rel=1e-12)
