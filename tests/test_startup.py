"""Start-up: what ``import aerojax`` and the CLI's commands import and compile (fresh
processes), and that the lazy package still exports every public name."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
#: Heavy dependencies only some commands need.
HEAVY = ("matplotlib", "diffrax", "optax", "optimistix", "aerojax.plots")

# Runs ``aerojax.cli.main`` with the arguments given, then prints which HEAVY modules were
# imported.
_CLI = (
    "import sys\n"
    "from aerojax.cli import main\n"
    "code = main(sys.argv[1:])\n"
    f"print('IMPORTED', *[m for m in {HEAVY!r} if m in sys.modules])\n"
    "sys.exit(code)\n"
)


def _python(code, *args, **env):
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                          timeout=600, cwd=ROOT,
                          env={**os.environ, "AEROJAX_CACHE_DIR": "off", **env})


def _imported(proc) -> set[str]:
    assert proc.returncode == 0, proc.stderr
    line = [ln for ln in proc.stdout.splitlines() if ln.startswith("IMPORTED")][-1]
    return set(line.split()[1:])


def test_import_aerojax_is_light():
    code = (f"import sys, aerojax\nprint('IMPORTED', *[m for m in {HEAVY + ('equinox',)!r} "
            "if m in sys.modules])")
    assert _imported(_python(code)) == set()


@pytest.mark.slow  # moved out of the 5-minute default tier (~8 s there)
def test_flutter_command_imports_no_plotting_or_time_domain():
    proc = _python(_CLI, "flutter", "--case", "1", "--modes", "1", "1", "1")
    assert _imported(proc) == set()
    assert "flutter speed" in proc.stdout


@pytest.mark.slow  # moved out of the 5-minute default tier (~18 s there)
def test_plot_imports_matplotlib_and_only_stability_plot_compiles_eigenvalues(tmp_path):
    target = tmp_path / "out.png"
    args = ["stability", "--case", "1", "--modes", "1", "1", "1", "--points", "5"]
    plain = _python(_CLI, *args, JAX_LOG_COMPILES="1")
    assert _imported(plain) == set()
    compiled = [ln for ln in plain.stderr.splitlines() if ln.startswith("Compiling")]
    assert any("_flutter" in ln for ln in compiled)
    assert not any("eigenvalues" in ln for ln in compiled)  # only counted, never computed
    assert "5 speeds in" in plain.stdout
    plotted = _python(_CLI, *args, "--plot", str(target), JAX_LOG_COMPILES="1")
    assert {"matplotlib", "aerojax.plots"} <= _imported(plotted)
    assert any("eigenvalues" in ln for ln in plotted.stderr.splitlines()
               if ln.startswith("Compiling"))
    assert target.read_bytes()[:4] == b"\x89PNG"


def test_every_public_name_resolves():
    code = (
        "import aerojax, sys\n"
        "missing = [n for n in aerojax.__all__ if getattr(aerojax, n, None) is None]\n"
        "assert not missing, missing\n"
        "assert set(aerojax.__all__) <= set(dir(aerojax))\n"
        "assert aerojax.__version__ and '__version__' in dir(aerojax)\n"
        "print('OK')\n"
    )
    proc = _python(code)
    assert proc.returncode == 0 and proc.stdout.strip() == "OK", proc.stderr


@pytest.mark.parametrize("name, module", [
    ("flutter", "linear.flutter"), ("lco", "nonlinear.lco"), ("sweep", "studies.sweep"),
    ("theodorsen", "aero.theodorsen"), ("typical_section", "model.typical_section")])
@pytest.mark.slow  # moved out of the 5-minute default tier (~17 s there)
def test_modules_and_functions_do_not_shadow_each_other(name, module):
    # ``import aerojax.<floor>.<module>`` gives the module, ``aerojax.<name>`` the function,
    # in either order of import
    code = (
        f"import sys, types\n"
        f"import aerojax.{module} as m\n"
        f"assert isinstance(m, types.ModuleType) and m is sys.modules['aerojax.{module}']\n"
        f"import aerojax\n"
        f"assert callable(aerojax.{name}) and aerojax.{name} is m.{name}\n"
        f"from aerojax import {name} as f\n"
        f"assert f is m.{name} and aerojax.{module.split('.')[0]}.{module.split('.')[1]} is m\n"
        "print('OK')\n"
    )
    proc = _python(code)
    assert proc.returncode == 0 and proc.stdout.strip() == "OK", proc.stderr


def test_submodules_and_errors_in_process():
    import aerojax
    import aerojax.linear.stability

    assert aerojax.linear.stability is sys.modules["aerojax.linear.stability"]
    assert callable(aerojax.flutter) and aerojax.Wing.__name__ == "Wing"
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        aerojax.not_a_name  # noqa: B018


@pytest.mark.parametrize("aero", ["quasi_steady", "wagner"])
@pytest.mark.slow  # moved out of the 5-minute default tier (~49 s there)
def test_flutter_program_is_kept_between_runs(tmp_path, aero):
    # the second run loads the compiled job: nothing of the flutter or divergence search
    # is traced or compiled again (Wagner: the loaded program calls LAPACK)
    args = ["-m", "aerojax.cli", "flutter", "--case", "2", "--modes", "1", "1", "1", "--aero",
            aero, "--json"]
    env = {**os.environ, "AEROJAX_CACHE_DIR": str(tmp_path), "JAX_LOG_COMPILES": "1"}
    first, second = (subprocess.run([sys.executable, *args], capture_output=True, text=True,
                                    timeout=600, cwd=ROOT, env=env) for _ in range(2))
    assert first.returncode == 0 and second.returncode == 0, second.stderr
    assert first.stdout == second.stdout and '"status": "found"' in first.stdout
    assert list((tmp_path / "aot").glob("*.pkl"))
    assert "Compiling jit(kept_" in first.stderr
    assert "flutter" not in second.stderr and "divergence" not in second.stderr
