"""aerojax — differentiable nonlinear aeroelasticity of high-aspect-ratio wings in JAX.

Implements Eskandary et al., Acta Astronautica 70 (2012) 6–22: a cantilever wing in flap,
lag and torsion (Hodges–Dowell, quadratic nonlinearity), quasi-steady strip
aerodynamics, Galerkin assumed modes. Importing aerojax enables JAX's float64 mode
(see :mod:`aerojax.core.precision`).

The public names are imported on first use (module ``__getattr__``), so that a program
using only :func:`flutter` does not pay for the time-domain solvers (diffrax) or the
optimisers (optax). The modules live in one package per floor, each importing only the
floors below it (docs/architecture.md): ``core`` → ``model`` → ``aero`` → ``linear`` |
``nonlinear`` → ``studies`` → ``plots``, ``cli``; ``import aerojax.linear.flutter`` gives
the module, ``aerojax.flutter`` the function.
"""

import importlib
import importlib.util

from aerojax.core import precision as _precision  # noqa: F401  (enables float64 first)
from aerojax.core.compile import compiler_options, single_threaded_eigen_for_the_process
from aerojax.core.precision import PrecisionError

single_threaded_eigen_for_the_process()

#: Module of each public name, imported on first use.
_LAZY = {
    "core.errors": ("AerojaxInputError",),
    "model.assembly": ("ModalSystem", "Modes", "state_matrix"),
    "model.beam": ("nonlinear_tensor",),
    "model.structure": ("ModelDescription", "StructuralModel", "as_model", "nonlinear_force",
                        "nonlinear_potential", "structural_system"),
    "model.benchmark_wings": ("benchmark_wing", "goland_wing", "hale_wing",
                              "hodges_pierce_section", "lee_price_wong_section"),
    "model.typical_section": ("TypicalSection", "typical_section"),
    "model.spanwise": ("PointMasses", "SpanwiseWing", "uniform_as_spanwise"),
    "model.real_wings": ("pazy_published_vg", "pazy_wing", "tang_dowell_wing"),
    "model.vacuum": ("VacuumModes", "vacuum_modes"),
    "model.wing": ("NondimensionalWing", "Wing", "as_wing", "paper_wing",
                   "paper_wing_parameters", "tip_flap_state"),
    "model.wing_file": ("load_wing", "wing_from_dict"),
    "model.loads": ("StaticLoads",),
    "model.exact_beam": ("BeamLoads", "ExactBeam", "exact_beam"),
    "aero.models": ("AerodynamicModel", "QuasiSteady", "Theodorsen", "Wagner", "as_aero"),
    "aero.quasi_steady": ("assemble",),
    "aero.theodorsen": ("jones_approximation", "theodorsen"),
    "static.equilibrium": ("Equilibrium", "EquilibriumStatus", "equilibrium"),
    "static.limit": ("StaticLimit", "static_limit"),
    "static.exact_equilibrium": ("BeamEquilibrium", "BeamEquilibriumStatus",
                                 "beam_equilibria", "beam_equilibrium", "beam_vibration"),
    "linear.flutter": ("divergence", "flutter"),
    "linear.exact_flutter": ("BeamFlutter", "beam_eigenvalues", "beam_flutter"),
    "linear.results": ("DivergenceResult", "FlutterResult", "Status"),
    "linear.stability": ("EigenBranches", "eigenvalues"),
    "linear.mode_tracking": ("LabelledBranches", "labelled_branches"),
    "nonlinear.lco": ("LCOResult", "LCOStatus", "flap_envelope_minimum", "lco", "nodal_line"),
    "nonlinear.periodic": ("OrbitStatus", "PeriodicOrbit", "periodic_orbit"),
    "nonlinear.response": ("ResponseStatus", "TimeResponse", "energy", "simulate"),
    "studies.lco_branch": ("LCOBranch", "lco_branch"),
    "studies.lco_sensitivity": ("FoldSensitivity", "LCOSensitivity", "fold_speed",
                                "lco_sensitivity"),
    "studies.sweep": ("SweepResult", "initialize_distributed", "load_sweep", "sweep"),
    "studies.spanwise_sensitivity": ("SpanwiseSensitivity", "flutter_sensitivity"),
    "studies.tuning": ("TuningResult", "tune"),
    "studies.validation": ("format_table", "validation_table"),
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
    "energy", "flap_envelope_minimum", "format_table", "initialize_distributed",
    "jones_approximation", "nodal_line", "tip_flap_state",
    "AerodynamicModel", "ModelDescription", "QuasiSteady", "StructuralModel", "Theodorsen",
    "Wagner", "as_aero", "as_model",
    "PointMasses", "SpanwiseWing", "VacuumModes", "pazy_wing", "tang_dowell_wing",
    "uniform_as_spanwise", "vacuum_modes", "SpanwiseSensitivity", "flutter_sensitivity",
    "LabelledBranches", "labelled_branches", "pazy_published_vg",
    "OrbitStatus", "PeriodicOrbit", "periodic_orbit", "LCOBranch", "lco_branch",
    "FoldSensitivity", "LCOSensitivity", "fold_speed", "lco_sensitivity",
    "StaticLoads", "Equilibrium", "EquilibriumStatus", "equilibrium", "load_sweep",
    "StaticLimit", "static_limit",
    "BeamLoads", "ExactBeam", "exact_beam", "BeamEquilibrium", "BeamEquilibriumStatus",
    "beam_equilibria", "beam_equilibrium", "beam_vibration",
    "BeamFlutter", "beam_eigenvalues", "beam_flutter",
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
