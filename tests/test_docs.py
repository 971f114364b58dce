"""The documentation site (mkdocs.yml, docs/) builds with ``mkdocs build --strict`` — no
broken link or anchor, no unresolved reference, no page left out of the navigation — and
documents every public name; the README stays a short front page whose links work.

The build runs once for the file (about 10 s on the 2-core machine, the notebooks
converted, never executed) in a fresh process, with mkdocs-jupyter's cache in a temporary
folder."""

import os
import pathlib
import re
import subprocess
import sys

import pytest

import aerojax
from aerojax.cli import COMMANDS

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
#: The README is a front page; everything else is on the site.
README_LIMIT = 8192
#: A markdown link's target: [text](target).
LINK = re.compile(r"\]\(([^)\s]+)\)")


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The site built with ``--strict`` into a temporary folder."""
    work = tmp_path_factory.mktemp("docs")
    out = work / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "mkdocs",
            "build",
            "--strict",
            "--config-file",
            str(ROOT / "mkdocs.yml"),
            "--site-dir",
            str(out),
        ],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, f"mkdocs build --strict failed:\n{run.stdout}\n{run.stderr}"
    return out


def _page(site, path):
    return (site / path / "index.html").read_text(encoding="utf-8")


def _documented_module(name: str) -> str:
    """The module under which the API reference documents ``aerojax.<name>``."""
    if name in aerojax._MODULE_OF:
        return f"aerojax.{aerojax._MODULE_OF[name]}"
    return getattr(aerojax, name).__module__


def test_every_public_name_is_in_the_api_reference(site):
    html = "\n".join(p.read_text(encoding="utf-8") for p in (site / "api").rglob("index.html"))
    missing = [
        name for name in aerojax.__all__ if f'id="{_documented_module(name)}.{name}"' not in html
    ]
    assert not missing, (
        f"not in the API reference (add them to their floor's page under docs/api/): {missing}"
    )
    assert len(set(aerojax.__all__)) == len(aerojax.__all__)


def test_every_command_is_on_the_command_line_page(site):
    html = _page(site, "cli")
    for name in COMMANDS:
        assert f'id="aerojax-{name}"' in html, name
        assert f"usage: aerojax {name}" in html, name


def test_every_notebook_is_a_tutorial_page(site):
    notebooks = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    assert len(notebooks) >= 8
    for path in notebooks:
        html = _page(site, f"notebooks/{path.stem}")
        assert "jp-Notebook" in html, path.name
        assert "<img" in html, f"{path.name}: no figure (committed without outputs?)"
    index = _page(site, "tutorials")
    assert all(f'href="../notebooks/{p.stem}/"' in index for p in notebooks)


def test_theory_math_is_typeset(site):
    """The theory manual's $...$ reach MathJax as arithmatex elements, its anchors stay."""
    html = _page(site, "theory")
    assert html.count('class="arithmatex"') > 500
    assert "javascripts/mathjax.js" in html and "mathjax@3" in html
    for anchor in [f"s{n}" for n in range(1, 14)] + ["references"]:
        assert f'id="{anchor}"' in html, anchor


def test_validation_page_shows_the_table(site):
    html = _page(site, "validation")
    assert html.count("<tr>") == 36 + 1  # the rows of aerojax validate and the header
    assert "$ aerojax validate" not in html


def test_readme_is_a_short_front_page():
    size = README.stat().st_size
    assert size <= README_LIMIT, f"README.md is {size} bytes: move sections to docs/"


def test_readme_links_resolve():
    """Relative links (the site's pages as docs/*.md) point at files of the repository."""
    text = README.read_text(encoding="utf-8")
    targets = [t for t in LINK.findall(text) if "://" not in t and not t.startswith("#")]
    assert len(targets) >= 15
    broken = [t for t in targets if not (ROOT / t.split("#")[0]).is_file()]
    assert not broken, broken


def test_readme_links_every_guide_page():
    """What left the README is a guide page, and the README points at each one."""
    text = README.read_text(encoding="utf-8")
    pages = sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "docs" / "guide").glob("*.md"))
    assert len(pages) >= 13
    assert [p for p in pages if f"]({p})" not in text] == []


def test_readme_keeps_the_two_commands():
    """The install-and-reproduce command and CI's test command (.ci/run)."""
    text = README.read_text(encoding="utf-8")
    assert ".venv/bin/pip install . && .venv/bin/aerojax paper --out paper-results" in text
    assert '.venv/bin/pip install ".[test]" && .venv/bin/python -m pytest' in text
    ci = (ROOT / ".ci" / "run").read_text()
    assert 'pip install -q ".[test]" && .venv/bin/python -m pytest' in ci
