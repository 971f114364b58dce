"""The ``aerojax`` command line: ``aerojax <command> [options]``.

One module per sub-command, each exposing ``register(subparsers)`` which adds its parser
and sets ``func`` (a callable ``func(args) -> int | None``) as a default. Adding a command
means adding its module name to :data:`COMMANDS`.

Bad input of any kind — :class:`~aerojax.AerojaxInputError`, a missing or unreadable file,
malformed TOML, an argparse usage error — ends with ONE line
``aerojax: error: <message>`` on stderr and exit code 2, never a traceback. Options are
checked while they are parsed (:class:`aerojax.cli._common.Checked`: ``<option> = <value>
is not allowed: <what is>``), before any computation and before anything is written.

Start-up: the CLI (and only the CLI) enables JAX's persistent compilation cache in
``$AEROJAX_CACHE_DIR`` (default ``~/.cache/aerojax/jax``; set it to ``off`` to disable), so
repeat runs skip XLA compilation; ``aerojax flutter`` (and the flutter search of ``aerojax
lco --speed-ratio``) also keeps its whole job there as one compiled program (``aot/``), so
that repeat runs skip tracing and lowering too. Neither cache can break a run: an entry
that cannot be read, loaded or run is dropped and rebuilt, with one warning line
(:mod:`aerojax.cli.program_cache`).
matplotlib is imported only by the commands that plot.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import tomllib
import warnings

from aerojax.cli import program_cache

#: Sub-command modules of :mod:`aerojax.cli`, in the order ``aerojax --help`` lists them.
COMMANDS = ["flutter", "table2", "stability", "paper", "validate", "lco", "bifurcation",
            "branch", "sweep", "tune", "sensitivity", "vg", "equilibrium"]

#: Exit code for bad input (argparse's convention).
EXIT_USAGE = 2


class UsageError(Exception):
    """An argparse usage error, raised instead of argparse's print-and-exit."""


class ArgumentParser(argparse.ArgumentParser):
    """argparse parser whose errors raise :class:`UsageError` (handled by :func:`main`)."""

    def error(self, message):  # noqa: D102  (argparse API)
        raise UsageError(f"{message} (see '{self.prog} --help')")


def build_parser() -> ArgumentParser:
    """The top-level parser with every sub-command of :data:`COMMANDS` registered."""
    from aerojax import __version__

    parser = ArgumentParser(
        prog="aerojax",
        description="Differentiable nonlinear aeroelasticity of high-aspect-ratio wings "
        "(Eskandary et al. 2012): flutter, divergence, stability plots and the paper's "
        "results.",
    )
    parser.add_argument("--version", action="version", version=f"aerojax {__version__}")
    subparsers = parser.add_subparsers(title="commands", dest="command", metavar="COMMAND")
    subparsers.required = True
    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name}").register(subparsers)
    return parser


def _report_cache_warnings(folder, caught) -> None:
    """One stderr line for each cache entry dropped during the run
    (:mod:`aerojax.cli.program_cache`); other warnings are shown as usual."""
    kept = [w for w in caught if issubclass(w.category, program_cache.KeptProgramWarning)]
    lines = [f"aerojax: warning: {_one_line(w.message)}" for w in kept]
    lines += program_cache.drop_unreadable_entries(
        folder, [w for w in caught if not issubclass(w.category, program_cache.KeptProgramWarning)])
    for line in lines:
        print(line, file=sys.stderr)


def _one_line(message: str) -> str:
    return " ".join(str(message).split())


def main(argv: list[str] | None = None) -> int:
    """Run the ``aerojax`` command line; returns the exit code (0 ok, 2 bad input)."""
    from aerojax import AerojaxInputError

    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        args.cache_folder = program_cache.enable_compilation_cache()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("default")
            warnings.simplefilter("always", program_cache.KeptProgramWarning)
            try:
                code = args.func(args)
            finally:
                _report_cache_warnings(args.cache_folder, caught)
        return 0 if code is None else int(code)
    except SystemExit as exit_:  # --help / --version
        return exit_.code if isinstance(exit_.code, int) else 0
    except (UsageError, AerojaxInputError) as err:
        message = str(err)
    except tomllib.TOMLDecodeError as err:
        message = f"malformed TOML: {err}"
    except OSError as err:  # FileNotFoundError, PermissionError, ...
        where = f"{err.filename}: " if err.filename else ""
        message = f"{where}{err.strerror or err}"
    print(f"aerojax: error: {_one_line(message)}", file=sys.stderr)
    return EXIT_USAGE
