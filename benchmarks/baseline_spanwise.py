"""A plain numpy/scipy implementation of aerojax's station-table wing (``aerojax.SpanwiseWing``
with its default finite-element Galerkin basis), for benchmarks and cross-checks.

Written from docs/theory.md §11 (the model), §5.1–5.3 (strip aerodynamics, Theodorsen's
C(k)) and §6 (flutter), without importing aerojax: the Pazy tables are read from the
published CSV files that aerojax ships (``aerojax/model/data/``, located without importing
the package), so the baseline runs as a process without JAX.

* The beam: each table element cut into ``divisions`` sub-elements; Hermite cubic elements
  for the flap deflection w (nodal w, w'), quadratic Lagrange elements for the twist θ
  (vertex and mid-side θ), clamped at the root. Element matrices in closed form (the
  textbook consistent beam and bar matrices; the Hermite × quadratic coupling by exact
  polynomial integration), no quadrature.
* Concentrated masses (docs/theory.md §11.1): ``T_p = ½M(ẇ + d_y ẇ' + d_x θ̇)² +
  ½(I_pitch + M d_z²)θ̇² + ½ I_flap ẇ'²`` at their station (the lag field is decoupled from
  the linear flap–torsion system and is not built).
* The Ritz basis: the lowest ``nf`` flap and ``nt`` torsion modes of the two *uncoupled*
  finite-element eigenproblems (flap with its own inertia, torsion with the pitch inertia),
  from ``scipy.linalg.eigh(M, K)`` (the largest 1/ω²: K is definite for the clamped beam,
  M may be singular where all inertia is lumped — the massless degrees of freedom then
  have 1/ω² = 0, the exact limit of aerojax's 1e-12 regularization). The flap–torsion
  coupling (static moments, chordwise offsets) is kept in the projected mass matrix.
* Strip aerodynamics (§5.1) with the circulatory lift ``2πρUb·𝒞·w_{3/4}`` at the quarter
  chord; 𝒞 = 1 (quasi-steady) or Theodorsen's ``C(k) = H₁⁽²⁾/(H₁⁽²⁾ + iH₀⁽²⁾)`` from
  ``scipy.special.hankel2``.
* Flutter: quasi-steady — ``scipy.linalg.eigvals`` of the first-order state matrix on a
  speed grid, the first sign change of ``max Re λ`` over the oscillatory roots refined by
  ``scipy.optimize.brentq``; Theodorsen — the p-k method (each branch's eigenvalue of the
  matrix built with C(k) at its own frequency, by fixed-point iteration), branches
  continued along the grid from the quasi-steady roots, the crossing refined by brentq.
* Gradients: central finite differences over the same table entries as
  ``aerojax.flutter_sensitivity``, each perturbed search started from the nominal
  bracket (:func:`flutter_gradient`).

SI units throughout. Run ``python benchmarks/baseline_spanwise.py [--aero NAME] [--no-grad]``
for the Pazy wing's flutter speed (and its finite-difference gradient).
"""

from __future__ import annotations

import argparse
import csv
import importlib.util
import json
import math
import os
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # see benchmarks/flutter_speed.py

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402
import scipy.optimize  # noqa: E402
import scipy.special  # noqa: E402
from numpy.polynomial import Polynomial as P  # noqa: E402

#: The element columns and concentrated-mass columns of a station table.
ELEMENT_COLUMNS = ("mass", "inertia", "cg_offset", "ei_flap", "ei_lag", "gj", "c_flap",
                   "c_lag", "c_torsion")
MASS_COLUMNS = ("station", "mass", "chordwise", "spanwise", "vertical", "pitch_inertia",
                "flap_inertia", "lag_inertia")
#: The entries differentiated (those of ``aerojax.flutter_sensitivity``).
GRAD_ELEMENT = ("gj", "ei_flap", "ei_lag", "mass", "inertia", "cg_offset")
GRAD_MASSES = ("mass", "chordwise", "station")
#: Oscillatory roots: Im λ > this fraction of |λ| (docs/theory.md §6.2).
OSCILLATORY = 1e-9


