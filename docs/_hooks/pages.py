"""MkDocs hook of the documentation site (mkdocs.yml): pages made at build time, so that
they cannot go stale.

* ``notebooks/NN_name.ipynb``: the executed notebooks of ``notebooks/``, rendered by
  mkdocs-jupyter as they are committed (never executed by the build);
* ``cli.md``: the ``--help`` of ``aerojax`` and of every command in
  :data:`aerojax.cli.COMMANDS`, read from the argparse parsers themselves.

It also lets a page's links work both on GitHub and on the site: a link to a notebook is
written as the repository path (``../notebooks/01_linear_stability.ipynb`` from
``docs/tutorials.md``) and served at ``notebooks/...`` of the site, one folder up less. And
it shows the plain-text table of ``aerojax validate`` on ``validation.md`` (the page's
source, which ``tests/test_validation_cases.py`` compares with the command's output) as a
table.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import pathlib
import re

from mkdocs.plugins import event_priority
from mkdocs.structure.files import File, Files

ROOT = pathlib.Path(__file__).resolve().parents[2]
NOTEBOOKS = ROOT / "notebooks"
#: Width of the help text on the command-line page (argparse reads ``COLUMNS``).
HELP_WIDTH = 96


#: A markdown link target that climbs out of docs/ into the repository's notebooks/.
NOTEBOOK_LINK = re.compile(r"\]\((?P<up>(?:\.\./)+)notebooks/(?P<rest>[^)\s]+)\)")
#: The fenced block of ``aerojax validate``'s output on the validation page.
VALIDATE_BLOCK = re.compile(r"```text\n\$ aerojax validate\n(?P<table>.*?)\n```", re.DOTALL)


def notebooks() -> list[pathlib.Path]:
    """The tutorial notebooks, in their numbered order."""
    return sorted(NOTEBOOKS.glob("[0-9][0-9]_*.ipynb"))


@contextlib.contextmanager
def _columns(width: int):
    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = str(width)
    try:
        yield
    finally:
        if old is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = old


def command_help() -> list[tuple[str, str, str]]:
    """``(command, one-line summary, --help text)`` for ``aerojax`` and each command of
    :data:`aerojax.cli.COMMANDS`, in that order."""
    from aerojax.cli import COMMANDS, build_parser

    with _columns(HELP_WIDTH):
        parser = build_parser()
        (sub,) = (a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        summaries = {c.dest: c.help or "" for c in sub._choices_actions}
        pages = [("aerojax", parser.description or "", parser.format_help())]
        pages += [
            (name, summaries.get(name, ""), sub.choices[name].format_help()) for name in COMMANDS
        ]
    return pages


def cli_page() -> str:
    """The markdown of the command-line reference page."""
    lines = [
        "# Command line reference",
        "",
        "Every command of `aerojax` with its `--help`, generated from the argparse parsers "
        "when the site is built (`docs/_hooks/pages.py`), so it is always the installed "
        "version's. The [command-line guide](guide/command-line.md) shows the commands at "
        "work with their output.",
        "",
        "| command | what it does |",
        "|---|---|",
    ]
    pages = command_help()
    lines += [
        f"| [`aerojax {name}`](#aerojax-{name}) | {summary} |" for name, summary, _ in pages[1:]
    ]
    for name, _, text in pages:
        title = name if name == "aerojax" else f"aerojax {name}"
        anchor = "aerojax" if name == "aerojax" else f"aerojax-{name}"
        lines += ["", f"## `{title}` {{ #{anchor} }}", "", "```text", text.rstrip(), "```"]
    return "\n".join(lines) + "\n"


@event_priority(100)  # before mkdocs-jupyter's on_files, which claims the .ipynb files
def on_files(files: Files, config) -> Files:
    for path in notebooks():  # a real file (mkdocs-jupyter wraps it), at its repository path
        files.append(
            File(
                path.relative_to(ROOT).as_posix(),
                src_dir=str(ROOT),
                dest_dir=config.site_dir,
                use_directory_urls=config.use_directory_urls,
            )
        )
    files.append(File.generated(config, "cli.md", content=cli_page()))
    return files


def notebook_links(markdown: str, src_uri: str) -> str:
    """Links from a page to the repository's notebooks, as the site serves them."""
    depth = src_uri.count("/")  # folders between docs/ and the page

    def site_link(m: re.Match) -> str:
        if len(m["up"]) // 3 != depth + 1:  # not docs/../notebooks: leave it (strict warns)
            return m.group(0)
        return f"]({'../' * depth}notebooks/{m['rest']})"

    return NOTEBOOK_LINK.sub(site_link, markdown)


def fixed_width_rows(table: str) -> list[list[str]]:
    """The cells of a plain-text table whose second line is dashes under each column
    (as :func:`aerojax.studies.validation.format_table` prints it): header row first."""
    lines = table.splitlines()
    spans = [m.span() for m in re.finditer(r"-+", lines[1])]
    starts = [a for a, _ in spans] + [None]
    return [
        [line[a:b].strip() for a, b in zip(starts, starts[1:])] for line in [lines[0], *lines[2:]]
    ]


def markdown_table(rows: list[list[str]]) -> str:
    header, *body = rows
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell.replace("|", "\\|") for cell in row) + " |" for row in body]
    return "\n".join(lines)


def on_page_markdown(markdown: str, page, config, files) -> str:
    markdown = notebook_links(markdown, page.file.src_uri)
    if page.file.src_uri == "validation.md":
        m = VALIDATE_BLOCK.search(markdown)
        if m is None:
            raise ValueError("validation.md: no ```text block starting '$ aerojax validate'")
        markdown = (
            markdown[: m.start()]
            + markdown_table(fixed_width_rows(m["table"]))
            + markdown[m.end() :]
        )
    return markdown


#: nbconvert's MathJax 2 loader and configuration, which mkdocs-jupyter leaves in a notebook
#: page with an empty URL; the site's MathJax 3 (docs/javascripts/mathjax.js) typesets it.
NBCONVERT_MATHJAX = re.compile(
    r'<!-- Load mathjax -->\s*<script src="">\s*</script>\s*<!-- MathJax configuration -->\s*'
    r'<script type="text/x-mathjax-config">.*?</script>',
    re.DOTALL,
)


def on_post_page(output: str, page, config) -> str:
    if page.file.src_uri.endswith(".ipynb"):
        output = NBCONVERT_MATHJAX.sub("", output, count=1)
    return output
