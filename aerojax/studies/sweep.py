"""Batched parameter sweeps of the stability boundaries (the paper's §3.4, Fig. 33).

:func:`sweep` takes a base wing and a grid over one or more of its fields (e.g. μ × a_h,
Fig. 33(a)) and solves flutter and divergence at every point in one jit-compiled,
vmapped call per chunk of points, so memory stays bounded however large the grid. The
batch is sharded across the devices of this process (``jax.sharding`` mesh over the batch,
``shard_map``): all GPUs of a machine. Across machines (``distributed=True`` after
:func:`initialize_distributed`), each process solves its share of the points on its own
devices and the shares are merged on every process. Results do not depend on the number
of devices or processes.

Optional sensitivities ``∂U_F/∂p`` come from the exact implicit-function-theorem
derivatives of :func:`aerojax.flutter` (forward mode, one pass for all parameters).

Points are never NaN without a reason: ``status`` (a :class:`~aerojax.Status`) says
whether flutter was found below ``u_max``; ``divergence_first`` marks points where the
wing diverges statically before (or without) fluttering.
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Mapping, Sequence
from functools import partial

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import Mesh, NamedSharding, PartitionSpec
from jaxtyping import Array, Bool, Float, Int

from aerojax.aero.models import as_aero
from aerojax.core.compile import THROUGHPUT, jit
from aerojax.core.errors import AerojaxInputError
from aerojax.core.precision import require_x64
from aerojax.linear.boundary import fallback_n_grid
from aerojax.linear.flutter import DEFAULT_N_GRID, Status, check_search, divergence, flutter
from aerojax.model.assembly import check_modes
from aerojax.model.loads import StaticLoads
from aerojax.model.structure import ModelDescription
from aerojax.static.limit import static_limit
from aerojax.studies import parameters

#: Points per jitted call (bounded memory); rounded up to a multiple of the device count.
DEFAULT_CHUNK = 2048


class SweepResult(eqx.Module):
    """Flutter and divergence over a parameter grid (Fig. 33).

    Every array has the grid's shape ``(len(axes[0]), len(axes[1]), …)``.

    Attributes:
        names: the swept fields, in axis order (static).
        axes: the 1-D grid values of each swept field.
        speed: flutter speed U_F [m/s]; inf where ``status != FOUND``.
        frequency: flutter frequency ω_F [rad/s]; NaN where not found.
        status: flutter :class:`~aerojax.Status` code per point.
        divergence_speed: U_D [m/s]; inf where none below u_max.
        divergence_status: divergence :class:`~aerojax.Status` code.
        sensitivities: ``{field: ∂U_F/∂field}`` [m/s per unit of the field] for the
            requested fields; NaN where flutter was not found.
    """

    names: tuple[str, ...] = eqx.field(static=True)
    axes: tuple[Float[Array, " _"], ...]
    speed: Float[Array, ...]
    frequency: Float[Array, ...]
    status: Int[Array, ...]
    divergence_speed: Float[Array, ...]
    divergence_status: Int[Array, ...]
    sensitivities: dict[str, Float[Array, ...]]

    @property
    def frequency_hz(self) -> Float[Array, ...]:
        return self.frequency / (2 * jnp.pi)

    @property
    def found(self) -> Bool[Array, ...]:
        """Flutter found below u_max."""
        return self.status == Status.FOUND

    @property
    def divergence_first(self) -> Bool[Array, ...]:
        """Static divergence occurs at a lower speed than flutter (or flutter not found)."""
        div = self.divergence_status == Status.FOUND
        return div & (self.divergence_speed < self.speed)

    @property
    def critical_speed(self) -> Float[Array, ...]:
        """min(U_F, U_D): the first instability of either kind [m/s]."""
        return jnp.minimum(self.speed, self.divergence_speed)

    def grid(self) -> dict[str, np.ndarray]:
        """Each swept field's value at every point (meshgrid, 'ij' indexing)."""
        mesh = np.meshgrid(*[np.asarray(a) for a in self.axes], indexing="ij")
        return dict(zip(self.names, mesh))


def _check_names(base, names: Sequence[str], what: str) -> None:
    for n in names:
        parameters.check_name(base, n, what)


