"""A straight cantilever whose section properties vary along the span, with concentrated
masses (docs/theory.md §11): the structural model of real wings — station tables as
aeroelasticians give them (the Pazy wing, the Tang–Dowell wing, wings with stores).

Properties are **piecewise constant per element** between ``stations`` (root at 0, tip at
the span): mass per length, torsional inertia per length about the elastic axis, centre-of-
mass offset, EI_flap, EI_lag, GJ, viscous damping per length, and the section's chord and
elastic-axis position (a tapered wing is a staircase of elements, each with its own strip
aerodynamics, docs/theory.md §11.1). Concentrated masses
sit at any station, each with a mass, a chordwise offset aft of the axis, a spanwise
offset (a rigid arm outboard of its station), a vertical offset and pitch / flap-rotation /
lag-rotation inertias about its own centre of mass.

The Galerkin (Rayleigh–Ritz) coordinates are the wing's own uncoupled in-vacuo modes
(:mod:`aerojax.model.fe_basis`; ``divisions = 0``: the clamped–free functions of
:class:`~aerojax.Wing`), so every analysis, field and figure applies unchanged. Energies
(docs/theory.md §11.1) are integrated per element by Gauss–Legendre quadrature; point
masses add

    T_p = ½M(ẇ + d_y ẇ' + d_x θ̇)² + ½M(v̇ + d_y v̇')² + ½(I_pitch + M d_z²) θ̇²
          + ½ I_flap ẇ'² + ½ I_lag v̇'²

at their station. The inertial coupling M d_z v̇ θ̇ of a vertical offset between lag and
torsion is left out: lag stays decoupled from the linear flap–torsion system, as for the
uniform wing (its rotary inertia M d_z² is kept). The Hodges–Dowell term integrates
(EI_lag − EI_flap)(x) w'' θ v''.
"""

from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from aerojax.core.errors import (
    FINITE,
    INSIDE_UNIT,
    NONNEGATIVE,
    POSITIVE,
    AerojaxInputError,
    Bound,
    is_concrete,
    to_f64,
    to_flag,
    to_label,
)
from aerojax.model.assembly import ModalSystem, Modes, check_modes, project, with_lag
from aerojax.model.fe_basis import Basis, fe_basis, fe_field_rows
from aerojax.model.modes import (
    MAX_MODES,
    QUADRATURE_POINTS,
    bending_modes,
    mode_integrals,
    torsion_modes,
)
from aerojax.model.structure import StripParts, StructuralModel
from aerojax.model.vacuum import modal_damping
from aerojax.model.wing import Wing, tip_flap_state

Table = Float[Array, " n"]

#: Columns of the element table and their allowed values.
ELEMENT_RULES = dict(
    mass=NONNEGATIVE, inertia=NONNEGATIVE, cg_offset=FINITE, ei_flap=POSITIVE,
    ei_lag=POSITIVE, gj=POSITIVE, c_flap=NONNEGATIVE, c_lag=NONNEGATIVE,
    c_torsion=NONNEGATIVE,
)
#: Section columns (one number for the whole span, or one per element) and their values.
SECTION_RULES = dict(chord=POSITIVE, a_h=INSIDE_UNIT)
#: Columns of the concentrated-mass table and their allowed values.
MASS_RULES = dict(
    station=FINITE, mass=POSITIVE, chordwise=FINITE, spanwise=FINITE,
    vertical=FINITE, pitch_inertia=NONNEGATIVE, flap_inertia=NONNEGATIVE,
    lag_inertia=NONNEGATIVE,
)


def _table(x):
    """Field converter: a float64 1-D array (a scalar becomes one entry)."""
    value = to_f64(x)
    return jnp.atleast_1d(value) if isinstance(value, jnp.ndarray) else value


def _length(value) -> int:
    """Entries of a column (a number counts as one)."""
    return int(jnp.shape(value)[-1]) if jnp.ndim(value) else 1


