"""aerojax — differentiable nonlinear aeroelasticity of high-aspect-ratio wings in JAX.

Implements Eskandary et al., Acta Astronautica 70 (2012) 6–22: a cantilever wing in flap,
lag and torsion (Hodges–Dowell, quadratic nonlinearity), quasi-steady strip
aerodynamics, Galerkin assumed modes. Importing aerojax enables JAX's float64 mode
(see :mod:`aerojax._precision`).

The public names are imported on first use (module ``__getattr__``), so that a program
using only :func:`flutter` does not pay for the time-domain solvers (diffrax) or the
optimisers (optax). Submodules resolve the same way: ``aerojax.stability``.
"""

import importlib
import importlib.util
import sys
import types

from . import _precision  # noqa: F401  (enables float64 first)
from ._compile import compiler_options, single_threaded_eigen_for_the_process
from ._precision import PrecisionError

single_threaded_eigen_for_the_process()

#: Submodule of each public name that is imported on first use.
_LAZY = {
    "_errors": ("AerojaxInputError",),
    "assembly": ("ModalSystem", "Modes", "assemble", "nonlinear_force", "nonlinear_potential",
                 "nonlinear_tensor", "state_matrix", "structural_system"),
    "benchmark_wings": ("benchmark_wing", "goland_wing", "hale_wing", "hodges_pierce_section",
                        "lee_price_wong_section"),
    "flutter": ("divergence", "flutter"),
    "lco": ("LCOResult", "LCOStatus", "lco"),
    "response": ("ResponseStatus", "TimeResponse", "simulate"),
    "results": ("DivergenceResult", "FlutterResult", "Status"),
    "stability": ("EigenBranches", "eigenvalues"),
    "sweep": ("SweepResult", "sweep"),
    "theodorsen": ("theodorsen",),
    "tuning": ("TuningResult", "tune"),
    "typical_section": ("TypicalSection", "typical_section"),
    "validation": ("validation_table",),
    "wing": ("NondimensionalWing", "Wing", "as_wing", "paper_wing", "paper_wing_parameters"),
    "wing_file": ("load_wing", "wing_from_dict"),
}
_MODULE_OF = {name: module for module, names in _LAZY.items() for name in names}

__all__ = [
    "AerojaxInputError", "DivergenceResult", "EigenBranches", "FlutterResult", "ModalSystem",
    "Modes", "NondimensionalWing", "PrecisionError", "Status", "Wing", "as_wing", "assemble",
    "divergence", "eigenvalues", "flutter", "load_wing", "nonlinear_force", "nonlinear_potential",
    "nonlinear_tensor", "paper_wing", "paper_wing_parameters", "state_matrix",
    "structural_system", "wing_from_dict",
    "LCOResult", "LCOStatus", "ResponseStatus", "TimeResponse", "lco", "simulate",
    "TypicalSection", "benchmark_wing", "goland_wing", "hale_wing", "hodges_pierce_section",
    "lee_price_wong_section", "theodorsen", "typical_section", "validation_table",
    "SweepResult", "TuningResult", "sweep", "tune", "compiler_options",
]


def __getattr__(name: str):
    """Import a public name, a submodule or ``__version__`` on first use."""
    if name in _MODULE_OF:
        value = getattr(importlib.import_module(f"{__name__}.{_MODULE_OF[name]}"), name)
    elif name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            value = version("aerojax")
        except PackageNotFoundError:  # pragma: no cover
            value = "0.0.0"
    elif not name.startswith("__") and importlib.util.find_spec(f"{__name__}.{name}"):
        return importlib.import_module(f"{__name__}.{name}")
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted({*globals(), *__all__, "__version__"})


class _Package(types.ModuleType):
    """``import aerojax.flutter`` binds the submodule as an attribute of the package; where
    a public function has the submodule's name (flutter, lco, sweep, theodorsen,
    typical_section), the function is bound instead, as an eager ``__init__`` would."""

    def __setattr__(self, name, value):
        if isinstance(value, types.ModuleType) and _MODULE_OF.get(name) == name:
            value = getattr(value, name)
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
