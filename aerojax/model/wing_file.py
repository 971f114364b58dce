"""Wings from TOML files (``aerojax flutter --wing mywing.toml``).

A wing file holds exactly one of three tables:

* ``[dimensional]`` — the SI section properties of :class:`~aerojax.Wing`:
  ``span`` [m], ``chord`` [m], ``a_h`` [-], ``x_alpha`` [-], ``mass`` [kg/m],
  ``inertia`` [kg·m], ``ei_flap``, ``ei_lag``, ``gj`` [N·m²], ``rho`` [kg/m³], and
  optionally the viscous damping ``c_flap``, ``c_lag`` [N·s/m²], ``c_torsion`` [N·s]
  (default 0);
* ``[nondimensional]`` — the paper's parameters of :class:`~aerojax.NondimensionalWing`
  (docs/theory.md §2, the paper's Table 1): ``span``, ``chord``, ``a_h``, ``x_alpha``,
  ``mu``, ``r_alpha``, ``omega_flap``, ``omega_lag``, ``omega_torsion`` [rad/s], ``rho``,
  and optionally the damping ratios ``zeta_flap``, ``zeta_lag``, ``zeta_torsion``
  (default 0);
* ``[stations]`` — a :class:`~aerojax.SpanwiseWing` (docs/theory.md §11): ``x``, the
  element boundaries [m] from 0 (root) to the span; per element (a list with one entry
  per element, or one number for all) ``mass`` [kg/m], ``inertia`` [kg·m], ``ei_flap``,
  ``ei_lag``, ``gj`` [N·m²] and optionally ``cg_offset`` [m] (centre of mass aft of the
  axis), ``c_flap``, ``c_lag``, ``c_torsion``, and ``chord`` [m] and ``a_h`` (a list:
  a tapered wing, piecewise constant per element); one number for ``rho``; optionally
  ``modal_damping`` (damping ratios of the in-vacuo modes, lowest first) and
  ``divisions`` (finite elements per table element of the
  Galerkin basis, default 4; 0: the clamped–free functions). Concentrated masses follow
  as ``[[masses]]`` tables: ``station`` [m],
  ``mass`` [kg] and optionally ``chordwise``, ``spanwise``, ``vertical`` [m],
  ``pitch_inertia``, ``flap_inertia``, ``lag_inertia`` [kg·m²] (see
  ``examples/stepped_wing.toml``).

Optional: a top-level ``name = "..."`` and an ``[aerodynamics]`` table with
``pitch_rate_moment = true | false`` (the paper's extra pitch-rate moment of its Eq. (8),
docs/theory.md §5.1; default false as in :class:`~aerojax.Wing`). Conventions as in
docs/theory.md §1.1: ``a_h`` is the elastic axis aft of mid-chord and ``x_alpha`` the
centre of mass aft of the elastic axis, both in semi-chords. The density is required (no
silent sea-level default). See ``examples/case1_nondimensional.toml`` and
``examples/case1_dimensional.toml``.

Every problem — missing file, malformed TOML, unknown or missing keys, wrong types,
physically invalid values — raises :class:`~aerojax.AerojaxInputError` naming the file,
the key and what is allowed.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from pathlib import Path

from aerojax.core.errors import AerojaxInputError
from aerojax.model.spanwise import MASS_RULES, PointMasses, SpanwiseWing
from aerojax.model.wing import NondimensionalWing, Wing

#: Keys of each wing table: name -> required? (optional keys default as in the class).
_TABLES: dict[str, tuple[type, dict[str, bool]]] = {
    "dimensional": (Wing, {
        "span": True, "chord": True, "a_h": True, "x_alpha": True, "mass": True,
        "inertia": True, "ei_flap": True, "ei_lag": True, "gj": True, "rho": True,
        "c_flap": False, "c_lag": False, "c_torsion": False,
    }),
    "nondimensional": (NondimensionalWing, {
        "span": True, "chord": True, "a_h": True, "x_alpha": True, "mu": True,
        "r_alpha": True, "omega_flap": True, "omega_lag": True, "omega_torsion": True,
        "rho": True, "zeta_flap": False, "zeta_lag": False, "zeta_torsion": False,
    }),
    "stations": (SpanwiseWing, {
        "x": True, "mass": True, "inertia": True, "ei_flap": True, "ei_lag": True,
        "gj": True, "chord": True, "a_h": True, "rho": True, "cg_offset": False,
        "c_flap": False, "c_lag": False, "c_torsion": False, "modal_damping": False,
        "divisions": False,
    }),
}
#: Keys of a [[masses]] entry: name -> required?
_MASS_KEYS = {name: name in ("station", "mass") for name in MASS_RULES}
#: [stations] keys that take one number (the others: one per element, or one for all).
_SCALAR_STATION_KEYS = ("rho",)
_TOP_LEVEL = ("name", "dimensional", "nondimensional", "stations", "masses", "aerodynamics")
_AERODYNAMICS = ("pitch_rate_moment",)


def _allowed(keys) -> str:
    return ", ".join(keys)


def _table(source: str, data: Mapping, kind: str, allowed) -> Mapping:
    """``data[kind]`` (empty if absent), checked to be a table with only ``allowed`` keys."""
    table = data.get(kind, {})
    if not isinstance(table, Mapping):
        raise AerojaxInputError(f"{source}: {kind} must be a table ([{kind}]), got {table!r}")
    unknown = [k for k in table if k not in allowed]
    if unknown:
        raise AerojaxInputError(
            f"{source}: unknown key {unknown[0]!r} in [{kind}]; allowed: {_allowed(allowed)}"
        )
    return table


def _number(source: str, key: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise AerojaxInputError(
            f"{source}: {key} = {value!r} is not allowed: it must be a number"
        )
    value = float(value)
    if not math.isfinite(value):
        raise AerojaxInputError(
            f"{source}: {key} = {value!r} is not allowed: it must be a finite number"
        )
    return value


def wing_from_dict(data: Mapping, *, source: str = "wing data"):
    """Build a wing from the parsed contents of a wing file (see the module docstring).

    Args:
        data: the mapping ``tomllib`` returns for a wing file.
        source: how to name the data in error messages (the file path for
            :func:`load_wing`).

    Returns:
        a :class:`~aerojax.Wing` for a ``[dimensional]`` table, a
        :class:`~aerojax.NondimensionalWing` for a ``[nondimensional]`` one (solvers accept
        both; ``aerojax.as_wing`` converts).
    """
    if not isinstance(source, str):
        raise AerojaxInputError(f"source = {source!r} is not allowed: it must be a string")
    if not isinstance(data, Mapping):
        raise AerojaxInputError(f"{source}: expected a table of wing data, got {data!r}")
    unknown = [k for k in data if k not in _TOP_LEVEL]
    if unknown:
        raise AerojaxInputError(
            f"{source}: unknown key or table {unknown[0]!r}; allowed at top level: "
            f"{_allowed(_TOP_LEVEL)}"
        )
    kinds = [k for k in _TABLES if k in data]
    if len(kinds) != 1:
        what = ("neither [dimensional], [nondimensional] nor [stations]" if not kinds else
                "both " + " and ".join(f"[{k}]" for k in kinds))
        raise AerojaxInputError(
            f"{source}: has {what}; a wing file must have exactly one of [dimensional], "
            "[nondimensional] and [stations]"
        )
    kind = kinds[0]
    cls, spec = _TABLES[kind]
    table = _table(source, data, kind, spec)
    missing = [k for k, required in spec.items() if required and k not in table]
    if missing:
        raise AerojaxInputError(
            f"{source}: missing required key {missing[0]!r} in [{kind}]; required: "
            f"{_allowed(k for k, r in spec.items() if r)}"
        )
    if kind == "stations":
        kwargs = {("stations" if k == "x" else k): _column(source, f"[stations] {k}", v,
                                                           k in _SCALAR_STATION_KEYS)
                  for k, v in table.items() if k != "divisions"}
        if "divisions" in table:
            value = table["divisions"]
            if isinstance(value, bool) or not isinstance(value, int):
                raise AerojaxInputError(
                    f"{source}: [stations] divisions = {value!r} is not allowed: it must be an "
                    "integer (finite elements per table element; 0: clamped–free functions)")
            kwargs["divisions"] = value
        kwargs["masses"] = _masses(source, data.get("masses", []))
    elif "masses" in data:
        raise AerojaxInputError(
            f"{source}: [[masses]] is not allowed with [{kind}]: concentrated masses need a "
            "[stations] wing")
    else:
        kwargs = {k: _number(source, f"[{kind}] {k}", v) for k, v in table.items()}

    if "name" in data:
        if not isinstance(data["name"], str):
            raise AerojaxInputError(
                f"{source}: name = {data['name']!r} is not allowed: it must be a string"
            )
        kwargs["name"] = data["name"]
    else:
        kwargs["name"] = Path(source).stem if source.endswith(".toml") else "wing"

    aero = _table(source, data, "aerodynamics", _AERODYNAMICS)
    if "pitch_rate_moment" in aero:
        flag = aero["pitch_rate_moment"]
        if not isinstance(flag, bool):
            raise AerojaxInputError(
                f"{source}: [aerodynamics] pitch_rate_moment = {flag!r} is not allowed: it "
                "must be true or false"
            )
        kwargs["pitch_rate_moment"] = flag

    try:
        return cls(**kwargs)
    except AerojaxInputError as err:
        raise AerojaxInputError(f"{source}: [{kind}] {err}") from None


def _column(source: str, key: str, value, scalar: bool):
    """A number, or (unless ``scalar``) a non-empty list of numbers."""
    if isinstance(value, list) and not scalar:
        if not value:
            raise AerojaxInputError(f"{source}: {key} = [] is not allowed: it must have entries")
        return [_number(source, f"{key}[{i}]", v) for i, v in enumerate(value)]
    if isinstance(value, list):
        raise AerojaxInputError(
            f"{source}: {key} = {value!r} is not allowed: it must be one number (constant "
            "along the span)")
    return _number(source, key, value)


def _masses(source: str, entries) -> PointMasses:
    """The ``[[masses]]`` array of tables as a :class:`~aerojax.PointMasses`."""
    if not isinstance(entries, list) or not all(isinstance(e, Mapping) for e in entries):
        raise AerojaxInputError(
            f"{source}: masses must be an array of tables ([[masses]]), got {entries!r}")
    columns: dict[str, list[float]] = {k: [] for k in _MASS_KEYS}
    for i, entry in enumerate(entries):
        where = f"[[masses]] {i}"
        unknown = [k for k in entry if k not in _MASS_KEYS]
        if unknown:
            raise AerojaxInputError(f"{source}: unknown key {unknown[0]!r} in {where}; "
                                    f"allowed: {_allowed(_MASS_KEYS)}")
        missing = [k for k, required in _MASS_KEYS.items() if required and k not in entry]
        if missing:
            raise AerojaxInputError(f"{source}: missing required key {missing[0]!r} in {where}")
        for k in _MASS_KEYS:
            columns[k].append(_number(source, f"{where} {k}", entry.get(k, 0.0)))
    try:
        return PointMasses(**columns)
    except AerojaxInputError as err:
        raise AerojaxInputError(f"{source}: [[masses]] {err}") from None


def load_wing(path):
    """Read a wing from a TOML file (format: see :mod:`aerojax.model.wing_file`).

    Args:
        path: the file (str or :class:`pathlib.Path`).

    Returns:
        a :class:`~aerojax.Wing` (``[dimensional]``),
        :class:`~aerojax.NondimensionalWing` (``[nondimensional]``) or
        :class:`~aerojax.SpanwiseWing` (``[stations]``).

    Raises:
        AerojaxInputError: missing/unreadable file, malformed TOML, or invalid wing data;
            the message names the file and the offending key.
    """
    if not isinstance(path, str | Path):
        raise AerojaxInputError(
            f"path = {path!r} is not allowed: it must be a file name (str or pathlib.Path)")
    path = Path(path)
    source = str(path)
    try:
        text = path.read_bytes()
    except FileNotFoundError:
        raise AerojaxInputError(f"wing file {source!r} not found") from None
    except IsADirectoryError:
        raise AerojaxInputError(f"wing file {source!r} is a directory, not a file") from None
    except OSError as err:
        raise AerojaxInputError(f"wing file {source!r} cannot be read: {err.strerror}") from None
    try:
        data = tomllib.loads(text.decode("utf-8"))
    except UnicodeDecodeError:
        raise AerojaxInputError(f"{source}: not a UTF-8 text (TOML) file") from None
    except tomllib.TOMLDecodeError as err:
        raise AerojaxInputError(f"{source}: malformed TOML: {err}") from None
    return wing_from_dict(data, source=source)