def _flutter_point(base, names, sens, modes, n_grid, u_max, rtol, aero, values,
                   method="auto"):
    """Flutter and its sensitivities at one grid point (a vector of values)."""
    wing = parameters.with_values(base, {n: values[i] for i, n in enumerate(names)})

    def speed(p):
        res = flutter(parameters.with_values(wing, p), modes, u_max=u_max, n_grid=n_grid, rtol=rtol,
                      aero=aero, method=method)
        return res.speed, res

    start = {n: parameters.get(wing, n) for n in sens}
    if sens:
        grads, res = jax.jacfwd(speed, has_aux=True)(start)
    else:
        res, grads = speed(start)[1], {}
    return res.speed, res.frequency, res.status, grads


def _divergence_point(base, names, sens, modes, n_grid, u_max, rtol, aero, values):
    wing = parameters.with_values(base, {n: values[i] for i, n in enumerate(names)})
    div = divergence(wing, modes, u_max=u_max, n_grid=n_grid, rtol=rtol)
    return div.speed, div.status


def _batched(point, base, values, names, sens, modes, n_grid, u_max, rtol, aero, mesh):
    fn = jax.vmap(partial(point, base, names, sens, modes, n_grid, u_max, rtol, aero))
    if mesh is None:
        return fn(values)
    spec = PartitionSpec("batch")
    # check_vma=False: the search loops carry per-device values with replicated constants
    return jax.shard_map(fn, mesh=mesh, in_specs=spec, out_specs=spec,
                         check_vma=False)(values)


_STATIC = ("names", "sens", "modes", "n_grid", "u_max", "rtol", "aero", "mesh")
# Flutter and divergence are compiled as separate programs, run one after the other
# (each compiles and runs on its own; neither holds a batched LAPACK call, see _dense).
_flutter_chunk = jit(partial(_batched, _flutter_point), profile=THROUGHPUT,
                     static_argnames=_STATIC)
_divergence_chunk = jit(partial(_batched, _divergence_point), profile=THROUGHPUT,
                        static_argnames=_STATIC)
_fallback_point = jit(partial(_flutter_point, method="grid"), static_argnames=_STATIC[:-1])


def _redo_uncertified(base, points, speed, freq, status, grads, names, sens, modes, n_grid,
                      u_max, rtol, aero):
    """Re-solve, one by one, the points whose fast search could not certify its answer
    (``NOT_CONVERGED``) with the searches it falls back to (:func:`aerojax.flutter`:
    the eigenvalue grid, or the count search for Theodorsen), in place."""
    fallback_grid = fallback_n_grid(as_aero(aero), n_grid)
    for i in np.flatnonzero(status == Status.NOT_CONVERGED):
        out = _fallback_point(base, names, sens, modes, fallback_grid, u_max,
                              rtol, aero, jnp.asarray(points[i]))
        speed[i], freq[i], status[i] = (np.asarray(x) for x in out[:3])
        for k in grads:
            grads[k][i] = np.asarray(out[3][k])


def _validate_grid(base, grid: Mapping[str, np.ndarray]) -> None:
    """Every corner of the box is a valid wing (each constraint is monotone per field)."""
    names = list(grid)
    for corner in itertools.product(*[(a.min(), a.max()) for a in grid.values()]):
        parameters.with_values(base, {n: float(v) for n, v in zip(names, corner)})


#: Environment variables read by :func:`initialize_distributed` for arguments not given.
DISTRIBUTED_ENV = {"coordinator_address": "AEROJAX_COORDINATOR",
                   "num_processes": "AEROJAX_NUM_PROCESSES", "process_id": "AEROJAX_PROCESS_ID"}


def _integer(name: str, value, low: int) -> int:
    """``value`` (an int or its text) as an integer >= ``low``; refused naming ``name``."""
    try:
        ok = not isinstance(value, bool | float) and int(value) >= low
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise AerojaxInputError(f"{name} = {value!r} is not allowed: it must be an integer "
                                f">= {low}")
    return int(value)


def is_address(text) -> bool:
    """``text`` has the form ``HOST:PORT`` (a port in 1..65535)."""
    host, _, port = str(text).rpartition(":")
    return bool(host) and port.isdigit() and 0 < int(port) < 65536


_ARGUMENTS = tuple(DISTRIBUTED_ENV)