# --------------------------------------------------------------------------- the tables
def _data_folder() -> Path:
    """aerojax's shipped data folder, found without importing aerojax."""
    spec = importlib.util.find_spec("aerojax")
    if spec is not None and spec.submodule_search_locations:
        folder = Path(list(spec.submodule_search_locations)[0]) / "model" / "data"
        if folder.is_dir():
            return folder
    return Path(__file__).resolve().parents[1] / "aerojax" / "model" / "data"


def _read_csv(name: str) -> dict[str, np.ndarray]:
    with open(_data_folder() / name, newline="") as f:
        rows = list(csv.DictReader(f))
    out = {}
    for key in rows[0]:
        try:
            out[key] = np.array([float(r[key]) for r in rows])
        except ValueError:
            pass  # text columns
    return out


def pazy_tables(*, skin: bool = True, trailing_edge_mass: bool = False,
                rho: float = 1.225) -> dict:
    """The Pazy wing's equivalent beam (docs/theory.md §11.3) as plain arrays.

    15 elements with GJ = K22, EI_flap = K33, EI_lag = K44 − K14²/K11 and no distributed
    inertia; the published lumped masses at the 16 nodes (offsets cgx, cgy, cgz and inertias
    Iyy pitch, Ixx flap, Izz lag; products left out); chord 0.0989 m, axis at 0.043589 m
    aft of the leading edge, one finite element per table element.
    """
    suffix = "skin1" if skin else "skin0"
    k = _read_csv(f"pazy_technion_stiffness_{suffix}.csv")
    inertia = _read_csv(f"pazy_technion_inertia_{suffix}.csv")
    stations = np.concatenate([k["y_a_m"][:1], k["y_b_m"]])
    n = stations.size - 1
    masses = dict(station=inertia["y_m"], mass=inertia["mass_kg"], chordwise=inertia["cgx_m"],
                  spanwise=inertia["cgy_m"], vertical=inertia["cgz_m"],
                  pitch_inertia=inertia["Iyy_kgm2"], flap_inertia=inertia["Ixx_kgm2"],
                  lag_inertia=inertia["Izz_kgm2"])
    if trailing_edge_mass:
        te = _read_csv("pazy_concentrated_masses.csv")
        extra = dict(station=stations[-1:], mass=te["mass_kg"],
                     chordwise=te["dx_from_tip_ref_node_m"],
                     spanwise=te["dy_from_tip_ref_node_m"],
                     vertical=te["dz_from_tip_ref_node_m"])
        masses = {key: np.concatenate([v, extra.get(key, np.zeros(1))])
                  for key, v in masses.items()}
    chord = 0.0989
    zeros = np.zeros(n)
    return dict(
        stations=stations, mass=zeros, inertia=zeros, cg_offset=zeros,
        ei_flap=k["K33_oop_bending_EIflap_Nm2"],
        ei_lag=k["K44_ip_bending_EIlag_Nm2"] - k["K14_axial_ip_Nm"] ** 2 / k["K11_axial_N"],
        gj=k["K22_torsion_GJ_Nm2"], c_flap=zeros, c_lag=zeros, c_torsion=zeros,
        masses=masses, chord=chord, a_h=2 * 0.043589 / chord - 1, rho=rho,
        pitch_rate_moment=False, divisions=1)


def tables_from_wing(wing) -> dict:
    """The tables of an ``aerojax.SpanwiseWing`` as plain numpy arrays (reads its fields;
    nothing of aerojax is called)."""
    n = int(np.shape(wing.stations)[-1]) - 1
    p = wing.masses
    count = int(np.shape(p.mass)[-1])
    return dict(
        stations=np.asarray(wing.stations, dtype=float),
        **{k: np.broadcast_to(np.asarray(getattr(wing, k), dtype=float), (n,)).copy()
           for k in ELEMENT_COLUMNS},
        masses={k: np.broadcast_to(np.asarray(getattr(p, k), dtype=float), (count,)).copy()
                for k in MASS_COLUMNS},
        chord=float(wing.chord), a_h=float(wing.a_h), rho=float(wing.rho),
        pitch_rate_moment=bool(wing.pitch_rate_moment), divisions=int(wing.divisions))


