"""Every ``notebooks/*.ipynb`` is committed executed (``python notebooks/execute.py``) and
still runs, in a fast configuration (one test per notebook).

Each notebook runs top to bottom in a fresh Jupyter kernel (nbclient, the ``python3``
kernel, which jupyter_client starts with this interpreter, ``sys.executable``), with
``AEROJAX_FAST=1`` (notebooks shrink their grids and durations) and ``MPLBACKEND=Agg``
(no display needed). A cell that raises fails the test with its traceback. Notebooks added
to ``notebooks/`` are picked up automatically.

Time limit: ``AEROJAX_NOTEBOOK_TIMEOUT`` seconds per cell (default 300), and the same
limit for the whole notebook, checked after it finishes.
"""

import os
import pathlib
import time

import nbclient
import nbclient.exceptions
import nbformat
import pytest

NOTEBOOK_DIR = pathlib.Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))
TIMEOUT = int(os.environ.get("AEROJAX_NOTEBOOK_TIMEOUT", "300"))


def test_notebooks_found():
    assert NOTEBOOKS, f"no notebooks in {NOTEBOOK_DIR}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_committed_executed(path):
    """Committed with its outputs, as ``python notebooks/execute.py`` leaves it: every code
    cell executed once, in order, none with an error; the figures are there to see."""
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    counts = [c.get("execution_count") for c in code]
    assert counts == list(range(1, len(code) + 1)), (
        f"{path.name}: execution counts {counts}; run python notebooks/execute.py "
        f"{path.stem} before committing")
    errors = [i for i, c in enumerate(code)
              if any(o.get("output_type") == "error" for o in c.get("outputs", []))]
    assert not errors, f"{path.name}: code cells {errors} hold errors"
    if any("plt." in c.source or "figure(" in c.source for c in code):
        assert any("image/png" in o.get("data", {}) for c in code
                   for o in c.get("outputs", [])), f"{path.name}: no figure in its outputs"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
@pytest.mark.slow  # moved out of the 5-minute default tier (~681 s there)
def test_notebook_executes(path, monkeypatch):
    monkeypatch.setenv("AEROJAX_FAST", "1")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("PYDEVD_DISABLE_FILE_VALIDATION", "1")  # quiet debugger warning

    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(
        nb, timeout=TIMEOUT, kernel_name="python3", allow_errors=False,
        resources={"metadata": {"path": str(path.parent)}},
    )
    start = time.perf_counter()
    try:
        client.execute()
    except nbclient.exceptions.CellExecutionError as err:
        pytest.fail(f"{path.name}: a cell failed:\n{err}", pytrace=False)
    except nbclient.exceptions.CellTimeoutError as err:
        pytest.fail(f"{path.name}: a cell ran longer than {TIMEOUT} s:\n{err}", pytrace=False)
    elapsed = time.perf_counter() - start
    assert elapsed < TIMEOUT, f"{path.name} took {elapsed:.0f} s (limit {TIMEOUT} s)"
    for cell in nb.cells:
        if cell.cell_type == "code":
            for out in cell.get("outputs", []):
                assert out.get("output_type") != "error", f"{path.name}: error output"