def distributed_settings(coordinator_address=None, num_processes=None, process_id=None, *,
                         names: Sequence[str] = _ARGUMENTS):
    """``(coordinator_address, num_processes, process_id)`` checked, each not given read
    from :data:`DISTRIBUTED_ENV` (None where that is unset too); errors name the argument
    (as ``names`` calls them) or the environment variable."""
    given = (coordinator_address, num_processes, process_id)
    values, labels = [], []
    for value, name, var in zip(given, names, DISTRIBUTED_ENV.values()):
        if value is None and os.environ.get(var, "").strip():
            value, name = os.environ[var].strip(), var
        values.append(value)
        labels.append(name)
    (address, count, rank), (address_name, count_name, rank_name) = values, labels
    if address is not None and not is_address(address):
        raise AerojaxInputError(f"{address_name} = {address!r} is not allowed: it must be "
                                "HOST:PORT (process 0's address and a free port)")
    if count is not None:
        count = _integer(count_name, count, 1)
    if rank is not None:
        rank = _integer(rank_name, rank, 0)
        if count is not None and rank >= count:
            raise AerojaxInputError(f"{rank_name} = {rank} is not allowed: it must be < "
                                    f"{count_name} = {count}")
    return address, count, rank


def initialize_distributed(coordinator_address: str | None = None,
                           num_processes: int | None = None, process_id: int | None = None,
                           *, timeout: int = 300, names: Sequence[str] = _ARGUMENTS
                           ) -> tuple[int, int]:
    """Join this process to a sweep across processes (hosts): ``jax.distributed``.

    Call it once in every process, before any JAX computation; ``sweep`` then splits its
    points over the processes. Arguments not given are read from ``AEROJAX_COORDINATOR``
    (``HOST:PORT`` of process 0), ``AEROJAX_NUM_PROCESSES`` and ``AEROJAX_PROCESS_ID``,
    failing those detected by JAX (``JAX_COORDINATOR_ADDRESS``, SLURM, Open MPI, …). JAX
    ends a process that cannot reach the coordinator within ``timeout`` seconds. Calling
    it again does nothing. ``names``: how error messages call the three arguments.

    Returns:
        ``(process_id, num_processes)``.
    """
    if jax.distributed.is_initialized():
        return jax.process_index(), jax.process_count()
    settings = distributed_settings(coordinator_address, num_processes, process_id,
                                    names=names)
    timeout = _integer("timeout", timeout, 1)
    try:
        jax.distributed.initialize(*settings, initialization_timeout=timeout)
    except ValueError as err:  # not all given, and no cluster environment detected
        unset = ", ".join(f"{n} (or {v})" for n, v, x in
                          zip(names, DISTRIBUTED_ENV.values(), settings) if x is None)
        raise AerojaxInputError(f"a distributed sweep needs {unset}, unless launched by "
                                f"SLURM or Open MPI (jax.distributed: {err})" if unset else
                                f"jax.distributed: {err}") from None
    return jax.process_index(), jax.process_count()


def _solve(base, points, names, sens, modes, n_grid, u_max, rtol, aero, devices, chunk_size,
           progress, desc):
    """Flat results ``(speed, freq, status, div, div_status, grads)`` of ``points`` on
    ``devices`` (of this process), the uncertified points re-solved singly."""
    mesh = Mesh(np.array(devices), ("batch",)) if len(devices) > 1 else None
    per_call = math.ceil(min(chunk_size, len(points)) / len(devices)) * len(devices)
    n_chunks = math.ceil(len(points) / per_call)
    padded = np.concatenate([points, np.repeat(points[-1:], n_chunks * per_call - len(points),
                                               axis=0)])
    sharding = None if mesh is None else NamedSharding(mesh, PartitionSpec("batch"))
    chunks = range(n_chunks)
    if progress or (progress is None and n_chunks > 4):
        from tqdm.auto import tqdm

        chunks = tqdm(chunks, desc=desc, unit="chunk")
    outs = []
    for c in chunks:
        values = jnp.asarray(padded[c * per_call:(c + 1) * per_call])
        if sharding is not None:
            values = jax.device_put(values, sharding)
        args = (base, values, names, sens, modes, n_grid, u_max, rtol, aero, mesh)
        out = jax.tree.map(np.asarray, _flutter_chunk(*args))
        outs.append((*out[:3], *map(np.asarray, _divergence_chunk(*args)), out[3]))
    joined = jax.tree.map(lambda *x: np.concatenate(x)[: len(points)], *outs)
    speed, freq, status, div, div_status, grads = joined
    _redo_uncertified(base, points, speed, freq, status, grads, names, sens, modes, n_grid,
                      u_max, rtol, aero)
    return speed, freq, status, div, div_status, grads