def copy_tables(t: dict) -> dict:
    """A deep copy (so that an entry can be perturbed)."""
    out = {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in t.items()}
    out["masses"] = {k: v.copy() for k, v in t["masses"].items()}
    return out


# --------------------------------------------------------------------------- finite elements
# Local coordinate s ∈ [0, 1] on a sub-element of length h. Hermite: (w_a, w'_a, w_b, w'_b),
# the slope functions carry a factor h. Quadratic Lagrange: (θ_a, θ_mid, θ_b).
_HERMITE = [P([1, 0, -3, 2]), P([0, 1, -2, 1]), P([0, 0, 3, -2]), P([0, 0, -1, 1])]
_QUADRATIC = [P([1, -3, 2]), P([0, 4, -4]), P([0, -1, 2])]


def _integral(f: P) -> float:
    g = f.integ()
    return float(g(1.0) - g(0.0))


#: ∫₀¹ H_i L_j ds (4 × 3) — the Hermite × quadratic coupling, without the h factors.
_COUPLING = np.array([[_integral(hi * lj) for lj in _QUADRATIC] for hi in _HERMITE])


def beam_stiffness(ei: float, h: float) -> np.ndarray:
    """∫ EI N''ᵀN'' dx of a Hermite element."""
    return ei / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h**2, -6 * h, 2 * h**2],
                                 [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h**2, -6 * h, 4 * h**2]])


def beam_mass(m: float, h: float) -> np.ndarray:
    """∫ m NᵀN dx of a Hermite element (the consistent mass matrix)."""
    return m * h / 420 * np.array(
        [[156, 22 * h, 54, -13 * h], [22 * h, 4 * h**2, 13 * h, -3 * h**2],
         [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h**2, -22 * h, 4 * h**2]])


def bar_stiffness(gj: float, h: float) -> np.ndarray:
    """∫ GJ L'ᵀL' dx of a quadratic element (θ_a, θ_mid, θ_b)."""
    return gj / (3 * h) * np.array([[7, -8, 1], [-8, 16, -8], [1, -8, 7]])


def bar_mass(i: float, h: float) -> np.ndarray:
    """∫ I LᵀL dx of a quadratic element."""
    return i * h / 30 * np.array([[4, 2, -1], [2, 16, 2], [-1, 2, 4]])


def coupling(s: float, h: float) -> np.ndarray:
    """∫ S NᵀL dx (4 × 3) between a Hermite and a quadratic element."""
    return s * h * _COUPLING * np.array([1, h, 1, h])[:, None]


class Mesh:
    """The sub-element mesh of a station table and its degrees of freedom.

    Flap: nodal (w, w'), global index 2i, 2i+1 at node i; twist: vertex θ_i at i, mid-side
    of sub-element e at n_sub + 1 + e. The root's w, w', θ are removed (clamped).
    """

    def __init__(self, stations: np.ndarray, divisions: int):
        frac = np.arange(divisions) / divisions
        left, length = stations[:-1], np.diff(stations)
        inner = (left[:, None] + frac[None, :] * length[:, None]).reshape(-1)
        self.nodes = np.concatenate([inner, stations[-1:]])
        self.h = np.diff(self.nodes)
        self.parent = np.repeat(np.arange(stations.size - 1), divisions)
        self.n_sub = self.h.size
        self.n_flap = 2 * (self.n_sub + 1)
        self.n_twist = 2 * self.n_sub + 1

    def flap_dofs(self, e: int) -> np.ndarray:
        return np.array([2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3])

    def twist_dofs(self, e: int) -> np.ndarray:
        return np.array([e, self.n_sub + 1 + e, e + 1])

    def element_at(self, x: float) -> int:
        """The sub-element holding x: the one to its right at an interior node, the last
        one at (or beyond) the tip, the first one at (or before) the root."""
        return int(np.clip(np.searchsorted(self.nodes, x, side="right") - 1, 0, self.n_sub - 1))

    def rows_at(self, x: float):
        """(w, w', θ) rows on the global degrees of freedom at position x [m]."""
        e = self.element_at(x)
        h = self.h[e]
        s = (x - self.nodes[e]) / h
        scale = np.array([1, h, 1, h])
        w = np.zeros(self.n_flap)
        w1 = np.zeros(self.n_flap)
        t = np.zeros(self.n_twist)
        w[self.flap_dofs(e)] = scale * [f(s) for f in _HERMITE]
        w1[self.flap_dofs(e)] = scale * [f.deriv()(s) for f in _HERMITE] / h
        t[self.twist_dofs(e)] = [f(s) for f in _QUADRATIC]
        return w, w1, t


