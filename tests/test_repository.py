"""The repository stands alone: nothing in it points at documents a clone does not have
(the development notes outside the repository, issue numbers of the project's tracker);
docstrings, comments, examples and notebooks cite docs/theory.md instead."""

import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[1]
FOLDERS = ("aerojax", "tests", "examples", "benchmarks", "notebooks", "docs")
SUFFIXES = {".py", ".toml", ".md", ".ipynb", ".csv", ".txt"}
#: Spelled in pieces so that this file does not match itself.
OUTSIDE = re.compile("|".join([r"MODEL" r"\.md", r"BENCHMARKS" r"\.md", r"\.\./" r"shared",
                               r"\bissue" r" \d"]))


def _files():
    yield ROOT / "README.md"
    yield ROOT / "pyproject.toml"
    for folder in FOLDERS:
        for path in sorted((ROOT / folder).rglob("*")):
            if path.is_file() and path.suffix in SUFFIXES and "__pycache__" not in path.parts:
                yield path


def references_outside(text: str) -> list[str]:
    return [m.group(0) for m in OUTSIDE.finditer(text)]


def test_no_file_cites_documents_outside_the_repository():
    found = {str(p.relative_to(ROOT)): refs for p in _files()
             if (refs := references_outside(p.read_text(errors="replace")))}
    assert not found, f"cite docs/theory.md instead: {found}"


def test_the_check_finds_such_references():
    text = "see " + "MODEL" + ".md §3, " + "../" + "shared/x.csv and " + "issue" + " 12"
    assert len(references_outside(text)) == 3
    assert references_outside("docs/theory.md §5.1; the issues of a wing") == []