# Across processes, each process solves a share of the points with the single-process
# machinery above (its chunks on its own devices, its own uncertified points re-solved)
# and one all-gather at the end merges the shares. A single mesh over every host's devices
# would instead run each chunk in lockstep on all hosts (each waiting for the slowest
# chunk anywhere) and leave the host-side fallback to be repeated or exchanged. Process p
# takes points p, p + P, p + 2P, … (not a contiguous block): solve cost varies smoothly
# over a grid, so interleaving balances the load. Shares are padded to equal length (the
# all-gather needs equal shapes) by repeating the last point.

def _share(points: np.ndarray, rank: int, count: int) -> np.ndarray:
    """Process ``rank``'s points: ``rank, rank + count, …`` of ``points`` (padded)."""
    size = math.ceil(len(points) / count)
    pad = np.repeat(points[-1:], size * count - len(points), axis=0)
    return np.concatenate([points, pad])[rank::count]


def _merge(share, n: int):
    """Every process's :func:`_share` results, gathered in point order (on every process)."""
    from jax.experimental.multihost_utils import process_allgather

    speed, freq, status, div, div_status, grads = share
    floats = np.stack([speed, freq, div, *grads.values()])
    ints = np.stack([status, div_status])
    # (process, field, i) -> (field, i, process): point i·P + p of process p's i-th
    floats, ints = (np.moveaxis(a, 0, -1).reshape(a.shape[1], -1)[:, :n]
                    for a in process_allgather((floats, ints)))
    speed, freq, div, *rest = floats
    return speed, freq, ints[0], div, ints[1], dict(zip(grads, rest))


def _check_devices(devices, distributed) -> tuple[list, bool]:
    """The devices to use (this process's) and whether to split across processes."""
    if distributed is not None and not isinstance(distributed, bool):
        raise AerojaxInputError(f"distributed = {distributed!r} is not allowed: it must be "
                                "True, False or None (automatic)")
    if distributed and not jax.distributed.is_initialized():
        raise AerojaxInputError("distributed = True is not allowed before jax.distributed "
                                "is initialized: call initialize_distributed() (from "
                                "aerojax.sweep) in every process first")
    if distributed is None:
        distributed = jax.process_count() > 1
    try:
        devices = list(jax.local_devices() if devices is None else devices)
    except TypeError:  # not iterable
        pass
    if (not isinstance(devices, list) or not devices
            or not all(isinstance(d, jax.Device) for d in devices)
            or any(d.process_index != jax.process_index() for d in devices)):
        raise AerojaxInputError(f"devices = {devices!r} is not allowed: it must be a "
                                "non-empty list of this process's devices (jax.local_devices())")
    if distributed and len(jax.devices()) != jax.process_count() * jax.local_device_count():
        raise AerojaxInputError("distributed = True is not allowed here: every process must "
                                "have the same number of devices")
    return devices, bool(distributed)


