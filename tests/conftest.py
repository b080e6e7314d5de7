"""Fixtures shared by every test folder."""

from __future__ import annotations

import pytest

from locopower.cli.main import main


@pytest.fixture
def run_cli(capsys):
    """Run ``locopower ARGS``; return ``(exit_code, stdout, stderr)``."""

    def run(*args: object) -> tuple[int, str, str]:
        code = main([str(a) for a in args])
        cap = capsys.readouterr()
        return code, cap.out, cap.err

    return run
