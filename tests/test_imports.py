"""aerojax's floors import strictly downward (the import-linter ``layers`` contract of
``pyproject.toml``, docs/architecture.md), and its modules import each other without a
circle — imports inside functions count (an import moved into a function to dodge a
circle is still a circle)."""

import ast
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "aerojax"


def _module_name(path: pathlib.Path) -> str:
    parts = ("aerojax", *path.relative_to(PACKAGE).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, pathlib.Path]:
    return {_module_name(p): p for p in PACKAGE.rglob("*.py")}


def import_graph() -> dict[str, set[str]]:
    """Module → the aerojax modules it imports anywhere in its source (package
    ``__init__`` modules excepted as targets: they only re-export)."""
    modules = _modules()
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        targets = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[: len(package.split(".")) - node.level + 1]
                    origin = ".".join(base + ([node.module] if node.module else []))
                else:
                    origin = node.module or ""
                candidates = [f"{origin}.{alias.name}" for alias in node.names] + [origin]
            elif isinstance(node, ast.Import):
                candidates = [alias.name for alias in node.names]
            else:
                continue
            for candidate in candidates:
                if candidate in modules and candidate != name:
                    if modules[candidate].name != "__init__.py":
                        targets.add(candidate)
        graph[name] = targets
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node):
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        state[node] = 2
        path.pop()
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_the_import_graph_has_no_circle():
    cycle = _cycle(import_graph())
    assert cycle is None, "import circle: " + " -> ".join(cycle)


def test_the_circle_check_fails_on_a_circle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


@pytest.mark.parametrize("low, high", [
    ("aerojax.model.assembly", "aerojax.linear.stability"),
    ("aerojax.aero.wagner", "aerojax.linear.stability"),
    ("aerojax.linear.pk", "aerojax.linear.flutter"),
    ("aerojax.linear.routh", "aerojax.linear.flutter"),
])
def test_helpers_live_below_the_searches(low, high):
    """The state matrix, the results and the grid helpers sit below the searches that
    use them (they lived in the searches' modules, which made the circle)."""
    graph = import_graph()
    assert high not in graph[low]


def _lint_imports(root: pathlib.Path) -> subprocess.CompletedProcess:
    """import-linter on the package under ``root``, with the repository's contract."""
    code = ("import sys; from importlinter.cli import lint_imports; "
            f"sys.exit(lint_imports(config_filename={str(ROOT / 'pyproject.toml')!r}, "
            "no_cache=True, no_logo=True))")
    env = {**os.environ, "PYTHONPATH": str(root)}
    return subprocess.run([sys.executable, "-c", code], cwd=root, env=env,
                          capture_output=True, text=True, timeout=120)


def test_floors_import_only_downward():
    result = _lint_imports(ROOT)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "1 kept, 0 broken" in result.stdout


@pytest.mark.parametrize("module, upward", [
    ("model/wing.py", "aerojax.linear.results"),  # a floor importing one above it
    ("linear/routh.py", "aerojax.nonlinear.response"),  # linear and nonlinear: siblings
])
def test_the_layers_contract_fails_on_an_upward_import(tmp_path, module, upward):
    shutil.copytree(PACKAGE, tmp_path / "aerojax",
                    ignore=shutil.ignore_patterns("__pycache__"))
    with open(tmp_path / "aerojax" / module, "a") as f:
        f.write(f"\n\ndef _upward():\n    import {upward}  # noqa: F401\n")
    result = _lint_imports(tmp_path)
    assert result.returncode == 1, result.stdout + result.stderr
    assert "is not allowed to import" in result.stdout