def sweep(base: ModelDescription, grid: Mapping[str, Sequence[float]],
          modes=(4, 2, 2), *, sensitivities: Sequence[str] = (), u_max: float | None = None,
          n_grid: int = DEFAULT_N_GRID, rtol: float = 1e-12,
          chunk_size: int = DEFAULT_CHUNK, devices: Sequence | None = None,
          progress: bool | None = None, aero="quasi_steady",
          distributed: bool | None = None) -> SweepResult:
    """Flutter and divergence of ``base`` over the tensor grid ``grid`` (Fig. 33).

    Args:
        base: the wing whose other fields stay fixed. With a
            :class:`~aerojax.NondimensionalWing` (the paper's Fig. 33 convention,
            docs/theory.md §2.2) the stiffnesses follow the mass as μ varies. A
            :class:`~aerojax.TypicalSection` sweeps its own fields (modes ignored).
        grid: ``{parameter: 1-D values}``, e.g. ``{"mu": np.linspace(20, 60, 41),
            "a_h": np.linspace(-0.5, 0.5, 41)}``; the sweep covers their tensor product.
            A parameter is a field or, of a station table, one entry: ``"gj[3]"``,
            ``"masses.mass[0]"`` (:mod:`aerojax.studies.parameters`).
        modes: (flap, torsion, lag) mode counts.
        sensitivities: parameters ``p`` of ``base`` (as in ``grid``) for which
            ``∂U_F/∂p`` is returned at
            every point (exact, implicit function theorem).
        u_max: upper end of every search [m/s]; default 2 × each point's
            ``reference_speed()``.
        n_grid, rtol: search grid size and tolerance, as in :func:`aerojax.flutter`.
        chunk_size: points per compiled call (memory bound).
        devices: this process's devices to shard over (default: ``jax.local_devices()``).
        progress: show a tqdm progress bar over chunks (default: when > 4 chunks; in a
            distributed sweep only process 0 shows it).
        aero: ``"quasi_steady"`` (the paper's), ``"theodorsen"`` or ``"wagner"``, as in
            :func:`aerojax.flutter` (divergence is static: the same for all three).
        distributed: split the points over the processes of ``jax.distributed`` (see
            :func:`initialize_distributed`; call ``sweep`` in every process, each gets the
            whole result). Default: when there are several processes.

    Returns:
        :class:`SweepResult`.
    """
    require_x64()
    modes = check_modes(modes)
    aero = as_aero(aero)
    check_search(u_max, n_grid, rtol)
    if not isinstance(base, ModelDescription):
        raise AerojaxInputError(
            f"base = {base!r} is not allowed: it must be an aerojax.NondimensionalWing, Wing "
            "or TypicalSection")
    if not isinstance(grid, Mapping) or not grid:
        raise AerojaxInputError(f"grid = {grid!r} is not allowed: it must be a non-empty "
                                "mapping {field: 1-D values}")
    if not isinstance(chunk_size, int) or chunk_size < 1:
        raise AerojaxInputError(f"chunk_size = {chunk_size!r} is not allowed: it must be an "
                                "integer >= 1")
    names = tuple(grid)
    sens = tuple(sensitivities)
    _check_names(base, names, "grid field")
    _check_names(base, sens, "sensitivity")
    axes = {}
    for n in names:
        a = np.asarray(grid[n], dtype=np.float64)
        if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)):
            raise AerojaxInputError(
                f"grid[{n!r}] = {grid[n]!r} is not allowed: it must be a non-empty 1-D "
                "sequence of finite numbers")
        axes[n] = a
    _validate_grid(base, axes)

    devices, distributed = _check_devices(devices, distributed)

    shape = tuple(a.size for a in axes.values())
    points = np.stack([m.ravel() for m in np.meshgrid(*axes.values(), indexing="ij")], -1)
    desc = f"sweep {'×'.join(map(str, shape))}"
    u_static = None if u_max is None else float(u_max)
    solve = partial(_solve, base, names=names, sens=sens, modes=modes, n_grid=n_grid,
                    u_max=u_static, rtol=float(rtol), aero=aero, devices=devices,
                    chunk_size=chunk_size)
    if distributed:
        rank, count = jax.process_index(), jax.process_count()
        share = solve(_share(points, rank, count), progress=progress if rank == 0 else False,
                      desc=f"{desc} (process 0 of {count})")
        flat = _merge(share, len(points))
    else:
        flat = solve(points, progress=progress, desc=desc)
    speed, freq, status, div, div_status, grads = jax.tree.map(lambda x: x.reshape(shape), flat)
    return SweepResult(
        names=names, axes=tuple(jnp.asarray(a) for a in axes.values()),
        speed=jnp.asarray(speed), frequency=jnp.asarray(freq), status=jnp.asarray(status),
        divergence_speed=jnp.asarray(div), divergence_status=jnp.asarray(div_status),
        sensitivities={k: jnp.asarray(v) for k, v in grads.items()},
    )


#: The fields of :class:`~aerojax.StaticLoads` a load sweep can vary.
LOAD_FIELDS = ("root_angle", "gravity", "tip_force", "tip_moment")


