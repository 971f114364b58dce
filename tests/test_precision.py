"""The float64 guarantee (aerojax/core/precision.py)."""

import subprocess
import sys

import jax.numpy as jnp
import numpy as np

import aerojax as aj


def test_import_enables_x64_and_results_are_float64():
    import jax

    assert jax.config.jax_enable_x64
    res = aj.flutter(aj.paper_wing(1), (4, 2, 2))
    assert res.speed.dtype == jnp.float64
    assert res.eigenvalue.dtype == jnp.complex128


def test_float32_inputs_are_promoted_not_computed_in_single_precision():
    p = aj.paper_wing_parameters(1)
    fields = {k: np.float32(getattr(p, k)) for k in (
        "span", "chord", "a_h", "x_alpha", "mu", "r_alpha", "omega_flap", "omega_lag",
        "omega_torsion", "zeta_flap", "zeta_lag", "zeta_torsion", "rho")}
    p32 = aj.NondimensionalWing(**fields, pitch_rate_moment=True)
    wing = p32.to_wing()
    assert all(getattr(wing, f).dtype == jnp.float64 for f in ("span", "mass", "gj"))
    # same physics as the float64 wing built from the float32-rounded inputs
    p64 = aj.NondimensionalWing(**{k: float(v) for k, v in fields.items()},
                                pitch_rate_moment=True)
    np.testing.assert_allclose(aj.flutter(p32).speed, aj.flutter(p64).speed, rtol=1e-12)


def test_disabling_x64_is_refused_with_clear_message():
    code = (
        "import aerojax, jax\n"
        "jax.config.update('jax_enable_x64', False)\n"
        "try:\n"
        "    aerojax.flutter(aerojax.paper_wing(1))\n"
        "except aerojax.PrecisionError as e:\n"
        "    print('refused:', e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert "refused: aerojax needs float64" in out.stdout, out.stderr
