"""Execute the notebooks in place, in their full configuration, and keep their outputs.

    python notebooks/execute.py [NAME ...]      # all notebooks, or the named ones

Each notebook runs top to bottom in a fresh Jupyter kernel (this interpreter's
``python3`` kernel, matplotlib's inline backend); its code cells' outputs and execution
counts are written back, so a reader browsing the repository sees the figures. The test
suite checks that every committed notebook was executed this way and runs each one again
in its fast configuration (``AEROJAX_FAST=1``, tests/test_notebooks.py). Needs the test
extras (``pip install ".[test]"``: nbclient, ipykernel).
"""

from __future__ import annotations

import argparse
import os
import pathlib
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
#: Seconds one cell may run.
CELL_TIMEOUT = 1800


def execute(path: pathlib.Path) -> float:
    """Execute ``path`` in place; returns the seconds it took."""
    import nbclient
    import nbformat

    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3",
                                     allow_errors=False,
                                     resources={"metadata": {"path": str(path.parent)}})
    start = time.perf_counter()
    client.execute()
    nbformat.write(nb, path)
    return time.perf_counter() - start


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="notebook names (default: all)")
    args = parser.parse_args(argv)
    paths = sorted(HERE.glob("*.ipynb"))
    if args.names:
        wanted = {n.removesuffix(".ipynb") for n in args.names}
        unknown = wanted - {p.stem for p in paths}
        if unknown:
            print(f"execute.py: no notebook named {', '.join(sorted(unknown))} in {HERE}",
                  file=sys.stderr)
            return 2
        paths = [p for p in paths if p.stem in wanted]
    os.environ.pop("AEROJAX_FAST", None)  # the full configuration
    os.environ.pop("MPLBACKEND", None)  # the kernel's inline backend: figures as PNG outputs
    for path in paths:
        print(f"{path.name}: running ...", flush=True)
        print(f"{path.name}: done in {execute(path):.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