def load_sweep(wing, grid: Mapping[str, Sequence[float]], modes=(4, 2, 2), *,
               aero="quasi_steady", chunk: int = 1) -> tuple[SweepResult, dict]:
    """Flutter of the deformed wing over a tensor grid of static loads (docs/theory.md
    §13.3): ``grid`` ``{field: 1-D values}`` of :data:`LOAD_FIELDS` in SI units and
    radians, e.g. ``{"root_angle": np.radians(np.linspace(0, 0.3, 7))}``, and of any
    parameter of ``wing`` (:mod:`aerojax.studies.parameters`: ``"gj"``, ``"gj[3]"``, …)
    swept with them.

    Returns ``(SweepResult, static)``: the result, whose divergence is each loaded wing's
    static limit (:func:`aerojax.static_limit`: the lowest speed without a stable
    equilibrium; det K(U) = 0 at zero load), and ``{"static_tip_deflection_m": …,
    "static_tip_twist_deg": …}`` at U_F (NaN where flutter was not found). ``chunk`` > 1:
    one ``jax.vmap`` of :func:`aerojax.flutter` per ``chunk`` points, compiled once (the
    last chunk padded); 1 (default): point by point, which reuses one compiled program and
    was faster on CPU (0.16 vs 0.40 s a point).
    """
    if not isinstance(grid, Mapping) or not grid:
        raise AerojaxInputError(f"grid = {grid!r} is not allowed: it must be a non-empty "
                                "mapping {load field: 1-D values}")
    for name in grid:
        if name not in LOAD_FIELDS and parameters.problem(wing, name):
            raise AerojaxInputError(
                f"grid field {name!r} is not allowed: a load sweep varies "
                f"{', '.join(LOAD_FIELDS)} and the wing's parameters "
                f"({parameters.describe(wing)})")
    if not isinstance(chunk, int) or isinstance(chunk, bool) or chunk < 1:
        raise AerojaxInputError(f"chunk = {chunk!r} is not allowed: it must be an integer >= 1")
    names = list(grid)
    axes = [np.asarray(grid[n], dtype=np.float64) for n in names]
    for n, a in zip(names, axes):
        if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)):
            raise AerojaxInputError(
                f"grid[{n!r}] = {grid[n]!r} is not allowed: it must be a non-empty 1-D "
                "array of finite values")
    mesh = np.meshgrid(*axes, indexing="ij")
    shape = mesh[0].shape
    points = np.stack([m.ravel() for m in mesh], axis=-1)

    def point(values):
        given = dict(zip(names, values))
        loads = StaticLoads(**{n: v for n, v in given.items() if n in LOAD_FIELDS})
        changed = {n: v for n, v in given.items() if n not in LOAD_FIELDS}
        w = parameters.with_values(wing, changed) if changed else wing
        res = flutter(w, modes, aero=aero, loads=loads)
        limit = static_limit(w, modes, loads)
        return res.speed, res.frequency, res.status, res.static_tip, limit.speed, limit.status

    size = min(chunk, len(points))
    if size == 1:  # the jit-compiled aerojax.flutter, concrete loads
        parts = [[np.asarray(a)[None] for a in point(values)] for values in points]
    else:
        batched = jax.jit(jax.vmap(point))
        parts = []
        for start in range(0, len(points), size):
            block = points[start:start + size]
            padded = np.concatenate([block, np.repeat(block[-1:], size - len(block), axis=0)])
            parts.append([np.asarray(a)[:len(block)] for a in batched(jnp.asarray(padded))])
    speed, omega, status, tip, limit, limit_status = (np.concatenate(p) for p in zip(*parts))
    found = status == Status.FOUND
    result = SweepResult(
        names=tuple(names), axes=tuple(jnp.asarray(a) for a in axes),
        speed=jnp.asarray(speed.reshape(shape)), frequency=jnp.asarray(omega.reshape(shape)),
        status=jnp.asarray(status.reshape(shape)),
        divergence_speed=jnp.asarray(limit.reshape(shape)),
        divergence_status=jnp.asarray(limit_status.reshape(shape)), sensitivities={})
    static = {"static_tip_deflection_m": np.where(found, -tip[:, 0], np.nan).reshape(shape),
              "static_tip_twist_deg": np.where(found, np.degrees(tip[:, 1]),
                                               np.nan).reshape(shape)}
    return result, static
