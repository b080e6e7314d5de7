"""Fixtures of the report tests: run the CLI in-process and check the one-line error contract."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def fast_report(tmp_path_factory) -> Path:
    """The report built once per session in fast mode (tiny grids), shared by the report tests."""
    from locopower.report.builder import build_report
    from locopower.report.model import ReportSettings

    out = tmp_path_factory.mktemp("report")
    build_report(out, ReportSettings(mode="fast", workers=2), command="pytest")
    return out


@pytest.fixture
def user_error(run_cli):
    """Exit 2, nothing on stdout, one stderr line starting 'Error:' holding every needle."""

    def check(args: list[object], *needles: str) -> str:
        code, out, err = run_cli(*args)
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert code == 2 and out == "" and len(lines) == 1, (code, out, err)
        assert lines[0].startswith("Error:"), err
        for n in needles:
            assert n in lines[0], (n, lines[0])
        return lines[0]

    return check