def fe_matrices(t: dict) -> dict:
    """The clamped finite-element matrices of the flap–torsion beam (docs/theory.md §11.1).

    Keys: ``Kw``, ``Kt`` (stiffness), ``Mw``, ``Mt``, ``Mwt`` (mass: the flap and twist
    blocks and their coupling), ``Cw``, ``Ct`` (damping), ``Gww``, ``Gwt``, ``Gtt`` (the
    Gram matrices ∫NᵀN of the fields, for the strip loads), ``mesh``.
    """
    mesh = Mesh(t["stations"], t["divisions"])
    nw, nt = mesh.n_flap, mesh.n_twist
    out = {k: np.zeros((nw, nw)) for k in ("Kw", "Mw", "Cw", "Gww")}
    out.update({k: np.zeros((nt, nt)) for k in ("Kt", "Mt", "Ct", "Gtt")})
    out.update({k: np.zeros((nw, nt)) for k in ("Mwt", "Gwt")})
    for e in range(mesh.n_sub):
        h, k = mesh.h[e], mesh.parent[e]
        fw, ft = mesh.flap_dofs(e), mesh.twist_dofs(e)
        ww, tt, wt = np.ix_(fw, fw), np.ix_(ft, ft), np.ix_(fw, ft)
        out["Kw"][ww] += beam_stiffness(t["ei_flap"][k], h)
        out["Mw"][ww] += beam_mass(t["mass"][k], h)
        out["Cw"][ww] += beam_mass(t["c_flap"][k], h)
        out["Gww"][ww] += beam_mass(1.0, h)
        out["Kt"][tt] += bar_stiffness(t["gj"][k], h)
        out["Mt"][tt] += bar_mass(t["inertia"][k], h)
        out["Ct"][tt] += bar_mass(t["c_torsion"][k], h)
        out["Gtt"][tt] += bar_mass(1.0, h)
        out["Mwt"][wt] += coupling(t["mass"][k] * t["cg_offset"][k], h)
        out["Gwt"][wt] += coupling(1.0, h)
    p = t["masses"]
    for j in range(p["mass"].size):
        w, w1, th = mesh.rows_at(p["station"][j])
        down = w + p["spanwise"][j] * w1  # deflection of the mass's centre (rigid arm)
        m, dx = p["mass"][j], p["chordwise"][j]
        out["Mw"] += m * np.outer(down, down) + p["flap_inertia"][j] * np.outer(w1, w1)
        out["Mwt"] += m * dx * np.outer(down, th)
        pitch = p["pitch_inertia"][j] + m * (dx**2 + p["vertical"][j] ** 2)
        out["Mt"] += pitch * np.outer(th, th)
    # clamp: drop the root's w, w' (flap DOFs 0, 1) and θ (twist DOF 0)
    fw, ft = slice(2, None), slice(1, None)
    for k in ("Kw", "Mw", "Cw", "Gww"):
        out[k] = out[k][fw, fw]
    for k in ("Kt", "Mt", "Ct", "Gtt"):
        out[k] = out[k][ft, ft]
    for k in ("Mwt", "Gwt"):
        out[k] = out[k][fw, ft]
    out["mesh"] = mesh
    return out


