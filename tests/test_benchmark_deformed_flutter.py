"""benchmarks/deformed_flutter.py: its numpy/scipy baseline, and the ``--quick`` run end to end.

Nothing is timed here. The baseline's pieces are checked on their own (fast); the quick
run (4 root angles, aerojax in a fresh process with the compilation cache off) must find
every flutter speed and agree with the baseline to 1e-8 (U_F) and 1e-5 (dU_F/dα₀).
"""

import importlib.util
import math
import pathlib

import numpy as np
import pytest

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "deformed_flutter.py"


def _module():
    spec = importlib.util.spec_from_file_location("bench_deformed_flutter", _PATH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_baseline_jacobian_and_straight_wing():
    df = _module()
    bl = df._baseline()
    params = bl.paper_case(1)
    q = np.random.default_rng(0).normal(size=sum(df.MODES)) * 1e-2
    jac = df.nonlinear_jacobian(bl, params, q)
    h = 1e-6
    fd = np.stack([(bl.nonlinear_force(params, q + h * e) - bl.nonlinear_force(params, q - h * e))
                   / (2 * h) for e in np.eye(q.size)], axis=1)
    np.testing.assert_allclose(jac, fd, atol=1e-9 * np.abs(jac).max())
    np.testing.assert_array_equal(jac, jac.T)
    # no incidence: the deformed search is the straight wing's (lag decoupled)
    u_max = 2 * params["omega_torsion"] * params["chord"] / 2 * math.sqrt(params["mu"])
    eq = df.Equilibria(bl, params)
    assert df.baseline_flutter(eq, 0.0, u_max) == pytest.approx(
        bl.flutter_speed(params)[0], rel=1e-11)


def test_baseline_equilibrium_and_loads():
    df = _module()
    bl = df._baseline()
    params = bl.paper_case(1)
    eq = df.Equilibria(bl, params)
    speed, angle = 90.0, math.radians(0.2)
    q, _, _, K = eq.solve(speed, angle)  # from the linear solution
    F = angle * df.incidence_loads(bl, params, speed)
    assert np.linalg.norm(K @ q + bl.nonlinear_force(params, q) - F) < 1e-11 * np.linalg.norm(F)
    assert eq.failures == 0
    # the same generalized load as aerojax's F(U) (the work F·q is normalization-free:
    # q_baseline = D q_aerojax, so F_aerojax = D F_baseline)
    import aerojax
    from aerojax.model import modes as ajmodes
    from aerojax.model.structure import model_and_layout
    from aerojax.static.equilibrium import applied_loads

    nf, nt, nl = df.MODES
    nb = max(nf, nl)
    ratio = ajmodes.bending_modes(np.array([1.0]), nb)[0] / bl.bending_modes(np.array([1.0]),
                                                                            nb)[0]
    d = np.concatenate([ratio[:nf], np.ones(nt), ratio[:nl]])
    model, modes = model_and_layout(aerojax.paper_wing(1), df.MODES)
    ref = applied_loads(model.prepared(modes), speed, modes, aerojax.StaticLoads(root_angle=angle))
    np.testing.assert_allclose(np.asarray(ref), d * F, rtol=1e-12, atol=1e-12 * np.abs(F).max())


@pytest.mark.slow  # aerojax's vmapped deformed flutter + derivative compiles for ~1-2 min
def test_quick_run(monkeypatch, capsys):
    monkeypatch.setenv("AEROJAX_CACHE_DIR", "off")
    assert _module().main(["--quick"]) == 0
    out = capsys.readouterr().out
    assert "aerojax statuses: 4 of 4 FOUND" in out, out
    line = next(ln for ln in out.splitlines() if ln.startswith("aerojax vs scipy"))
    assert line.count("(within") == 2 and "over 4 angles" in line, line


@pytest.mark.slow  # moved out of the 5-minute default tier (~11 s there)
def test_vmap_grad_of_equilibrium():
    """``jax.vmap(jax.grad(...))`` of the loaded equilibrium equals the unbatched grad
    (a regression: reverse mode once went through the continuation-in-load branch that
    vmap also runs, and lineax's non-finite check stopped it)."""
    import jax
    import jax.numpy as jnp

    import aerojax

    wing = aerojax.paper_wing(1)

    def tip(a):
        return aerojax.equilibrium(wing, 100.0, (4, 2, 2),
                                   loads=aerojax.StaticLoads(root_angle=a)).tip[0]

    grads = jax.jit(jax.vmap(jax.grad(tip)))(jnp.radians(jnp.array([0.1, 0.2])))
    np.testing.assert_allclose(grads, [-2.54654388595175, -2.55312586], rtol=1e-7)