class PointMasses(eqx.Module):
    """Concentrated masses, one entry per mass (all arrays of the same length P).

    Attributes:
        station: span position of the attachment [m], in [0, span].
        mass: M [kg], > 0.
        chordwise: d_x, centre of mass aft of the elastic axis [m].
        spanwise: d_y, a rigid arm outboard (> 0) or inboard (< 0) of the station [m].
        vertical: d_z, above the axis [m] (enters the pitch inertia only).
        pitch_inertia, flap_inertia, lag_inertia: about the mass's own centre of mass
            [kg·m²]: about the spanwise, chordwise and vertical axes.
    """

    station: Table = eqx.field(converter=_table)
    mass: Table = eqx.field(converter=_table)
    chordwise: Table = eqx.field(converter=_table, default=0.0)
    spanwise: Table = eqx.field(converter=_table, default=0.0)
    vertical: Table = eqx.field(converter=_table, default=0.0)
    pitch_inertia: Table = eqx.field(converter=_table, default=0.0)
    flap_inertia: Table = eqx.field(converter=_table, default=0.0)
    lag_inertia: Table = eqx.field(converter=_table, default=0.0)

    def __check_init__(self):
        _check_columns("masses", self, MASS_RULES, "mass")

    @property
    def count(self) -> int:
        return int(jnp.shape(self.mass)[-1])


def no_point_masses() -> PointMasses:
    """An empty :class:`PointMasses` table."""
    empty = np.zeros(0)
    return PointMasses(station=empty, mass=empty, chordwise=empty, spanwise=empty,
                       vertical=empty, pitch_inertia=empty, flap_inertia=empty,
                       lag_inertia=empty)


class WingModes(Modes):
    """The coordinates of a wing whose Galerkin functions are its own in-vacuo modes
    (:attr:`SpanwiseWing.divisions` ≥ 1): counts as :class:`Modes`, but the shapes
    depend on the wing, so they come from the wing (``wing.field_shapes(modes, xi)``)."""

    __slots__ = ()

    def __str__(self) -> str:
        return f"{self.flap}-{self.torsion}-{self.lag} in-vacuo modes"

    def field_shapes(self, xi):
        raise AerojaxInputError(
            "the field shapes of these coordinates depend on the wing (its own in-vacuo "
            "modes): ask the wing, wing.field_shapes(modes, xi), or pass wing= where offered")


def _check_columns(table: str, obj, rules: dict[str, Bound], what: str) -> None:
    """Concrete columns: equal lengths, and each entry within its rule; errors name the
    column and the entry (``what`` index)."""
    lengths = {name: _length(getattr(obj, name)) for name in rules
               if not isinstance(getattr(obj, name), str | bytes)}
    for name in rules:
        value = getattr(obj, name)
        if not isinstance(value, jnp.ndarray):  # a refused value (e.g. a string)
            raise AerojaxInputError(
                f"{table}.{name} = {value!r} is not allowed: it must be a number or an "
                "array of numbers")
    n = max(lengths.values(), default=0)
    for name, length in lengths.items():
        if length not in (1, n):
            raise AerojaxInputError(
                f"{table}.{name} has {length} entries, which is not allowed: every column "
                f"of {table} must have the same length ({n}) or one entry")
    for name, bound in rules.items():
        value = getattr(obj, name)
        if not is_concrete(value):
            continue
        arr = np.broadcast_to(np.asarray(value), (n,)) if n else np.asarray(value)
        bad = ~bound.holds(arr)
        if bad.any():
            i = int(np.argmax(bad))
            raise AerojaxInputError(
                f"{table}.{name}[{i}] = {float(arr[i])!r} ({what} {i}) is not allowed: it "
                f"must be {bound.text if np.isfinite(arr[i]) else 'a finite number'}")


def _quadrature_order(n_elements: int) -> int:
    """Gauss–Legendre points per element: at least the uniform wing's 160 over the span."""
    return max(8, math.ceil(QUADRATURE_POINTS / n_elements))


def _bending(xi, n: int, derivative: int = 0):
    return bending_modes(xi, n, derivative, xp=jnp)


def _torsion(xi, n: int, derivative: int = 0):
    return torsion_modes(xi, n, derivative, xp=jnp)