def lowest_modes(K: np.ndarray, M: np.ndarray, n: int) -> np.ndarray:
    """The n lowest modes of K φ = ω² M φ (columns), as the n largest eigenvalues 1/ω² of
    M φ = (1/ω²) K φ (K definite; M may be singular)."""
    size = K.shape[0]
    if n > size:
        raise ValueError(f"n = {n} modes is not allowed: the field has {size} degrees of freedom")
    _, vectors = scipy.linalg.eigh(M, K, subset_by_index=[size - n, size - 1])
    return vectors[:, ::-1]


# --------------------------------------------------------------------------- modal system
class ModalModel:
    """The flap–torsion Ritz system of a station table on ``modes = (nf, nt[, nl])``:
    structural ``M``, ``C``, ``K`` and the strip operators, so that at speed U and
    circulatory factor 𝒞

        M_tot = M + Ma,  C_tot = C + U (Dn + 𝒞 Dc),  K_tot = K + U² 𝒞 Kc.
    """

    def __init__(self, t: dict, modes=(8, 4, 1)):
        nf, nt = modes[0], modes[1]
        fe = fe_matrices(t)
        self.flap = lowest_modes(fe["Kw"], fe["Mw"], nf)
        self.twist = lowest_modes(fe["Kt"], fe["Mt"], nt)
        Fw, Ft = self.flap, self.twist

        def blocks(ww, wt, tt):
            return np.block([[Fw.T @ ww @ Fw, Fw.T @ wt @ Ft], [Ft.T @ wt.T @ Fw, Ft.T @ tt @ Ft]])

        uncoupled = np.zeros_like(fe["Mwt"])
        self.M = blocks(fe["Mw"], fe["Mwt"], fe["Mt"])
        self.C = blocks(fe["Cw"], uncoupled, fe["Ct"])
        self.K = blocks(fe["Kw"], uncoupled, fe["Kt"])
        grams = (Fw.T @ fe["Gww"] @ Fw, Fw.T @ fe["Gwt"] @ Ft, Ft.T @ fe["Gtt"] @ Ft)
        b, a, rho = t["chord"] / 2, t["a_h"], t["rho"]
        self.semichord = b
        pi = math.pi
        p = 0.5 if t["pitch_rate_moment"] else 0.0
        # Section matrices on (w, θ), rows: flap gets +L, torsion −M (docs/theory.md §5.1).
        # L = πρb²(ẅ + Uθ̇ − b a θ̈) + 2πρUb 𝒞 w34,  w34 = ẇ + Uθ + b(½ − a)θ̇
        # M = πρb²(b a ẅ − U b(½ − a)θ̇ − b²(⅛ + a²)θ̈) + 2πρUb²(a + ½) 𝒞 w34 − p πρ U b³ θ̇
        acc = pi * rho * b**2 * np.array([[1.0, -b * a], [-b * a, b**2 * (1 / 8 + a**2)]])
        vel_nc = pi * rho * b**2 * np.array([[0.0, 1.0], [0.0, b * (0.5 - a) + p * b]])
        arm = np.array([1.0, -b * (a + 0.5)])  # +L on flap, −M = −b(a+½)L on torsion
        vel_c = 2 * pi * rho * b * np.outer(arm, [1.0, b * (0.5 - a)])
        dis_c = 2 * pi * rho * b * np.outer(arm, [0.0, 1.0])
        self.Ma, self.Dn, self.Dc, self.Kc = (self._project(s, grams)
                                              for s in (acc, vel_nc, vel_c, dis_c))
        self.n = nf + nt

    @staticmethod
    def _project(s, grams):
        ww, wt, tt = grams
        return np.block([[s[0, 0] * ww, s[0, 1] * wt], [s[1, 0] * wt.T, s[1, 1] * tt]])

    def matrices(self, U: float, factor=1.0):
        """(M, C, K) at speed U [m/s] with circulatory factor 𝒞 (1: quasi-steady)."""
        return (self.M + self.Ma, self.C + U * (self.Dn + factor * self.Dc),
                self.K + U**2 * factor * self.Kc)

    def state_matrix(self, U: float, factor=1.0) -> np.ndarray:
        M, C, K = self.matrices(U, factor)
        n = self.n
        lower = -np.linalg.solve(M, np.hstack([K, C]))
        return np.block([[np.zeros((n, n)), np.eye(n)], [lower]])

    def eigenvalues(self, U: float, factor=1.0) -> np.ndarray:
        return scipy.linalg.eigvals(self.state_matrix(U, factor), check_finite=False)

    def vacuum_frequencies_hz(self) -> np.ndarray:
        """Coupled in-vacuo flap–torsion frequencies [Hz]."""
        w2 = scipy.linalg.eigh(self.K, self.M, eigvals_only=True)
        return np.sqrt(w2) / (2 * math.pi)


