"""aerojax's jit wrapper (aerojax/core/compile.py): compiler options at top level, the plain
jit wherever JAX refuses them (inside another jit, under eager transformations)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import aerojax as aj
from aerojax.core.compile import jit, process_flag


def _f(x, scale):
    return jnp.sin(x) * scale


def test_compiler_options_are_accepted_or_empty():
    for profile, level in (("throughput", 3), ("latency", 0)):
        options = aj.compiler_options(profile)
        assert options in ({}, {"xla_cpu_use_fusion_emitters": False,
                               "xla_cpu_multi_thread_eigen": False,
                               "xla_backend_optimization_level": level})
        # whatever was chosen compiles and runs at top level
        assert float(jax.jit(lambda x: x * 2, compiler_options=options)(1.5)) == 3.0
    assert aj.compiler_options() == aj.compiler_options("throughput")


def test_each_profile_reaches_the_top_level_jit(monkeypatch):
    """aerojax's jit asks XLA for its profile's optimisation level at top level: latency
    (level 0) by default, throughput (level 3) where asked; results equal to rounding. On
    an XLA without the options, it asks for none."""
    supported = bool(aj.compiler_options())
    seen, real_jit = [], jax.jit

    def spy(fun, **kwargs):
        seen.append(kwargs.get("compiler_options"))
        return real_jit(fun, **kwargs)

    monkeypatch.setattr(jax, "jit", spy)
    x = jnp.linspace(0.1, 1.0, 5)
    values = {}
    for profile, level in (("latency", 0), ("throughput", 3), (None, 0)):
        seen.clear()
        kwargs = {} if profile is None else {"profile": profile}
        values[profile] = np.asarray(jit(_f, static_argnames=("scale",), **kwargs)(
            x, scale=2.0))
        if supported:
            assert {"xla_backend_optimization_level": level,
                    "xla_cpu_use_fusion_emitters": False}.items() <= seen[-1].items()
        else:
            assert all(options is None for options in seen)
    np.testing.assert_allclose(values["latency"], values["throughput"], rtol=1e-14)


def test_an_unknown_profile_is_refused_where_it_is_named():
    for make in (lambda: aj.compiler_options("fast"), lambda: jit(_f, profile="fast"),
                 lambda: process_flag("fast")):
        with pytest.raises(ValueError, match="profile = 'fast' is not allowed"):
            make()


def test_jit_wrapper_top_level_nested_and_transformed():
    f = jit(_f, static_argnames=("scale",))
    x = jnp.linspace(0.1, 1.0, 5)
    expected = np.sin(np.asarray(x)) * 3.0
    np.testing.assert_allclose(np.asarray(f(x, scale=3.0)), expected, rtol=1e-15)
    # nested in a user jit, with traced and with concrete (closed-over) arguments
    np.testing.assert_allclose(np.asarray(jax.jit(lambda y: f(y, scale=3.0))(x)), expected,
                               rtol=1e-15)
    np.testing.assert_allclose(np.asarray(jax.jit(lambda: f(x, scale=3.0))()), expected,
                               rtol=1e-15)
    # eager grad and vmap
    np.testing.assert_allclose(float(jax.grad(lambda y: f(y, scale=3.0))(0.3)),
                               3.0 * np.cos(0.3), rtol=1e-15)
    np.testing.assert_allclose(np.asarray(jax.vmap(lambda y: f(y, scale=3.0))(x)), expected,
                               rtol=1e-15)
