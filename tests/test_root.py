"""The eigenvalue-grid kernel's scalar part (aerojax.core.root): evaluating the grid only up
to its first crossing (docs/theory.md §6.5) changes neither the crossing nor the peaks
before it, alone or under vmap."""

import jax
import jax.numpy as jnp
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from aerojax.core.root import first_crossing, local_peaks, until_positive

N = 24


def _on_grid(values):
    table = jnp.asarray(values)
    return lambda speeds: (table[speeds.astype(int)], 2.0 * table[speeds.astype(int)])


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-3.0, 0.5), min_size=N, max_size=N), st.sampled_from([1, 5, 8, N]))
def test_the_grid_up_to_its_first_crossing_is_enough(values, chunk):
    grid = jnp.arange(N, dtype=float)
    full = np.asarray(values)
    got, twice = until_positive(_on_grid(values), grid, chunk)
    positive = np.nonzero(full > 0)[0]
    stop = N if positive.size == 0 else min(N, (positive[0] // chunk + 1) * chunk)
    np.testing.assert_array_equal(got[:stop], full[:stop])  # evaluated up to the stop
    np.testing.assert_array_equal(twice[:stop], 2.0 * full[:stop])  # every output alike
    assert np.all(np.isneginf(got[stop:]))  # and never beyond it
    a, b = first_crossing(grid, got), first_crossing(grid, jnp.asarray(full))
    assert all(bool(x == y) for x, y in zip(a, b))
    first = N if positive.size == 0 else positive[0]
    # local_peaks[i] is the peak at grid index i + 1; the searches use those before `first`
    np.testing.assert_array_equal(local_peaks(got)[: max(first - 1, 0)],
                                  local_peaks(jnp.asarray(full))[: max(first - 1, 0)])


def test_under_vmap_each_member_stops_at_its_own_crossing():
    grid = jnp.arange(N, dtype=float)
    rises = jnp.array([3.5, 20.5])  # crossings in the first and in the third chunk of 8

    def run(rise):
        return until_positive(lambda s: (s - rise,), grid, 8)[0]

    got = np.asarray(jax.vmap(run)(rises))
    for row, rise in zip(got, np.asarray(rises)):
        stop = (int(np.ceil(rise)) // 8 + 1) * 8
        np.testing.assert_array_equal(row[:stop], np.arange(stop) - rise)
        assert np.all(np.isneginf(row[stop:]))
