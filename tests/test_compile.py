"""aerojax's jit wrapper (aerojax/_compile.py): compiler options at top level, the plain
jit wherever JAX refuses them (inside another jit, under eager transformations)."""

import jax
import jax.numpy as jnp
import numpy as np

import aerojax as aj
from aerojax._compile import jit


def _f(x, scale):
    return jnp.sin(x) * scale


def test_compiler_options_are_accepted_or_empty():
    options = aj.compiler_options()
    assert options in ({}, {"xla_cpu_use_fusion_emitters": False,
                           "xla_cpu_multi_thread_eigen": False})
    # whatever was chosen compiles and runs at top level
    assert float(jax.jit(lambda x: x * 2, compiler_options=options)(1.5)) == 3.0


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
