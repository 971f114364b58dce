"""The geometrically exact beam (docs/theory.md §14): large displacements and rotations,
small strains, finite elements along a straight reference axis.

Frame (the wing's, docs/theory.md §1): b₁ along the span (root to tip), b₂ aft (the lag
direction v), b₃ = b₁ × b₂ down (the flap direction w); a rotation about b₁ is nose up.
Each node carries its displacement u [m] and its rotation, as Wiener–Milenković
parameters c (:mod:`aerojax.model.rotation`); the root node is clamped. The coordinates
are ``q`` of shape (N, 6), ``q[k] = (u, c)`` of node k + 1 (N elements).

Element e between nodes a and b, of undeformed length ℓ, has the strains of Reissner's
beam at its midpoint (one-point reduced quadrature, free of shear locking):

    Γ = R_mᵀ (x_b − x_a)/ℓ − b₁,     κ = φ(R_aᵀ R_b)/ℓ,

with R_m the rotation halfway from R_a to R_b and φ(·) the rotation vector; the strain
energy is ½ ℓ εᵀ S ε, ε = (Γ₁, Γ₂, Γ₃, κ₁, κ₂, κ₃): extension, the two shears, torsion,
flap and lag bending, S the 6×6 sectional stiffness (:data:`STRAIN_NAMES`). The element is
exact for constant strains (a circular arc under a tip moment) and converges as 1/N².
Kinetic energy and weight come from the centre-of-mass line interpolated linearly between
the nodes (x + R d at each node, d the section's offset) and the nodal angular velocities
interpolated likewise (two Gauss points per element); concentrated masses are rigid bodies
on their node.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from aerojax.core.errors import AerojaxInputError, check_static_number, is_concrete, to_f64
from aerojax.model import rotation
from aerojax.model.spanwise import SpanwiseWing, no_point_masses
from aerojax.model.wing import NondimensionalWing, Wing

#: The order of the strains in the sectional stiffness S.
STRAIN_NAMES = ("extension", "shear aft", "shear down", "torsion", "flap bending",
                "lag bending")
#: Extension and shear stiffness where a table gives none [N]: this many times the largest
#: bending or torsion stiffness over the span squared, so that the beam is inextensible
#: and shear-rigid to about 1e-6 of its bending deflection.
RIGID_FACTOR = 1e6
#: Default number of elements.
DEFAULT_ELEMENTS = 32
#: Gauss points per element of the kinetic energy and the weight (exact for the
#: quadratic integrands of the linearly interpolated centre-of-mass line), as fractions of
#: the element from its first node, and their weights (summing to 1).
_POINTS, _WEIGHTS = np.polynomial.legendre.leggauss(2)
_POINTS, _WEIGHTS = 0.5 * (_POINTS + 1.0), 0.5 * _WEIGHTS

Coordinates = Float[Array, "n 6"]


class ExactBeam(eqx.Module):
    """A cantilever as a geometrically exact beam (SI units; see the module docstring).

    Attributes:
        nodes: node positions along the undeformed reference axis [m], from 0 (root).
        stiffness: sectional stiffness per element, shape (N, 6, 6) [N, N·m, N·m²], in the
            order of :data:`STRAIN_NAMES`.
        mass: mass per length per element [kg/m].
        cg_offset: centre of mass aft of the reference axis per element [m].
        rotary_inertia: per element, inertia per length about the centre of mass about
            b₁ (torsion), b₂ and b₃, shape (N, 3) [kg·m].
        point_node, point_mass, point_offset, point_inertia: concentrated masses: their
            node (static), mass [kg], centre-of-mass offset in the node's frame (b₁, b₂,
            b₃) [m], principal inertias about b₁, b₂, b₃ [kg·m²].
        chord, a_h: chord [m] and reference axis aft of mid-chord [semi-chords] per
            element (the strip aerodynamics').
        lift_slope, moment_slope: per element, the section's normal-force curve slope
            and quarter-chord moment curve slope [1/rad] (default 2π and 0).
        rho: air density [kg/m³].
        damping: per element, the viscous damping per length of flap, twist and lag
            (c_flap [N·s/m²], c_torsion [N·s], c_lag [N·s/m²]; the wing's).
        pitch_rate_moment: (static) the paper's extra pitch-rate moment in the unsteady
            strips (the wing's, docs/theory.md §5.1).
        name: a label.
    """

    nodes: Float[Array, " n1"]
    stiffness: Float[Array, "n 6 6"]
    mass: Float[Array, " n"]
    cg_offset: Float[Array, " n"]
    rotary_inertia: Float[Array, "n 3"]
    point_mass: Float[Array, " p"]
    point_offset: Float[Array, "p 3"]
    point_inertia: Float[Array, "p 3"]
    chord: Float[Array, " n"]
    a_h: Float[Array, " n"]
    lift_slope: Float[Array, " n"]
    moment_slope: Float[Array, " n"]
    rho: Float[Array, ""]
    damping: Float[Array, "n 3"]
    point_node: tuple = eqx.field(static=True, default=())
    pitch_rate_moment: bool = eqx.field(static=True, default=False)
    name: str = eqx.field(static=True, default="exact beam")

    @property
    def n_elements(self) -> int:
        return int(np.shape(self.nodes)[0]) - 1

    @property
    def span(self):
        return self.nodes[-1]

    @property
    def lengths(self) -> Float[Array, " n"]:
        return jnp.diff(self.nodes)

    def rest(self) -> Coordinates:
        """The undeformed beam: q = 0."""
        return jnp.zeros((self.n_elements, 6))

    # kinematics ---------------------------------------------------------------------
    def positions(self, q: Coordinates) -> Float[Array, "n1 3"]:
        """Deformed node positions x = X + u [m], root included."""
        reference = jnp.stack([self.nodes, jnp.zeros_like(self.nodes),
                               jnp.zeros_like(self.nodes)], -1)
        return reference + jnp.concatenate([jnp.zeros((1, 3)), q[:, :3]])

    def quaternions(self, q: Coordinates) -> Float[Array, "n1 4"]:
        """Node rotations as unit quaternions, root (identity) included."""
        c = jnp.concatenate([jnp.zeros((1, 3)), q[:, 3:]])
        return rotation.quaternion(c)

    def rotations(self, q: Coordinates) -> Float[Array, "n1 3 3"]:
        """Node rotation matrices R (material frame → wing frame), root included."""
        return rotation.matrix(self.quaternions(q))

    def _relative(self, q: Coordinates):
        """Each element's end quaternions' relative rotation and its midpoint frame."""
        p = self.quaternions(q)
        relative = rotation.multiply(rotation.conjugate(p[:-1]), p[1:])
        return relative, rotation.matrix(rotation.multiply(p[:-1], rotation.half(relative)))

    def midpoint_frames(self, q: Coordinates) -> Float[Array, "n 3 3"]:
        """Each element's section frame at its midpoint, R_m (columns: the deformed span
        tangent, chord aft and section normal down, in the wing frame)."""
        return self._relative(q)[1]

    def strains(self, q: Coordinates) -> Float[Array, "n 6"]:
        """ε = (Γ, κ) of each element (see the module docstring)."""
        x = self.positions(q)
        relative, middle = self._relative(q)
        chord = (x[1:] - x[:-1]) / self.lengths[:, None]
        gamma = jnp.einsum("eji,ej->ei", middle, chord) - jnp.array([1.0, 0.0, 0.0])
        kappa = rotation.rotation_vector(relative) / self.lengths[:, None]
        return jnp.concatenate([gamma, kappa], -1)

    def strain_energy(self, q: Coordinates) -> Float[Array, ""]:
        """U = Σ ½ ℓ εᵀ S ε [J]."""
        eps = self.strains(q)
        return 0.5 * jnp.sum(self.lengths * jnp.einsum("ei,eij,ej->e", eps, self.stiffness,
                                                       eps))

    def _element_offsets(self) -> Float[Array, "n 3"]:
        return jnp.stack([jnp.zeros_like(self.cg_offset), self.cg_offset,
                          jnp.zeros_like(self.cg_offset)], -1)

    def mass_points(self, q: Coordinates) -> Float[Array, "p 3"]:
        """Where the mass is [m]: the distributed mass at its Gauss points, then the
        concentrated masses (their masses: :meth:`point_masses`)."""
        x, r = self.positions(q), self.rotations(q)
        d = self._element_offsets()
        ends = (x[:-1] + jnp.einsum("eij,ej->ei", r[:-1], d),
                x[1:] + jnp.einsum("eij,ej->ei", r[1:], d))
        points = [(1 - s) * ends[0] + s * ends[1] for s in _POINTS]
        node = np.asarray(self.point_node, dtype=int)
        concentrated = x[node] + jnp.einsum("pij,pj->pi", r[node], self.point_offset)
        return jnp.concatenate(points + [concentrated])

    def point_masses(self) -> Float[Array, " p"]:
        """The masses [kg] at :meth:`mass_points`: weight × length × mass per length, then
        the concentrated masses."""
        return jnp.concatenate([w * self.lengths * self.mass for w in _WEIGHTS]
                               + [self.point_mass])

    def weight_potential(self, q: Coordinates, gravity: Float[Array, " 3"]):
        """−Σ m g·p [J]: the potential of the weight under the acceleration ``gravity``
        (a vector in the wing frame [m/s²])."""
        return -jnp.sum(self.point_masses() * (self.mass_points(q) @ gravity))

    def mass_matrix(self, q: Coordinates) -> Float[Array, "6n 6n"]:
        """The mass matrix about the configuration q, on the flattened coordinates:
        ½ q̇ᵀ M q̇ is the kinetic energy of the interpolated centre-of-mass line, the
        rotary inertias and the concentrated masses."""
        points = jax.jacfwd(lambda v: self.mass_points(v.reshape(q.shape)))(
            q.reshape(-1))  # (P, 3, n)
        translation = jnp.einsum("p,pin,pim->nm", self.point_masses(), points, points)
        omega = _node_rows(q, _material_tangent)  # (N+1, 3, n): ω = axial(Rᵀ Ṙ) per node
        rotary = 0.0
        for s, w in zip(_POINTS, _WEIGHTS, strict=True):
            w_e = (1 - s) * omega[:-1] + s * omega[1:]
            inertia = w * self.lengths[:, None] * self.rotary_inertia
            rotary = rotary + jnp.einsum("ei,ein,eim->nm", inertia, w_e, w_e)
        node = np.asarray(self.point_node, dtype=int)
        point = jnp.einsum("pi,pin,pim->nm", self.point_inertia, omega[node], omega[node])
        return translation + rotary + point

    def nodal_forces(self, q: Coordinates, forces, moments, *,
                     follower: bool = False) -> Coordinates:
        """The generalized forces of forces [N] and moments [N·m] at the nodes, shape
        (N + 1, 3) each (root included; it takes them itself): the virtual work
        Σ F·δx + M·δψ on the coordinates. ``follower``: given in each node's undeformed
        section frame, they turn with it (F → R F, and M works on the material virtual
        rotation)."""
        c = q[:, 3:]
        r = rotation.rotation_matrix(c)
        f, m = forces[1:], moments[1:]
        if follower:
            f = jnp.einsum("kij,kj->ki", r, f)
            tangent = jax.vmap(_material_tangent)(c)
        else:
            tangent = jax.vmap(_spatial_tangent)(c)
        return jnp.concatenate([f, jnp.einsum("kij,ki->kj", tangent, m)], -1)

    def section_rows(self, q: Coordinates) -> Float[Array, "n 3 m"]:
        """Per element, the rows mapping δq (flattened) to the midpoint section's
        incremental plunge δw = t₃·δx (down), pitch δθ = t₁·δψ (nose up, δψ the virtual
        rotation) and lag δv = t₂·δx (aft), each the mean of the element's two nodes: the
        (w, θ) on which the strip operators of docs/theory.md §5 act, in the deformed
        section's frame, and v."""
        n = self.n_elements
        frames = self.midpoint_frames(q)
        displacement = jnp.concatenate([jnp.zeros((1, 3, 6 * n)),
                                        jnp.eye(6 * n).reshape(n, 6, 6 * n)[:, :3]])
        rotation_rows = _node_rows(q, _spatial_tangent)  # δψ per node
        mid_x = 0.5 * (displacement[:-1] + displacement[1:])
        mid_psi = 0.5 * (rotation_rows[:-1] + rotation_rows[1:])
        plunge = jnp.einsum("ei,eim->em", frames[..., 2], mid_x)
        pitch = jnp.einsum("ei,eim->em", frames[..., 0], mid_psi)
        lag = jnp.einsum("ei,eim->em", frames[..., 1], mid_x)
        return jnp.stack([plunge, pitch, lag], 1)

    def damping_matrix(self, q: Coordinates) -> Float[Array, "m m"]:
        """The viscous structural damping about q: ½ q̇ᵀ C q̇ = Σ ½ ℓ (c_w ẇ² + c_θ θ̇² +
        c_v v̇²) of the element midpoints' section motions (:meth:`section_rows`)."""
        rows = self.section_rows(q)
        return jnp.einsum("eam,ea,ean->mn", rows, self.lengths[:, None] * self.damping, rows)


def _material_tangent(c):
    """T(c): ω = T ċ, the angular velocity in the rotated frame, axial(Rᵀ ∂R/∂c ċ)."""
    r = rotation.rotation_matrix(c)
    dr = jax.jacfwd(rotation.rotation_matrix)(c)  # (3, 3, 3): ∂R_ij/∂c_k
    return rotation.axial(jnp.einsum("li,ljk->kij", r, dr)).T


def _spatial_tangent(c):
    """R(c) T(c): the virtual rotation in the fixed frame, axial(∂R/∂c δc Rᵀ)."""
    return rotation.rotation_matrix(c) @ _material_tangent(c)


def _node_rows(q, tangent):
    """Per node, the 3 × 6N rows that ``tangent(c)`` (3 × 3) gives on its own rotation
    coordinates, zero elsewhere; the root's rows are zero."""
    n = q.shape[0]
    blocks = jax.vmap(tangent)(q[:, 3:])  # (n, 3, 3)
    rows = jnp.zeros((n, 3, n, 6)).at[jnp.arange(n), :, jnp.arange(n), 3:].set(blocks)
    return jnp.concatenate([jnp.zeros((1, 3, 6 * n)), rows.reshape(n, 3, 6 * n)])


# construction from the wing descriptions ------------------------------------------------

def _rigid(scale, span):
    return RIGID_FACTOR * scale / span**2


def _section_stiffness(ea, ga, gj, ei_flap, ei_lag):
    """Diagonal 6×6 sectional stiffnesses, one per element."""
    diagonal = jnp.stack([ea, ga, ga, gj, ei_flap, ei_lag], -1)
    return diagonal[:, :, None] * jnp.eye(6)


def _mesh(stations: np.ndarray, extra: np.ndarray, elements: int) -> np.ndarray:
    """Nodes: the table's stations and the concentrated masses' stations, each interval
    cut into pieces of about span/elements."""
    span = stations[-1]
    knots = np.unique(np.concatenate([stations, extra]))
    nodes = [knots[:1]]
    for a, b in zip(knots[:-1], knots[1:], strict=True):
        pieces = max(1, int(round(elements * (b - a) / span)))
        nodes.append(np.linspace(a, b, pieces + 1)[1:])
    return np.concatenate(nodes)


def exact_beam(wing, *, elements: int = DEFAULT_ELEMENTS, extension_stiffness=None,
               shear_stiffness=None, strip_coefficients=None,
               section_stiffness=None) -> ExactBeam:
    """The geometrically exact beam of a :class:`~aerojax.Wing`,
    :class:`~aerojax.NondimensionalWing` or :class:`~aerojax.SpanwiseWing`, with about
    ``elements`` finite elements (the table's stations and the concentrated masses are
    nodes). The stiffnesses EI_flap, EI_lag, GJ, the mass, torsional inertia and centre of
    mass are the wing's (the rotary inertias of the bending sections are zero, as in its
    Euler–Bernoulli model); extension and shear are rigid (:data:`RIGID_FACTOR`) unless
    ``extension_stiffness`` / ``shear_stiffness`` [N] are given. The viscous damping per
    length is carried over; the modal damping of a SpanwiseWing is not.
    ``strip_coefficients``: ``(span positions [m],
    normal-force slopes, quarter-chord moment slopes [1/rad])``, interpolated linearly at
    the element midpoints (e.g. :func:`aerojax.model.real_wings.pazy_strip_coefficients`);
    default 2π and 0 everywhere. ``section_stiffness``: the full sectional stiffness per
    table element, shape (table elements, 6, 6) in the order of :data:`STRAIN_NAMES`
    (e.g. :func:`aerojax.model.real_wings.pazy_section_stiffness`, the couplings of the
    Pazy table), replacing the wing's diagonal GJ, EI_flap, EI_lag; zero shear entries
    take the extension stiffness (rigid where that is zero too)."""
    check_static_number("elements", elements, integer=True, minimum=1)
    if isinstance(wing, NondimensionalWing):
        wing = wing.to_wing()
    if isinstance(wing, Wing):
        wing = SpanwiseWing(
            stations=jnp.stack([jnp.zeros_like(wing.span), wing.span]), mass=wing.mass,
            inertia=wing.inertia, cg_offset=wing.x_alpha * wing.semichord,
            ei_flap=wing.ei_flap, ei_lag=wing.ei_lag, gj=wing.gj, chord=wing.chord,
            c_flap=wing.c_flap, c_lag=wing.c_lag, c_torsion=wing.c_torsion,
            a_h=wing.a_h, masses=no_point_masses(), rho=wing.rho,
            pitch_rate_moment=wing.pitch_rate_moment, name=wing.name, divisions=0)
    if not isinstance(wing, SpanwiseWing):
        raise AerojaxInputError(
            f"wing = {wing!r} is not allowed: the exact beam is built from an aerojax.Wing, "
            "NondimensionalWing or SpanwiseWing")
    if not is_concrete(wing.stations) or not is_concrete(wing.masses.station):
        raise AerojaxInputError(
            "wing.stations and wing.masses.station must be concrete numbers: they define "
            "the exact beam's mesh (its other properties may be traced)")
    stations = np.asarray(wing.stations)
    p = wing.masses
    mass_stations = np.broadcast_to(np.asarray(p.station), (p.count,))
    nodes = _mesh(stations, mass_stations, elements)
    middle = 0.5 * (nodes[:-1] + nodes[1:])
    table = np.clip(np.searchsorted(stations, middle, side="right") - 1, 0,
                    wing.n_elements - 1)

    def column(name):
        return jnp.broadcast_to(getattr(wing, name), (wing.n_elements,))[table]

    mass, inertia, offset = column("mass"), column("inertia"), column("cg_offset")
    gj, ei_flap, ei_lag = column("gj"), column("ei_flap"), column("ei_lag")
    span = float(stations[-1])
    scale = jnp.max(jnp.stack([gj, ei_flap, ei_lag]))
    ea = _rigid(scale, span) if extension_stiffness is None else to_f64(extension_stiffness)
    ga = _rigid(scale, span) if shear_stiffness is None else to_f64(shear_stiffness)
    ones = jnp.ones(len(middle))
    if section_stiffness is None:
        stiffness = _section_stiffness(ea * ones, ga * ones, gj, ei_flap, ei_lag)
    else:
        table_stiffness = to_f64(section_stiffness)
        if jnp.shape(table_stiffness) != (wing.n_elements, 6, 6):
            raise AerojaxInputError(
                f"section_stiffness has shape {jnp.shape(table_stiffness)}, which is not "
                f"allowed: it must be ({wing.n_elements}, 6, 6), one 6×6 matrix per table "
                "element")
        full = table_stiffness[table]
        shear = jnp.arange(1, 3)
        # missing shear stiffness: that of extension where the table gives it (a shear
        # far stiffer than the extension makes Newton's first steps overshoot), else rigid
        fill = jnp.where(full[:, :1, 0] > 0, full[:, :1, 0], ga)
        stiffness = full.at[:, shear, shear].set(
            jnp.where(full[:, shear, shear] > 0, full[:, shear, shear], fill))
    zero = jnp.zeros_like(mass)
    rotary = jnp.stack([inertia - mass * offset**2, zero, zero], -1)
    point_node = tuple(int(np.argmin(np.abs(nodes - s))) for s in mass_stations)
    count = p.count

    def point(name):
        return jnp.broadcast_to(getattr(p, name), (count,))

    # offsets in the node's frame: spanwise along b1, aft along b2, up = -b3
    point_offset = jnp.stack([point("spanwise"), point("chordwise"), -point("vertical")], -1)
    point_inertia = jnp.stack([point("pitch_inertia"), point("flap_inertia"),
                               point("lag_inertia")], -1)
    if strip_coefficients is None:
        lift_slope, moment_slope = 2 * jnp.pi * ones, 0.0 * ones
    else:
        where, lift, moment = (np.asarray(v, dtype=float) for v in strip_coefficients)
        if not (where.shape == lift.shape == moment.shape and where.ndim == 1
                and np.all(np.diff(where) >= 0) and np.all(np.isfinite(lift))
                and np.all(np.isfinite(moment))):
            raise AerojaxInputError(
                "strip_coefficients is not allowed as given: it must be three equal-length "
                "columns (span positions [m], increasing; normal-force slopes; moment "
                "slopes [1/rad]) of finite numbers")
        lift_slope = jnp.asarray(np.interp(middle, where, lift))
        moment_slope = jnp.asarray(np.interp(middle, where, moment))
    return ExactBeam(
        nodes=jnp.asarray(nodes), stiffness=stiffness, mass=mass, cg_offset=offset,
        rotary_inertia=rotary, point_mass=point("mass"),
        point_offset=point_offset.reshape(count, 3),
        point_inertia=point_inertia.reshape(count, 3), chord=column("chord"),
        a_h=column("a_h"), lift_slope=lift_slope, moment_slope=moment_slope, rho=wing.rho,
        damping=jnp.stack([column("c_flap"), column("c_torsion"), column("c_lag")], -1),
        point_node=point_node, pitch_rate_moment=bool(wing.pitch_rate_moment),
        name=f"{wing.name} (exact beam)")


# loads --------------------------------------------------------------------------------

class BeamLoads(eqx.Module):
    """Static loads on an exact beam (SI units; vectors in the wing's root frame: b₁ span,
    b₂ aft, b₃ down).

    Attributes:
        root_angle: α₀ [rad], the incidence of the wing's root (nose up): the air meets it
            at α₀, and gravity, down in the air's frame, has the components g sin α₀ along
            b₂ and g cos α₀ along b₃ (as :class:`~aerojax.StaticLoads`).
        gravity: g [m/s²] ≥ 0.
        force: a concentrated force at ``node`` [N] (e.g. (0, 0, −P): P up).
        moment: a concentrated moment at ``node`` [N·m] (about b₁: nose up).
        node: the loaded node (static; −1 the tip).
        follower: (static) False: ``force`` and ``moment`` keep their direction (dead
            loads); True: they turn with the node's section (given in its undeformed
            frame).
    """

    root_angle: Float[Array, ""] = eqx.field(converter=to_f64, default=0.0)
    gravity: Float[Array, ""] = eqx.field(converter=to_f64, default=0.0)
    force: Float[Array, " 3"] = eqx.field(converter=to_f64, default=(0.0, 0.0, 0.0))
    moment: Float[Array, " 3"] = eqx.field(converter=to_f64, default=(0.0, 0.0, 0.0))
    node: int = eqx.field(static=True, default=-1)
    follower: bool = eqx.field(static=True, default=False)

    def __check_init__(self):
        for name in ("root_angle", "gravity", "force", "moment"):
            value = getattr(self, name)
            vector = name in ("force", "moment")
            if not isinstance(value, jax.Array) or (vector and jnp.shape(value)[-1:] != (3,)):
                raise AerojaxInputError(
                    f"{name} = {value!r} is not allowed: it must be "
                    + ("a 3-vector in the wing frame (span, aft, down)" if vector
                       else "a number"))
            if is_concrete(value) and not np.all(np.isfinite(np.asarray(value))):
                raise AerojaxInputError(
                    f"{name} = {np.asarray(value).tolist()!r} is not allowed: it must be "
                    "finite")
        if is_concrete(self.gravity) and np.any(np.asarray(self.gravity) < 0):
            raise AerojaxInputError(f"gravity = {float(self.gravity)!r} is not allowed: it "
                                    "must be >= 0 [m/s²]")
        if is_concrete(self.root_angle) and np.any(np.abs(self.root_angle) > np.pi / 2):
            raise AerojaxInputError(f"root_angle = {float(self.root_angle)!r} is not "
                                    "allowed: it must be in [-π/2, π/2] rad")
        if isinstance(self.node, bool) or not isinstance(self.node, int):
            raise AerojaxInputError(f"node = {self.node!r} is not allowed: it must be an "
                                    "integer node index (-1: the tip)")
        if not isinstance(self.follower, bool):
            raise AerojaxInputError(f"follower = {self.follower!r} is not allowed: it must "
                                    "be a bool")

    @property
    def gravity_vector(self) -> Float[Array, " 3"]:
        """The acceleration of gravity in the wing frame [m/s²]."""
        a = self.root_angle
        return self.gravity * jnp.stack([jnp.zeros_like(a), jnp.sin(a), jnp.cos(a)])

    def scaled(self, factor) -> BeamLoads:
        """The loads times ``factor`` (a continuation parameter): the root angle, gravity
        and the concentrated loads."""
        return BeamLoads(self.root_angle * factor, self.gravity * factor,
                         self.force * factor, self.moment * factor, node=self.node,
                         follower=self.follower)


def beam_loads(beam: ExactBeam, loads) -> BeamLoads:
    """The :class:`BeamLoads` of a :class:`~aerojax.StaticLoads` (root angle α₀, gravity
    g, a force up and a nose-up moment at ``load_station``; dead loads) on ``beam``; a
    :class:`BeamLoads` is returned as it is."""
    if isinstance(loads, BeamLoads):
        return loads
    from aerojax.model.loads import StaticLoads

    if not isinstance(loads, StaticLoads):
        raise AerojaxInputError(f"loads = {loads!r} is not allowed: it must be an "
                                "aerojax.StaticLoads or a BeamLoads")
    if not is_concrete(loads.load_station):
        raise AerojaxInputError("loads.load_station must be a concrete number for the exact "
                                "beam (it picks the loaded node)")
    nodes = np.asarray(beam.nodes)
    where = float(loads.load_station) * nodes[-1]
    node = int(np.argmin(np.abs(nodes - where)))
    if abs(nodes[node] - where) > 1e-9 * nodes[-1]:
        raise AerojaxInputError(
            f"loads.load_station = {float(loads.load_station)!r} is not allowed for this "
            "exact beam: the concentrated loads must act at a node (the tip, or a station "
            "of the wing's table)")
    zero = jnp.zeros_like(loads.tip_force)
    return BeamLoads(
        root_angle=loads.root_angle, gravity=loads.gravity,
        force=jnp.stack([zero, zero, -loads.tip_force]),
        moment=jnp.stack([loads.tip_moment, zero, zero]), node=node)


def external_work(beam: ExactBeam, loads: BeamLoads, q: Coordinates) -> Float[Array, ""]:
    """The potential of the conservative loads: weight and dead force, −Σ m g·p − F·x [J]."""
    x = beam.positions(q)[loads.node]
    return beam.weight_potential(q, loads.gravity_vector) - (0.0 if loads.follower
                                                      else loads.force @ x)


def residual(beam: ExactBeam, loads: BeamLoads, q: Coordinates) -> Float[Array, "n 6"]:
    """R(q) = ∂(U + V)/∂q − Q(q), the static equations of the beam (docs/theory.md §14.2):
    U the strain energy, V the potential of weight and dead force, Q the generalized
    forces of the moment (dead: δψ·M) or of the follower force and moment."""
    grad = jax.grad(lambda q_: beam.strain_energy(q_) + external_work(beam, loads, q_))(q)
    zero = jnp.zeros((beam.n_elements + 1, 3))
    moment = zero.at[loads.node].set(loads.moment)
    # a dead force is in the potential; a follower force works like the moment
    force = zero.at[loads.node].set(loads.force) if loads.follower else zero
    return grad - beam.nodal_forces(q, force, moment, follower=loads.follower)