class SpanwiseWing(StructuralModel):
    """A cantilever with spanwise-varying section properties and concentrated masses
    (SI units; see the module docstring).

    Attributes:
        stations: element boundaries [m], strictly increasing from 0 (root) to the span.
        mass, inertia, cg_offset, ei_flap, ei_lag, gj: per element (one entry each, or
            one for all): mass per length [kg/m], torsional inertia per length about the
            elastic axis [kg·m], centre of mass aft of the axis [m], stiffnesses [N·m²].
        c_flap, c_lag, c_torsion: viscous damping per length [N·s/m², N·s/m², N·s].
        chord: c [m] and a_h: elastic axis aft of mid-chord [semi-chords]: one number
            for the span, or one per element (taper; each element's strips then have
            their own aerodynamics, and Wagner's lag states are per element).
        masses: :class:`PointMasses`.
        modal_damping: damping ratios ζ of the in-vacuo modes, lowest first (as
            :func:`~aerojax.vacuum_modes` lists them, lag modes included), in [0, 1);
            modes beyond the list undamped; added to the viscous ``c_*`` (docs/theory.md
            §11.1). Default: none.
        rho: air density [kg/m³].  pitch_rate_moment, name: as for :class:`~aerojax.Wing`.
        divisions: the Galerkin functions (static). k ≥ 1 (default 4): the lowest
            uncoupled in-vacuo modes of a finite-element model with k sub-elements per
            table element (:mod:`aerojax.model.fe_basis`), converged for any table;
            ``modes`` counts those modes. 0: the clamped–free functions of the uniform
            wing (the uniform model exactly; only O(1/n) across stiffness steps and tip
            inertias, docs/theory.md §11.2).
    """

    stations: Table = eqx.field(converter=_table)
    mass: Table = eqx.field(converter=_table)
    inertia: Table = eqx.field(converter=_table)
    ei_flap: Table = eqx.field(converter=_table)
    ei_lag: Table = eqx.field(converter=_table)
    gj: Table = eqx.field(converter=_table)
    chord: Float[Array, ...] = eqx.field(converter=to_f64)
    a_h: Float[Array, ...] = eqx.field(converter=to_f64)
    cg_offset: Table = eqx.field(converter=_table, default=0.0)
    c_flap: Table = eqx.field(converter=_table, default=0.0)
    c_lag: Table = eqx.field(converter=_table, default=0.0)
    c_torsion: Table = eqx.field(converter=_table, default=0.0)
    masses: PointMasses = eqx.field(default_factory=no_point_masses)
    modal_damping: Table = eqx.field(converter=_table, default_factory=lambda: np.zeros(0))
    rho: Float[Array, ""] = eqx.field(converter=to_f64, default=1.225)
    pitch_rate_moment: bool = eqx.field(static=True, default=False, converter=to_flag)
    name: str = eqx.field(static=True, default="spanwise wing", converter=to_label)
    divisions: int = eqx.field(static=True, default=4)

    RULES: ClassVar = dict(rho=NONNEGATIVE)
    runaway_limit: ClassVar[float] = Wing.runaway_limit

    def __check_init__(self):
        super().__check_init__()
        if isinstance(self.divisions, bool) or not isinstance(self.divisions, int) or \
                not 0 <= self.divisions <= 64:
            raise AerojaxInputError(
                f"divisions = {self.divisions!r} is not allowed: it must be an integer in "
                "0..64 (0: the clamped–free functions; k: k finite elements per table element)")
        if jnp.ndim(self.rho) != 0:
            raise AerojaxInputError(
                f"rho = {self.rho!r} is not allowed: it must be one number [kg/m³]")
        for name in SECTION_RULES:
            if jnp.ndim(getattr(self, name)) > 1:
                raise AerojaxInputError(
                    f"{name} = {getattr(self, name)!r} is not allowed: it must be one number "
                    "or one per element")
        x = self.stations
        if is_concrete(x):
            x = np.asarray(x)
            if x.size < 2 or x[0] != 0.0 or not np.all(np.isfinite(x)):
                raise AerojaxInputError(
                    f"stations = {x.tolist()!r} is not allowed: it must be at least two "
                    "finite positions [m] starting at 0 (the root)")
            steps = np.diff(x)
            if np.any(steps <= 0):
                i = int(np.argmax(steps <= 0)) + 1
                raise AerojaxInputError(
                    f"stations[{i}] = {float(x[i])!r} is not allowed: stations must increase "
                    f"strictly (stations[{i - 1}] = {float(x[i - 1])!r})")
        n = self.n_elements
        for name in ELEMENT_RULES | SECTION_RULES:
            value = getattr(self, name)
            if isinstance(value, jnp.ndarray) and _length(value) not in (1, n):
                raise AerojaxInputError(
                    f"{name} has {_length(value)} entries, which is not allowed: it "
                    f"needs one per element ({n}, between {n + 1} stations) or one")
        _check_columns("elements", self, ELEMENT_RULES | SECTION_RULES, "element")
        if all(map(is_concrete, (self.mass, self.inertia, self.cg_offset))):
            m, i_t, e = (np.asarray(getattr(self, k)) for k in ("mass", "inertia", "cg_offset"))
            about_cg = np.broadcast_to(i_t - m * e**2, (n,))
            if np.any(about_cg < 0):
                k = int(np.argmax(about_cg < 0))
                raise AerojaxInputError(
                    f"elements.inertia[{k}] = {float(np.broadcast_to(i_t, (n,))[k])!r} "
                    f"(element {k}) is not allowed: the inertia about the centre of mass, "
                    f"I − m e² = {float(about_cg[k])!r}, must be >= 0")
        zeta = self.modal_damping
        if jnp.ndim(zeta) != 1:
            raise AerojaxInputError(
                f"modal_damping = {zeta!r} is not allowed: it must be a list of damping "
                "ratios, one per in-vacuo mode (lowest first)")
        if is_concrete(zeta):
            bad = ~((np.asarray(zeta) >= 0) & (np.asarray(zeta) < 1))
            if bad.any():
                i = int(np.argmax(bad))
                raise AerojaxInputError(
                    f"modal_damping[{i}] = {float(np.asarray(zeta)[i])!r} (mode {i + 1}) is "
                    "not allowed: a damping ratio must be in [0, 1)")
        p = self.masses
        if is_concrete(p.station) and is_concrete(self.stations) and p.count:
            span = float(np.asarray(self.stations)[-1])
            where = np.broadcast_to(np.asarray(p.station), (p.count,))
            out = (where < 0) | (where > span)
            if np.any(out):
                k = int(np.argmax(out))
                raise AerojaxInputError(
                    f"masses.station[{k}] = {float(where[k])!r} (mass {k}) is not allowed: it "
                    f"must lie on the span, in [0, {span!r}] m (a mass beyond the tip is "
                    "attached at the tip with masses.spanwise)")
        concrete = all(map(is_concrete, (self.mass, self.stations, p.mass)))
        if concrete and np.any(np.asarray(self.total_mass) <= 0):
            raise AerojaxInputError(
                "mass = 0 everywhere with no concentrated masses is not allowed: the wing "
                "must have mass")

    # geometry and reference values --------------------------------------------------
    @property
    def n_elements(self) -> int:
        return int(jnp.shape(self.stations)[-1]) - 1

    @property
    def span(self) -> Float[Array, ""]:
        return self.stations[..., -1]

    @property
    def semichord(self) -> Float[Array, ""]:
        """b [m]; of a tapered wing the mean, span-weighted (reported reduced frequencies
        and speed scales; the aerodynamics use each element's own)."""
        if jnp.ndim(self.chord) == 0:
            return self.chord / 2
        return jnp.sum(self._column("chord") * self.lengths) / (2 * self.span)

    @property
    def strip_count(self) -> int:
        """One strip part per element where chord or elastic axis varies, else one."""
        tapered = any(_length(getattr(self, k)) > 1 for k in SECTION_RULES)
        return self.n_elements if tapered else 1

    def section_geometry(self, xi):
        """``(b, a_h)`` of the element at each span fraction ``xi`` (docs/theory.md §11.1)."""
        x = jnp.asarray(xi, dtype=jnp.float64) * self.span
        element = jnp.clip(jnp.searchsorted(self.stations, x, side="right") - 1, 0,
                           self.n_elements - 1)
        return self._column("chord")[element] / 2, self._column("a_h")[element]

    @property
    def lengths(self) -> Table:
        return jnp.diff(self.stations)

    def _column(self, name: str) -> Table:
        return jnp.broadcast_to(getattr(self, name), (self.n_elements,))

    @property
    def total_mass(self) -> Float[Array, ""]:
        """Distributed plus concentrated mass [kg]."""
        return jnp.sum(self._column("mass") * self.lengths) + jnp.sum(self.masses.mass)

    def reference_speed(self) -> Float[Array, ""]:
        """b ω_α √μ of the equivalent uniform wing [m/s] (mass, torsional inertia — point
        inertias included — and GJ averaged over the span): it sizes the speed searches."""
        span = self.span
        p = self.masses
        point_pitch = p.pitch_inertia + p.mass * (p.chordwise**2 + p.vertical**2)
        inertia = (jnp.sum(self._column("inertia") * self.lengths) + jnp.sum(point_pitch)) / span
        gj = span / jnp.sum(self.lengths / self._column("gj"))
        omega = jnp.pi / 2 * jnp.sqrt(gj / (inertia * span**2))
        rho = jnp.where(self.rho > 0, self.rho, 1.0)
        return omega * jnp.sqrt(self.total_mass / span / (jnp.pi * rho))

    @property
    def divergence_speed_closed_form(self) -> Float[Array, ""]:
        """nan: the strip-theory closed form (docs/theory.md §6.2) holds for a uniform
        wing only; :func:`aerojax.divergence` solves this one."""
        return jnp.full((), jnp.nan)

    # validation inside jit/vmap -------------------------------------------------------
    def invalid_input(self):
        bad = super().invalid_input()
        for name, bound in (ELEMENT_RULES | SECTION_RULES).items():
            bad = bad | ~jnp.all(bound.holds(getattr(self, name), jnp))
        for name, bound in MASS_RULES.items():
            bad = bad | ~jnp.all(bound.holds(getattr(self.masses, name), jnp))
        zeta = self.modal_damping
        return bad | ~jnp.all((zeta >= 0) & (zeta < 1))

    def neutralized(self, where) -> SpanwiseWing:
        """Invalid members get a uniform stand-in table (masses removed from play)."""
        model = super().neutralized(where)
        changes = {name: jnp.where(where, bound.neutral, getattr(self, name))
                   for name, bound in (ELEMENT_RULES | SECTION_RULES).items()}
        changes["mass"] = jnp.where(where, 1.0, self.mass)
        changes["inertia"] = jnp.where(where, 1.0, self.inertia)
        changes["cg_offset"] = jnp.where(where, 0.0, self.cg_offset)
        changes["stations"] = jnp.where(where, jnp.linspace(0.0, 1.0, self.n_elements + 1),
                                        self.stations)
        masses = eqx.tree_at(
            lambda p: (p.station, p.mass),
            self.masses, (jnp.where(where, 0.0, self.masses.station),
                          jnp.where(where, 1e-300, self.masses.mass)))
        return eqx.tree_at(lambda w: [getattr(w, k) for k in changes] + [w.masses], model,
                           list(changes.values()) + [masses])

    # quadrature -----------------------------------------------------------------------
    def _points(self):
        """Gauss–Legendre points x_q [m], weights [m] and each point's element index."""
        order = _quadrature_order(self.n_elements)
        g, w = np.polynomial.legendre.leggauss(order)
        left, length = self.stations[:-1], self.lengths
        x = left[:, None] + 0.5 * (g[None, :] + 1.0) * length[:, None]
        weights = 0.5 * w[None, :] * length[:, None]
        element = np.repeat(np.arange(self.n_elements), order)
        return x.reshape(-1), weights.reshape(-1), element

    # the structural-model interface ---------------------------------------------------
    def layout(self, modes) -> Modes:
        """The Ritz function counts (flap, torsion, lag), validated; where a field's
        inertia is all lumped (no distributed mass or torsional inertia), at most as many
        functions as there are masses that carry it off the root (more would make the
        mass matrix singular)."""
        modes = check_modes(modes)
        if self.divisions:
            limit = 2 * self.divisions * self.n_elements
            for field in Modes._fields:
                if getattr(modes, field) > limit:
                    raise AerojaxInputError(
                        f"modes.{field} = {getattr(modes, field)} is not allowed for "
                        f"{self.name}: its finite-element model has {limit} degrees of "
                        "freedom per field (raise divisions)")
            modes = WingModes(*modes)
        p = self.masses
        if not all(map(is_concrete, (self.mass, self.inertia, p.station, p.mass,
                                     p.pitch_inertia, p.chordwise, p.vertical))):
            return modes
        off_root = np.asarray(p.station) > 0
        pitch = np.asarray(p.pitch_inertia + p.mass * (p.chordwise**2 + p.vertical**2))
        rotary = {k: int(np.sum(off_root & (np.asarray(getattr(p, k)) > 0)))
                  for k in ("flap_inertia", "lag_inertia")}
        carriers = {
            "flap": (np.asarray(self.mass), int(np.sum(off_root)) + rotary["flap_inertia"]),
            "lag": (np.asarray(self.mass), int(np.sum(off_root)) + rotary["lag_inertia"]),
            "torsion": (np.asarray(self.inertia), int(np.sum(off_root & (pitch > 0)))),
        }
        for field, (distributed, limit) in carriers.items():
            count = getattr(modes, field)
            if not np.any(distributed > 0) and count > limit:
                raise AerojaxInputError(
                    f"modes.{field} = {count} is not allowed for {self.name}: its {field} "
                    f"inertia is lumped in concentrated masses that allow at most {limit} "
                    "functions (more would make the mass matrix singular)")
        return modes

    @property
    def reference_length(self) -> Float[Array, ""]:
        return self.span

    def prepared(self, modes) -> SpanwiseWing:
        """With finite-element Galerkin functions, the wing carrying its :class:`Basis`
        for ``modes`` (computed once, not at every speed of a search)."""
        if not self.divisions:
            return self
        return PreparedSpanwiseWing(**{f.name: getattr(self, f.name)
                                       for f in dataclasses.fields(SpanwiseWing)},
                                    basis=self._basis(modes), basis_modes=tuple(modes))

    def _basis(self, modes) -> Basis:
        """The Galerkin functions at the quadrature points and at the masses: the
        clamped–free functions (``divisions = 0``) or the finite-element in-vacuo modes."""
        nf, nt, nl = modes
        if self.divisions:
            return fe_basis(self, Modes(*modes), self.divisions)
        span = self.span
        x, weight, element = self._points()
        xi, xp = x / span, self.masses.station / span
        return Basis(
            x=x, weight=weight, element=element,
            psi=_bending(xi, nf), psi2=_bending(xi, nf, 2) / span**2,
            phi=_torsion(xi, nt), phi1=_torsion(xi, nt, 1) / span,
            lag=_bending(xi, nl), lag2=_bending(xi, nl, 2) / span**2,
            psi_p=_bending(xp, nf), psi1_p=_bending(xp, nf, 1) / span,
            phi_p=_torsion(xp, nt), lag_p=_bending(xp, nl), lag1_p=_bending(xp, nl, 1) / span)

    def structural_system(self, modes, *, include_lag: bool = True) -> ModalSystem:
        """Ritz M, C, K on the Galerkin functions (docs/theory.md §11.1)."""
        nf, nt, nl = modes
        b = self._basis(modes)
        col = {k: self._column(k)[b.element] for k in ELEMENT_RULES}

        def inner(weight, f, g):
            return jnp.einsum("q,qi,qj->ij", b.weight * weight, f, g)

        p = self.masses
        down = jnp.concatenate([b.psi_p + p.spanwise[:, None] * b.psi1_p,
                                p.chordwise[:, None] * b.phi_p], axis=1)  # (P, nf+nt)
        flap_rot = jnp.concatenate([b.psi1_p, jnp.zeros_like(b.phi_p)], axis=1)
        pitch = jnp.concatenate([jnp.zeros_like(b.psi_p), b.phi_p], axis=1)
        pitch_inertia = p.pitch_inertia + p.mass * p.vertical**2

        def points(weight, a):
            return jnp.einsum("p,pi,pj->ij", weight, a, a)

        static = col["mass"] * col["cg_offset"]
        mass = (jnp.block([[inner(col["mass"], b.psi, b.psi), inner(static, b.psi, b.phi)],
                           [inner(static, b.phi, b.psi), inner(col["inertia"], b.phi, b.phi)]])
                + points(p.mass, down) + points(p.flap_inertia, flap_rot)
                + points(pitch_inertia, pitch))
        zero = jnp.zeros((nf, nt))
        damping = jnp.block([[inner(col["c_flap"], b.psi, b.psi), zero],
                             [zero.T, inner(col["c_torsion"], b.phi, b.phi)]])
        stiffness = jnp.block([[inner(col["ei_flap"], b.psi2, b.psi2), zero],
                               [zero.T, inner(col["gj"], b.phi1, b.phi1)]])
        lag_p = b.lag_p + p.spanwise[:, None] * b.lag1_p
        full = ModalSystem(
            with_lag(mass, inner(col["mass"], b.lag, b.lag) + points(p.mass, lag_p)
                     + points(p.lag_inertia, b.lag1_p)),
            with_lag(damping, inner(col["c_lag"], b.lag, b.lag)),
            with_lag(stiffness, inner(col["ei_lag"], b.lag2, b.lag2)),
        )
        if self.modal_damping.shape[0]:
            full = ModalSystem(full.mass, full.damping + modal_damping(
                full, nf + nt, self.modal_damping), full.stiffness)
        if include_lag:
            return full
        n = nf + nt
        return ModalSystem(full.mass[:n, :n], full.damping[:n, :n], full.stiffness[:n, :n])

    def strip_projection(self, modes):
        """The projection of a strip operator the same along the span: on the clamped–free
        functions the uniform wing's (docs/theory.md §3.3), on the finite-element modes
        the same with their Gram matrices."""
        if not self.divisions:
            from_uniform = Modes(*modes)
            ints = mode_integrals(*from_uniform)
            return lambda section: project(section, self.span, from_uniform, ints)
        return _projection(self._grams(modes))

    def weight(self, modes) -> Float[Array, "2 n"]:
        """Generalized weight per unit acceleration along +w and +v [kg]: the element
        mass and static moment integrated with the Galerkin functions, plus each
        concentrated mass at its centre (docs/theory.md §13.1)."""
        nf, nt, nl = modes
        b = self._basis(modes)
        m = self._column("mass")[b.element]
        static = m * self._column("cg_offset")[b.element]
        p = self.masses
        down = jnp.concatenate([b.psi_p + p.spanwise[:, None] * b.psi1_p,
                                p.chordwise[:, None] * b.phi_p], axis=1)  # (P, nf+nt)
        aft = b.lag_p + p.spanwise[:, None] * b.lag1_p
        vertical = jnp.concatenate([(b.weight * m) @ b.psi, (b.weight * static) @ b.phi])
        chordwise = (b.weight * m) @ b.lag + p.mass @ aft
        return jnp.stack([jnp.concatenate([vertical + p.mass @ down, jnp.zeros(nl)]),
                          jnp.concatenate([jnp.zeros(nf + nt), chordwise])])

    def line_loads(self, modes):
        """Strip loads per part (one part, or one per element of a tapered wing)
        integrated with the Galerkin functions over the elements' quadrature points."""
        b = self._basis(modes)
        part = jnp.asarray(b.element) if self.strip_count > 1 else jnp.zeros_like(b.element)
        nl = modes[2]

        def project_loads(loads):
            at = loads[part]  # (Q, 2)
            return jnp.concatenate([(b.weight * at[:, 0]) @ b.psi,
                                    (b.weight * at[:, 1]) @ b.phi, jnp.zeros(nl)])

        return project_loads

    def strips(self, modes) -> StripParts:
        """One part per element of a tapered wing (Gram matrices over the element's
        quadrature points), else one for the span (docs/theory.md §11.1)."""
        if self.strip_count == 1:
            project = self.strip_projection(modes)
            b, a = (jnp.reshape(getattr(self, k), (-1,))[:1] for k in ("chord", "a_h"))
            return StripParts(b / 2, a, lambda sections: project(sections[0])[None])
        return StripParts(self._column("chord") / 2, self._column("a_h"),
                          _projection(self._grams(modes, per_element=True), batched=True))

    def _grams(self, modes, *, per_element: bool = False):
        """Gram matrices ∫ f g dx of the flap and torsion functions [m], as 2×2 nested
        lists of blocks; ``per_element``: each block has a leading element axis."""
        b = self._basis(modes)
        if per_element:
            part = jnp.asarray(b.element)[:, None] == jnp.arange(self.n_elements)[None, :]
            return [[jnp.einsum("q,qe,qi,qj->eij", b.weight, part, f, g) for g in (b.psi, b.phi)]
                    for f in (b.psi, b.phi)]
        return [[jnp.einsum("q,qi,qj->ij", b.weight, f, g) for g in (b.psi, b.phi)]
                for f in (b.psi, b.phi)]

    def nonlinear_potential(self, q: Float[Array, " n"], modes) -> Float[Array, ""]:
        """∫(EI_lag − EI_flap)(x) w'' θ v'' dx (docs/theory.md §3.5, §11.1) [J]."""
        nf, nt, nl = modes
        w, t, v = jnp.split(q, [nf, nf + nt])
        b = self._basis(modes)
        delta = (self._column("ei_lag") - self._column("ei_flap"))[b.element]
        return jnp.sum(b.weight * delta * (b.psi2 @ w) * (b.phi @ t) * (b.lag2 @ v))

    def field_shapes(self, modes, xi) -> Float[Array, "3 k n"]:
        """Rows mapping q to the flap [m], twist [rad] and lag [m] at span fractions ``xi``."""
        if not self.divisions:
            return Modes(*modes).field_shapes(xi)
        return fe_field_rows(self._basis(modes), jnp.asarray(xi, dtype=jnp.float64) * self.span)

    def rest_state(self, modes) -> Float[Array, " 2n"]:
        """At rest with 1 mm of tip flap in flap mode 1 (:func:`~aerojax.tip_flap_state`)."""
        if not self.divisions:
            return tip_flap_state(modes)
        tip = self.tip_shapes(modes)[0, 0]
        return jnp.zeros(2 * Modes(*modes).total).at[0].set(1e-3 / tip)


