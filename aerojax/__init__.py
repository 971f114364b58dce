"""aerojax — differentiable nonlinear aeroelasticity of high-aspect-ratio wings in JAX.

Implements Eskandary et al., Acta Astronautica 70 (2012) 6–22: a cantilever wing in flap,
lag and torsion (Hodges–Dowell, quadratic nonlinearity), quasi-steady strip
aerodynamics, Galerkin assumed modes. Importing aerojax enables JAX's float64 mode
(see :mod:`aerojax._precision`).
"""

from importlib.metadata import PackageNotFoundError, version

from . import _precision  # noqa: F401  (enables float64 first)
from ._compile import compiler_options, single_threaded_eigen_for_the_process
from ._errors import AerojaxInputError
from ._precision import PrecisionError
from .assembly import (
    ModalSystem,
    Modes,
    assemble,
    nonlinear_force,
    nonlinear_potential,
    nonlinear_tensor,
    structural_system,
)
from .benchmark_wings import (
    benchmark_wing,
    goland_wing,
    hale_wing,
    hodges_pierce_section,
    lee_price_wong_section,
)
from .flutter import DivergenceResult, FlutterResult, Status, divergence, flutter
from .lco import LCOResult, LCOStatus, lco
from .response import ResponseStatus, TimeResponse, simulate
from .stability import EigenBranches, eigenvalues, state_matrix
from .sweep import SweepResult, sweep
from .theodorsen import theodorsen
from .tuning import TuningResult, tune
from .typical_section import TypicalSection, typical_section
from .validation import validation_table
from .wing import NondimensionalWing, Wing, as_wing, paper_wing, paper_wing_parameters
from .wing_file import load_wing, wing_from_dict

single_threaded_eigen_for_the_process()

try:
    __version__ = version("aerojax")
except PackageNotFoundError:  # pragma: no cover
    __version__ = "0.0.0"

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