def theodorsen(k: float) -> complex:
    """Theodorsen's C(k) for motion e^{+iωt} (docs/theory.md §5.3)."""
    if k < 1e-14:
        return 1.0 + 0j
    h0, h1 = scipy.special.hankel2(0, k), scipy.special.hankel2(1, k)
    return h1 / (h1 + 1j * h0)


# --------------------------------------------------------------------------- flutter
def _margin(lam: np.ndarray) -> float:
    osc = lam.imag > OSCILLATORY * np.abs(lam)
    return float(np.max(lam.real[osc])) if osc.any() else -math.inf


def _first_crossing(f, grid):
    """(lo, hi) of the first sign change of f from ≤ 0 to > 0 on ``grid``, or None."""
    if f(grid[0]) > 0:
        raise RuntimeError(f"unstable at the first grid speed {grid[0]:.4g} m/s")
    for u_lo, u_hi in zip(grid[:-1], grid[1:]):
        f_hi = f(u_hi)
        if f_hi > 0:
            return u_lo, u_hi
    return None


def qs_flutter(model: ModalModel, *, u_max: float = 150.0, n_grid: int = 150,
               rtol: float = 1e-13, bracket=None):
    """Quasi-steady flutter: (U_F [m/s], f_F [Hz], bracket). ``bracket``: a known (lo, hi)
    to refine directly (checked; the grid search otherwise)."""
    def g(u):
        return _margin(model.eigenvalues(u))

    if bracket is None or not (g(bracket[0]) <= 0 < g(bracket[1])):
        grid = np.linspace(u_max / n_grid, u_max, n_grid)
        bracket = _first_crossing(g, grid)
        if bracket is None:
            return math.inf, math.nan, None
    root = scipy.optimize.brentq(g, *bracket, xtol=rtol * bracket[1], rtol=4 * np.finfo(float).eps)
    lam = model.eigenvalues(root)
    osc = lam.imag > OSCILLATORY * np.abs(lam)
    crit = lam[osc][np.argmax(lam.real[osc])]
    return root, float(crit.imag / (2 * math.pi)), bracket


#: p-k fixed point: relative change of k at which a branch has converged, and the cap.
PK_TOL = 1e-12
PK_ITERATIONS = 60


def pk_roots(model: ModalModel, U: float, guess: np.ndarray) -> np.ndarray:
    """The p-k eigenvalue of every branch at speed U from the guesses (complex, Im > 0)."""
    b = model.semichord
    out = np.empty_like(guess)
    for j, p in enumerate(guess):
        for _ in range(PK_ITERATIONS):
            k = abs(p.imag) * b / U
            lam = model.eigenvalues(U, theodorsen(k))
            new = lam[np.argmin(np.abs(lam - p))]
            change = abs(abs(new.imag) - abs(p.imag)) * b / U / max(k, 1e-3)
            p = new
            if change <= PK_TOL:
                break
        out[j] = p
    return out