class PreparedSpanwiseWing(SpanwiseWing):
    """A :class:`SpanwiseWing` with its finite-element Galerkin functions computed for
    one set of mode counts (:meth:`SpanwiseWing.prepared`; internal to the solvers)."""

    basis: Basis = None
    basis_modes: tuple = eqx.field(static=True, default=())

    def _basis(self, modes) -> Basis:
        if tuple(modes) != self.basis_modes:
            raise AerojaxInputError(
                f"modes = {tuple(modes)!r} is not allowed here: this wing was prepared for "
                f"{self.basis_modes!r}")
        return self.basis

    def prepared(self, modes) -> SpanwiseWing:
        return self if tuple(modes) == self.basis_modes else super().prepared(modes)


def _projection(grams, *, batched: bool = False):
    """The projection of a 2×2 strip operator with the Gram blocks ``grams``; ``batched``:
    of one operator per part, (G, 2, 2), with blocks (G, ·, ·) → (G, n, n)."""
    if not batched:
        return lambda section: jnp.block([[section[i, j] * grams[i][j] for j in range(2)]
                                          for i in range(2)])
    return lambda sections: jnp.concatenate(
        [jnp.concatenate([sections[:, i, j, None, None] * grams[i][j] for j in range(2)],
                         axis=-1) for i in range(2)], axis=-2)


