"""Hostile files and numbers (issue 27): every case of ``files_numbers_cases.py`` run in-process.

A refused input exits 2 with one ``Error:`` line naming the file or value (and nothing on
stdout, no traceback); a valid input next to them is accepted; a unit slip relative to the
robot is warned about or refused with the numbers.
"""

from __future__ import annotations

import files_numbers_cases as hostile
import pytest


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    return hostile.make_files(tmp_path_factory.mktemp("hostile"))


@pytest.fixture(autouse=True)
def small_caps(monkeypatch):
    """The size caps the cases' "too big" files are written for."""
    import locopower.fileio as fileio

    monkeypatch.setattr(fileio, "MAX_DOCUMENT_BYTES", hostile.SMALL_DOCUMENT_BYTES)
    monkeypatch.setattr(fileio, "MAX_TABLE_BYTES", hostile.SMALL_TABLE_BYTES)


def _has(line: str, needle: str) -> bool:
    return any(n in line for n in needle.split("|"))


def _params():
    for case in hostile.CASES:
        marks = [pytest.mark.slow] if case.slow and case.expect == "ok" else []
        yield pytest.param(case, id=case.id, marks=marks)


@pytest.mark.parametrize("case", list(_params()))
def test_hostile_case(case, files, run_cli):
    code, out, err = run_cli(*case.argv(files))
    assert "Traceback" not in err, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    if case.expect == "error":
        assert code == 2, (code, out[-500:], err[-2000:])
        assert out == "", out[-500:]
        assert len(lines) == 1 and lines[0].startswith("Error:"), err
        for n in case.needles:
            assert _has(lines[0], n), (n, lines[0])
        return
    assert code == 0, err[-2000:]
    if case.expect == "warn":
        warned = [ln for ln in lines if ln.startswith("warning:")]
        assert any(all(_has(w, n) for n in case.needles) for w in warned), err


def test_there_are_enough_cases():
    assert len(hostile.CASES) >= 150
    assert len({c.id for c in hostile.CASES}) == len(hostile.CASES)