def pk_flutter(model: ModalModel, *, u_max: float = 150.0, n_grid: int = 75,
               rtol: float = 1e-12, start=None):
    """Theodorsen flutter by the p-k method: (U_F [m/s], f_F [Hz], start) where ``start`` =
    (u_lo, u_hi, roots at u_lo) brackets the crossing; pass it back to refine a slightly
    changed wing from there (checked; the full march otherwise)."""
    if start is not None:
        u_lo, u_hi, p_lo = start
        p_lo = pk_roots(model, u_lo, p_lo)
        p_hi = pk_roots(model, u_hi, p_lo)
        if not (_margin(p_lo) <= 0 < _margin(p_hi)):
            start = None
    if start is None:
        grid = np.linspace(u_max / n_grid, u_max, n_grid)
        lam = model.eigenvalues(grid[0])
        p = lam[np.argsort(-lam.imag)[: model.n]]
        p = pk_roots(model, grid[0], p)
        if _margin(p) > 0:
            raise RuntimeError(f"unstable at the first grid speed {grid[0]:.4g} m/s")
        for u_lo, u_hi in zip(grid[:-1], grid[1:]):
            p_lo, p_hi = p, pk_roots(model, u_hi, p)
            p = p_hi
            if _margin(p) > 0:
                break
        else:
            return math.inf, math.nan, None
    # Refine on the branch that crossed (the others stay damped across the bracket:
    # checked at the root), from its root at u_lo.
    crit = int(np.argmax(np.where(p_hi.imag > OSCILLATORY * np.abs(p_hi), p_hi.real, -np.inf)))

    def g(u):
        return float(pk_roots(model, u, p_lo[crit:crit + 1])[0].real)

    root = scipy.optimize.brentq(g, u_lo, u_hi, xtol=rtol * u_hi, rtol=4 * np.finfo(float).eps)
    roots = pk_roots(model, root, p_lo)
    others = np.delete(roots, crit)
    if np.any((others.real > 0) & (others.imag > OSCILLATORY * np.abs(others))):
        raise RuntimeError(f"a second branch crosses between {u_lo:.6g} and {u_hi:.6g} m/s: "
                           "refine the grid (n_grid)")
    return root, float(roots[crit].imag / (2 * math.pi)), (u_lo, u_hi, p_lo)


def flutter(t: dict, modes=(8, 4, 1), aero: str = "quasi_steady", **kw):
    """(U_F [m/s], f_F [Hz], search state) of a station table (see :func:`qs_flutter`,
    :func:`pk_flutter`)."""
    model = ModalModel(t, modes)
    if aero == "quasi_steady":
        return qs_flutter(model, **kw)
    if aero == "theodorsen":
        return pk_flutter(model, **kw)
    raise ValueError(f"aero = {aero!r} is not allowed: it must be 'quasi_steady' or 'theodorsen'")


# --------------------------------------------------------------------------- gradients
def _step(t: dict, table: str, column: str, rel: float) -> np.ndarray:
    """Finite-difference steps per entry: relative to the entry, or to the column's scale
    where the entry is 0 (the Pazy wing has no distributed inertia)."""
    span, chord = t["stations"][-1], t["chord"]
    if table == "masses":
        values = t["masses"][column]
        scale = {"mass": np.abs(values), "chordwise": np.full(values.shape, chord),
                 "station": np.full(values.shape, span)}[column]
        return rel * scale
    values = t[column]
    typical = {"mass": np.sum(t["masses"]["mass"]) / span,
               "inertia": np.sum(t["masses"]["pitch_inertia"]) / span,
               "cg_offset": chord}.get(column, 0.0)
    return rel * np.where(values != 0, np.abs(values), typical)


def gradient_entries(t: dict):
    """The (table, column, index) of every entry :func:`flutter_gradient` differentiates."""
    n, count = t["stations"].size - 1, t["masses"]["mass"].size
    return ([("element", c, i) for c in GRAD_ELEMENT for i in range(n)]
            + [("masses", c, i) for c in GRAD_MASSES for i in range(count)])