def uniform_as_spanwise(wing: Wing, n_elements: int = 1) -> SpanwiseWing:
    """A uniform :class:`~aerojax.Wing` as a station table of ``n_elements`` equal
    elements on the uniform wing's Galerkin functions (``divisions = 0``): the same model,
    its analyses agree to rounding."""
    if isinstance(n_elements, bool) or not isinstance(n_elements, int) or not \
            1 <= n_elements <= 10_000:
        raise AerojaxInputError(
            f"n_elements = {n_elements!r} is not allowed: it must be an integer in 1..10000")
    ones = jnp.ones(n_elements)
    return SpanwiseWing(
        stations=jnp.linspace(0.0, 1.0, n_elements + 1) * wing.span,
        mass=wing.mass * ones, inertia=wing.inertia * ones,
        cg_offset=wing.x_alpha * wing.semichord * ones, ei_flap=wing.ei_flap * ones,
        ei_lag=wing.ei_lag * ones, gj=wing.gj * ones, c_flap=wing.c_flap * ones,
        c_lag=wing.c_lag * ones, c_torsion=wing.c_torsion * ones, chord=wing.chord,
        a_h=wing.a_h, rho=wing.rho, pitch_rate_moment=wing.pitch_rate_moment,
        name=wing.name, divisions=0)


__all__ = ["MAX_MODES", "PointMasses", "SpanwiseWing", "no_point_masses",
           "uniform_as_spanwise"]
