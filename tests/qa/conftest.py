"""Fixtures for the QA regression tests: run the CLI and check the one-line error contract."""

from __future__ import annotations

import pytest


@pytest.fixture
def user_error(run_cli):
    """Run the CLI and assert the user-error contract; return the one error line.

    Exit status 2, nothing on stdout, exactly one non-empty stderr line starting with 'Error:'
    (no traceback), containing every given needle.
    """

    def check(args: list[object], *needles: str) -> str:
        code, out, err = run_cli(*args)
        assert code == 2, (code, out, err)
        assert out == ""
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert len(lines) == 1, err
        assert lines[0].startswith("Error:"), err
        for n in needles:
            assert n in lines[0], (n, lines[0])
        return lines[0]

    return check