def derivative(t: dict, entry, modes=(8, 4, 1), aero: str = "quasi_steady", *,
               rel_step: float = 2e-5, nominal=None) -> float:
    """dU_F/d(one table entry) by finite differences (see :func:`flutter_gradient`).

    ``entry`` = (table, column, index), table ``"element"`` or ``"masses"``; ``nominal``:
    the unperturbed :func:`flutter` result, whose bracket starts the perturbed searches.
    """
    table, column, i = entry
    speed, _, state = flutter(t, modes, aero) if nominal is None else nominal
    kw = {"bracket": state} if aero == "quasi_steady" else {"start": state}
    h = _step(t, table, column, rel_step)[i]

    def moved(delta):
        w = copy_tables(t)
        (w["masses"] if table == "masses" else w)[column][i] += delta
        return flutter(w, modes, aero, **kw)[0]

    if table == "masses" and column == "station":
        nodes = Mesh(t["stations"], t["divisions"]).nodes
        x = t["masses"]["station"][i]
        if np.any(np.abs(nodes[1:-1] - x) <= 1e-12 * nodes[-1]):  # at an interior node
            return (-3 * speed + 4 * moved(h) - moved(2 * h)) / (2 * h)
    return (moved(h) - moved(-h)) / (2 * h)


def flutter_gradient(t: dict, modes=(8, 4, 1), aero: str = "quasi_steady", *,
                     rel_step: float = 2e-5, skip_lag: bool = True):
    """dU_F with respect to the table entries of ``aerojax.flutter_sensitivity`` (all
    element columns and concentrated masses: :func:`gradient_entries`), by central
    differences with steps ``rel_step`` × the entry (or its column's scale where the entry
    is 0), each perturbed search started from the nominal one's bracket.

    A concentrated mass's station at an interior mesh node is differenced one-sided
    outboard, ``(−3U(0) + 4U(h) − U(2h))/2h``: the finite-element fields have a slope
    kink there (Hermite w'' and quadratic θ' jump at a node), so U_F(station) has a corner
    and a central difference would give the mean of its two slopes; aerojax's derivative
    is the outboard one (a mass at a node belongs to the element on its right; at the tip,
    to the last element, where both agree). ``skip_lag``: dU_F/dEI_lag is 0 exactly (lag
    is decoupled from the linear flap–torsion system), so it is not solved for.

    Returns ``(U_F, {"element": {column: (N,)}, "masses": {column: (P,)}}, solves)``.
    """
    nominal = flutter(t, modes, aero)
    grad = {"element": {c: np.zeros(t["stations"].size - 1) for c in GRAD_ELEMENT},
            "masses": {c: np.zeros(t["masses"]["mass"].size) for c in GRAD_MASSES}}
    solves = 1
    for entry in gradient_entries(t):
        table, column, i = entry
        if skip_lag and column == "ei_lag":
            continue
        grad[table][column][i] = derivative(t, entry, modes, aero, rel_step=rel_step,
                                            nominal=nominal)
        solves += 2
    return nominal[0], grad, solves


# --------------------------------------------------------------------------- command line
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--aero", default="quasi_steady", choices=("quasi_steady", "theodorsen"))
    ap.add_argument("--modes", type=int, nargs=3, default=(8, 4, 1))
    ap.add_argument("--no-grad", action="store_true", help="flutter speed only")
    ap.add_argument("--json", action="store_true", help="one JSON line")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    t = pazy_tables()
    speed, freq, _ = flutter(t, tuple(args.modes), args.aero)
    t1 = time.perf_counter()
    out = {"aero": args.aero, "speed": speed, "frequency_hz": freq, "flutter_s": t1 - t0}
    if not args.no_grad:
        _, grad, solves = flutter_gradient(t, tuple(args.modes), args.aero)
        out.update(gradient_s=time.perf_counter() - t1, solves=solves,
                   gj=grad["element"]["gj"].tolist())
    if args.json:
        print(json.dumps(out))
    else:
        print(f"Pazy wing {args.modes}, {args.aero}: U_F = {speed:.9f} m/s, {freq:.6f} Hz "
              f"({out['flutter_s']:.3f} s)")
        if not args.no_grad:
            print(f"  finite-difference gradient: {solves} flutter solves, "
                  f"{out['gradient_s']:.2f} s; dU_F/dGJ_e [m/s per N m^2]: "
                  + " ".join(f"{g:.4g}" for g in grad["element"]["gj"]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
