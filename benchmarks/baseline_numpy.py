"""A plain numpy/scipy implementation of aerojax's model, for benchmarks and cross-checks.

Written from docs/theory.md alone, without importing aerojax, so that it checks aerojax's
assembly independently:

* clamped–free beam modes ψ_n (docs/theory.md §3) in their *unnormalized* textbook form
  ``sin βξ − sinh βξ + α(cos βξ − cosh βξ)``, but evaluated without cancellation
  (through ``e^{−βξ}`` and ``e^{β(ξ−1)}``), and bar modes ``φ_n = sin((2n−1)πξ/2)``;
* Gauss–Legendre integrals of the mode products on ξ ∈ [0, 1];
* structural M, C, K (§2, §4, §6), quasi-steady strip aerodynamics with the paper's extra
  pitch-rate moment (§3), the Hodges–Dowell tensor ``T_ikj = ∫ψ_i''φ_kψ_j''`` and the
  nonlinear force ``f_nl(q) = ∂V_nl/∂q`` (§6);
* flutter: ``scipy.linalg.eigvals`` of the first-order state matrix on a speed grid, then
  ``scipy.optimize.brentq`` on ``max Re λ`` over the oscillatory roots; divergence: the
  same search on ``det(K_s⁻¹ K(U))``.

Because the beam modes here are not normalized, the modal amplitudes differ from
aerojax's by a fixed factor per bending mode (aerojax scales ψ_n by ``−1/α_n``); every
physical result (eigenvalues, flutter and divergence speeds) is independent of that.

Generalized coordinates ``q = (W_1..W_nf, Θ_1..Θ_nt, V_1..V_nl)``; SI units throughout.

Public functions (imported by the other benchmarks; names are stable):
``paper_case``, ``wing_properties``, ``beam_roots``, ``bending_modes``, ``torsion_modes``,
``mode_integrals``, ``linear_matrices``, ``state_matrix``, ``flutter_margin``,
``flutter_speed``, ``divergence_speed``, ``divergence_closed_form``, ``nonlinear_tensor``,
``nonlinear_potential``, ``nonlinear_force``, ``nonlinear_rhs``, ``energy``.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import scipy.linalg
import scipy.optimize

#: Gauss–Legendre points on [0, 1] (exact for products of the first ~30 modes).
QUADRATURE_POINTS = 120

_PAPER = {
    # docs/theory.md §2.2, Table 1; x_alpha positive aft of the elastic axis.
    1: dict(a_h=-0.3, x_alpha=0.22, mu=48.0, omega_flap=26 * math.pi,
            omega_lag=172.6 * math.pi, omega_torsion=210 * math.pi),
    2: dict(a_h=-0.19, x_alpha=0.02, mu=36.8, omega_flap=18 * math.pi,
            omega_lag=254.6 * math.pi, omega_torsion=180 * math.pi),
}


def paper_case(case: int) -> dict:
    """Nondimensional parameters of the paper's Table 1 wing ``case`` (1 or 2).

    Keys: ``span`` L [m], ``chord`` c [m], ``a_h``, ``x_alpha`` [semi-chords, CG aft of the
    EA], ``mu`` = m/(πρb²), ``r_alpha`` [semi-chords], ``omega_flap``, ``omega_lag``,
    ``omega_torsion`` (first uncoupled frequencies ω_ζ, ω_η, ω_α [rad/s]), ``zeta_flap``,
    ``zeta_lag``, ``zeta_torsion`` (damping ratios, docs/theory.md §4), ``rho`` [kg/m³],
    ``pitch_rate_moment`` (the paper's extra moment −(1/16)πρUc³θ̇, docs/theory.md §5.1).
    """
    if case not in _PAPER:
        raise ValueError(f"case = {case!r} is not allowed: it must be 1 or 2")
    return dict(span=0.6299, chord=0.1018, r_alpha=0.558, zeta_flap=0.02, zeta_lag=0.025,
                zeta_torsion=0.031, rho=1.1, pitch_rate_moment=True, **_PAPER[case])


# --------------------------------------------------------------------------- modes
@cache
def _beam_roots(n: int) -> tuple:
    roots = []
    for k in range(1, n + 1):
        # cos β cosh β = −1  ⇔  cos β + sech β = 0; bracket around (2k−1)π/2.
        f = lambda b: math.cos(b) + 1.0 / math.cosh(b)  # noqa: E731
        centre = (2 * k - 1) * math.pi / 2
        roots.append(scipy.optimize.brentq(f, centre - 0.5, centre + 0.5, xtol=1e-15,
                                           rtol=4 * np.finfo(float).eps))
    return tuple(roots)


def beam_roots(n: int) -> np.ndarray:
    """First ``n`` roots of ``cos β cosh β = −1`` (1.8751, 4.6941, 7.8548, …)."""
    return np.array(_beam_roots(n))


#: β_1, the first clamped–free beam root (docs/theory.md §2.2).
BETA_1 = float(beam_roots(1)[0])


def bending_modes(xi, n: int, derivative: int = 0) -> np.ndarray:
    """``d^k ψ_j/dξ^k`` (k = ``derivative`` ∈ 0..2), j = 1..n, shape ``xi.shape + (n,)``.

    ψ_j = sin βξ − sinh βξ + α(cos βξ − cosh βξ), α = (cos β + cosh β)/(sin β − sinh β),
    evaluated as ``sin βξ + α cos βξ − ½(1+α)e^β e^{β(ξ−1)} + ½(1−α)e^{−βξ}`` (sign of the
    hyperbolic part flipping with each derivative), with the scaled quantity
    ``(1+α)e^β = (sin β + cos β + e^{−β}) / ((sin β − sinh β)e^{−β})`` formed without sinh.
    """
    xi = np.asarray(xi, dtype=float)[..., None]
    beta = beam_roots(n)
    e = np.exp(-beta)
    denominator_scaled = np.sin(beta) * e - 0.5 * (1.0 - e * e)  # (sin β − sinh β) e^{−β}
    alpha = (np.cos(beta) * e + 0.5 * (1.0 + e * e)) / denominator_scaled
    growing = 0.5 * (np.sin(beta) + np.cos(beta) + e) / denominator_scaled  # ½(1+α)e^β
    decaying = 0.5 * (1.0 - alpha)
    k = derivative
    if k not in (0, 1, 2):
        raise ValueError(f"derivative = {k!r} is not allowed: it must be 0, 1 or 2")
    # d^k/dξ^k of sin, cos: β^k sin(· + kπ/2), β^k cos(· + kπ/2);
    # of sinh βξ + α cosh βξ = ½(1+α)e^{βξ} − ½(1−α)e^{−βξ}:
    #     β^k [½(1+α)e^{βξ} − (−1)^k ½(1−α)e^{−βξ}]
    trig = np.sin(beta * xi + k * np.pi / 2) + alpha * np.cos(beta * xi + k * np.pi / 2)
    hyper = growing * np.exp(beta * (xi - 1.0)) - (-1) ** k * decaying * np.exp(-beta * xi)
    return beta**k * (trig - hyper)


def torsion_modes(xi, n: int, derivative: int = 0) -> np.ndarray:
    """``d^k φ_j/dξ^k``, φ_j = sin((2j−1)πξ/2), j = 1..n, shape ``xi.shape + (n,)``."""
    xi = np.asarray(xi, dtype=float)[..., None]
    g = (2 * np.arange(1, n + 1) - 1) * np.pi / 2
    return g**derivative * np.sin(g * xi + derivative * np.pi / 2)


@cache
def mode_integrals(nf: int, nt: int, nl: int) -> dict:
    """Spanwise Gauss–Legendre integrals on ξ ∈ [0, 1] (numpy arrays).

    Keys: ``ww`` ∫ψ_iψ_j (nf²), ``wt`` ∫ψ_iφ_k (nf×nt), ``tt`` ∫φ_kφ_l, ``ww2``
    ∫ψ_i''ψ_j'' (nf²), ``tt1`` ∫φ_k'φ_l', ``vv`` and ``vv2`` the lag (nl²) versions of
    ``ww``, ``ww2``, and ``T`` = T_ikj = ∫ψ_i''φ_kψ_j'' (nf×nt×nl).
    """
    x, w = np.polynomial.legendre.leggauss(QUADRATURE_POINTS)
    xi, w = 0.5 * (x + 1.0), 0.5 * w
    nb = max(nf, nl)
    psi, psi2 = bending_modes(xi, nb), bending_modes(xi, nb, 2)
    phi, phi1 = torsion_modes(xi, nt), torsion_modes(xi, nt, 1)

    def gram(a, b):
        return (a * w[:, None]).T @ b

    return dict(
        ww=gram(psi[:, :nf], psi[:, :nf]), wt=gram(psi[:, :nf], phi), tt=gram(phi, phi),
        ww2=gram(psi2[:, :nf], psi2[:, :nf]), tt1=gram(phi1, phi1),
        vv=gram(psi[:, :nl], psi[:, :nl]), vv2=gram(psi2[:, :nl], psi2[:, :nl]),
        T=np.einsum("q,qi,qk,qj->ikj", w, psi2[:, :nf], phi, psi2[:, :nl]),
    )


# --------------------------------------------------------------------------- wing
def wing_properties(params: dict) -> dict:
    """Dimensional section properties from the nondimensional ``params`` (docs/theory.md §2.2, §4).

    Returns ``L, b, a, rho, m, S, I, EI1, EI2, GJ, cw, cv, ct`` (SI) and ``pitch`` (bool).
    """
    L, b, rho = params["span"], params["chord"] / 2, params["rho"]
    m = params["mu"] * math.pi * rho * b**2
    inertia = m * params["r_alpha"] ** 2 * b**2
    return dict(
        L=L, b=b, a=params["a_h"], rho=rho, m=m, S=m * params["x_alpha"] * b, I=inertia,
        EI1=m * params["omega_flap"] ** 2 * L**4 / BETA_1**4,
        EI2=m * params["omega_lag"] ** 2 * L**4 / BETA_1**4,
        GJ=inertia * params["omega_torsion"] ** 2 * L**2 * (2 / math.pi) ** 2,
        cw=2 * params["zeta_flap"] * params["omega_flap"] * m,
        cv=2 * params["zeta_lag"] * params["omega_lag"] * m,
        ct=2 * params["zeta_torsion"] * params["omega_torsion"] * inertia,
        pitch=bool(params.get("pitch_rate_moment", True)),
    )


def _section(p: dict, U: float):
    """Section matrices on (w, θ) (w down, θ nose up) of the structural inertia and damping
    plus the aerodynamic loads of docs/theory.md §5.1 moved to the left-hand side (flap row +L_a,
    torsion row −M_a): mass, damping, aerodynamic stiffness (2×2 each)."""
    b, a, rho, pi = p["b"], p["a"], p["rho"], math.pi
    # Lift  L_a = πρb²(ẅ + Uθ̇ − b a θ̈) + 2πρUb(ẇ + Uθ + b(½−a)θ̇)
    # Moment M_a = πρb²(b a ẅ − U b(½−a)θ̇ − b²(⅛+a²)θ̈)
    #            + 2πρUb²(a+½)(ẇ + Uθ + b(½−a)θ̇) − [pitch] ½πρUb³θ̇
    lift_acc = pi * rho * b**2 * np.array([1.0, -b * a])
    lift_vel = np.array([2 * pi * rho * U * b,
                         pi * rho * b**2 * U + 2 * pi * rho * U * b * b * (0.5 - a)])
    lift_dis = np.array([0.0, 2 * pi * rho * U**2 * b])
    mom_acc = pi * rho * b**2 * np.array([b * a, -(b**2) * (1 / 8 + a**2)])
    mom_vel = np.array([
        2 * pi * rho * U * b**2 * (a + 0.5),
        -pi * rho * b**3 * U * (0.5 - a) + 2 * pi * rho * U * b**3 * (a + 0.5) * (0.5 - a)
        - (0.5 * pi * rho * U * b**3 if p["pitch"] else 0.0),
    ])
    mom_dis = np.array([0.0, 2 * pi * rho * U**2 * b**2 * (a + 0.5)])
    mass = np.array([[p["m"], p["S"]], [p["S"], p["I"]]]) + np.array([lift_acc, -mom_acc])
    damping = np.diag([p["cw"], p["ct"]]) + np.array([lift_vel, -mom_vel])
    stiffness = np.array([lift_dis, -mom_dis])
    return mass, damping, stiffness


def _galerkin(section: np.ndarray, ints: dict, L: float) -> np.ndarray:
    """Project a 2×2 (w, θ) section matrix on (ψ_i, φ_k): ∫ψψ, ∫ψφ, ∫φψ, ∫φφ times L."""
    return L * np.block([[section[0, 0] * ints["ww"], section[0, 1] * ints["wt"]],
                         [section[1, 0] * ints["wt"].T, section[1, 1] * ints["tt"]]])


def linear_matrices(params: dict, U: float, modes=(4, 2, 2), *, include_lag: bool = False):
    """``(M, C, K)`` of ``M q̈ + C(U) q̇ + K(U) q = 0`` at speed ``U`` [m/s].

    Flap–torsion only (n = nf + nt) unless ``include_lag`` (then n = nf + nt + nl, the lag
    block structural only and uncoupled: docs/theory.md §6.2).
    """
    nf, nt, nl = modes
    p = wing_properties(params)
    ints = mode_integrals(nf, nt, nl)
    L = p["L"]
    ms, cs, ka = _section(p, U)
    M, C = _galerkin(ms, ints, L), _galerkin(cs, ints, L)
    K = _galerkin(ka, ints, L)
    K[:nf, :nf] += p["EI1"] / L**3 * ints["ww2"]
    K[nf:, nf:] += p["GJ"] / L * ints["tt1"]
    if not include_lag:
        return M, C, K
    lag = [p["m"] * L * ints["vv"], p["cv"] * L * ints["vv"], p["EI2"] / L**3 * ints["vv2"]]
    return tuple(scipy.linalg.block_diag(x, y) for x, y in zip((M, C, K), lag))


def state_matrix(M, C, K) -> np.ndarray:
    """``A = [[0, I], [−M⁻¹K, −M⁻¹C]]`` of the first-order form ẏ = A y, y = (q, q̇)."""
    n = M.shape[0]
    return np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, np.hstack([K, C]))]])


# --------------------------------------------------------------------------- stability
def flutter_margin(params: dict, U: float, modes=(4, 2, 2)) -> float:
    """``max Re λ`` [1/s] over the oscillatory (Im λ > 0) eigenvalues at speed ``U``."""
    lam = scipy.linalg.eigvals(state_matrix(*linear_matrices(params, U, modes)))
    osc = lam.imag > 1e-9 * np.abs(lam)
    return float(np.max(lam.real[osc])) if osc.any() else -math.inf


def _reference_speed(params: dict) -> float:
    b = params["chord"] / 2
    return params["omega_torsion"] * b * math.sqrt(params["mu"])


def _first_root(f, u_max: float, n_grid: int, rtol: float):
    grid = np.linspace(u_max / n_grid, u_max, n_grid)
    prev_u, prev_f = grid[0], f(grid[0])
    if prev_f > 0:
        return math.nan  # unstable already at the first grid speed
    for u in grid[1:]:
        fu = f(u)
        if fu > 0:
            return scipy.optimize.brentq(f, prev_u, u, xtol=rtol * u, rtol=4 * np.finfo(float).eps)
        prev_u, prev_f = u, fu
    return math.inf  # no crossing below u_max


def flutter_speed(params: dict, modes=(4, 2, 2), *, u_max: float | None = None,
                  n_grid: int = 40, rtol: float = 1e-13) -> tuple[float, float]:
    """Flutter speed [m/s] and frequency [Hz]: the lowest U with ``max Re λ = 0``.

    Grid of ``n_grid`` speeds in (0, u_max] (default u_max = 2 b ω_α √μ), first sign
    change, then ``brentq`` to ``rtol``. Returns ``(inf, nan)`` if stable up to u_max and
    ``(nan, nan)`` if unstable at the first grid speed.
    """
    u_max = 2 * _reference_speed(params) if u_max is None else u_max
    speed = _first_root(lambda u: flutter_margin(params, u, modes), u_max, n_grid, rtol)
    if not math.isfinite(speed):
        return speed, math.nan
    lam = scipy.linalg.eigvals(state_matrix(*linear_matrices(params, speed, modes)))
    osc = lam.imag > 1e-9 * np.abs(lam)
    crit = lam[osc][np.argmax(lam.real[osc])]
    return speed, float(crit.imag / (2 * math.pi))


def divergence_speed(params: dict, modes=(4, 2, 2), *, u_max: float | None = None,
                     n_grid: int = 40, rtol: float = 1e-13) -> float:
    """Divergence speed [m/s]: the lowest U with ``det K(U) = 0`` (``inf`` if none)."""
    u_max = 2 * _reference_speed(params) if u_max is None else u_max
    K0 = linear_matrices(params, 0.0, modes)[2]

    def margin(u):
        return -np.linalg.det(np.linalg.solve(K0, linear_matrices(params, u, modes)[2]))

    return _first_root(margin, u_max, n_grid, rtol)


def divergence_closed_form(params: dict) -> float:
    """``U_D = ω_α b r_α √(μ / (2(a_h + ½)))`` [m/s] (docs/theory.md §9)."""
    b = params["chord"] / 2
    return params["omega_torsion"] * b * params["r_alpha"] * math.sqrt(
        params["mu"] / (2 * (params["a_h"] + 0.5)))


# --------------------------------------------------------------------------- nonlinear
def nonlinear_tensor(modes=(4, 2, 2)) -> np.ndarray:
    """``T_ikj = ∫ψ_i''φ_kψ_j'' dξ`` (nf × nt × nl), unnormalized beam modes."""
    return mode_integrals(*modes)["T"]


def nonlinear_potential(params: dict, q: np.ndarray, modes=(4, 2, 2)) -> float:
    """``V_nl = (EI₂−EI₁)/L³ Σ T_ikj W_i Θ_k V_j`` [J] (docs/theory.md §1.3, §3)."""
    nf, nt, _ = modes
    p = wing_properties(params)
    W, Th, V = q[:nf], q[nf:nf + nt], q[nf + nt:]
    coef = (p["EI2"] - p["EI1"]) / p["L"] ** 3
    return float(coef * np.einsum("ikj,i,k,j->", nonlinear_tensor(modes), W, Th, V))


def energy(params: dict, y: np.ndarray, modes=(4, 2, 2)) -> float:
    """``½q̇ᵀMq̇ + ½qᵀK(0)q + V_nl(q)`` [J] at U = 0, apparent air mass included.

    Constant in time along :func:`nonlinear_rhs` at ``U = 0`` when the damping ratios are
    zero (docs/theory.md §1.3: the undamped, unloaded system is conservative).
    """
    n = sum(modes)
    q, qd = y[:n], y[n:]
    M, _, K = linear_matrices(params, 0.0, modes, include_lag=True)
    return float(0.5 * qd @ M @ qd + 0.5 * q @ K @ q + nonlinear_potential(params, q, modes))


def nonlinear_force(params: dict, q: np.ndarray, modes=(4, 2, 2)) -> np.ndarray:
    """``f_nl(q) = ∂V_nl/∂q``, ``V_nl = (EI₂−EI₁)/L³ Σ T_ikj W_i Θ_k V_j`` (docs/theory.md §3).

    ``q = (W, Θ, V)`` of length nf + nt + nl; returns the same shape [N or N·m].
    """
    nf, nt, nl = modes
    p = wing_properties(params)
    coef = (p["EI2"] - p["EI1"]) / p["L"] ** 3
    T = nonlinear_tensor(modes)
    W, Th, V = np.asarray(q[:nf]), np.asarray(q[nf:nf + nt]), np.asarray(q[nf + nt:])
    return coef * np.concatenate([
        np.einsum("ikj,k,j->i", T, Th, V),
        np.einsum("ikj,i,j->k", T, W, V),
        np.einsum("ikj,i,k->j", T, W, Th),
    ])


def nonlinear_rhs(params: dict, U: float, modes=(4, 2, 2)):
    """First-order right-hand side ``f(t, y)`` of ``M q̈ + C q̇ + K q + f_nl(q) = 0``.

    ``y = (q, q̇)`` with ``q = (W, Θ, V)`` (unnormalized beam modes, see module docstring);
    for ``scipy.integrate.solve_ivp``. The matrices are assembled once.
    """
    nf, nt, nl = modes
    n = nf + nt + nl
    M, C, K = linear_matrices(params, U, modes, include_lag=True)
    Minv = np.linalg.inv(M)
    MinvK, MinvC = Minv @ K, Minv @ C
    p = wing_properties(params)
    T = nonlinear_tensor(modes) * (p["EI2"] - p["EI1"]) / p["L"] ** 3

    def f(t, y):
        q, qd = y[:n], y[n:]
        W, Th, V = q[:nf], q[nf:nf + nt], q[nf + nt:]
        TV = T @ V  # (nf, nt): Σ_j T_ikj V_j
        fnl = np.concatenate([TV @ Th, W @ TV, np.einsum("ikj,i,k->j", T, W, Th)])
        return np.concatenate([qd, -MinvK @ q - MinvC @ qd - Minv @ fnl])

    return f


if __name__ == "__main__":
    for case in (1, 2):
        prm = paper_case(case)
        uf, fhz = flutter_speed(prm)
        print(f"case {case}: flutter {uf:.6f} m/s at {fhz:.4f} Hz; divergence "
              f"{divergence_speed(prm):.6f} m/s (closed form {divergence_closed_form(prm):.6f})")
