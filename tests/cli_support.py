"""What the in-process CLI tests share: ``run_main`` and the autouse fixture that keeps the
CLI from switching on the persistent compilation cache for the whole test session (import
both into a test module: ``from cli_support import no_persistent_cache, run_main``)."""

import pytest

from aerojax.cli import main


@pytest.fixture(autouse=True)
def no_persistent_cache(monkeypatch):
    """In-process runs must not switch on the compilation cache for the whole test session."""
    monkeypatch.setenv("AEROJAX_CACHE_DIR", "off")


def run_main(capsys, *argv):
    """``aerojax argv…`` in this process: (exit code, stdout, stderr)."""
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err
