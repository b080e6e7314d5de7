"""Partial rebuilds keep the other sections; an unwritable report folder is one error line.

The builder is exercised with two toy sections (fast: no simulation), registered as modules, so
the test checks the builder's bookkeeping rather than the studies.
"""

from __future__ import annotations

import json
import shutil
import sys
import types
from pathlib import Path

import pandas as pd
import pytest

from locopower.report import builder
from locopower.report.model import ReportSettings

RUNS: list[str] = []


def _toy(key: str, depends: tuple[str, ...] = ()) -> types.ModuleType:
    mod = types.ModuleType(f"toy_sections_{key}")
    src = f"KEY = {key!r}\nTITLE = 'Toy section {key}'\nDEPENDS = {depends!r}\n"
    exec(compile(src, mod.__name__, "exec"), mod.__dict__)
    mod.params = lambda settings: {"seed": settings.seed}

    def run(w, settings):
        RUNS.append(key)
        w.text(f"paragraph of {key}")
        w.table(pd.DataFrame({"x": [1.0, 2.0]}), "t", f"table of {key}")

    mod.run = run
    return mod


@pytest.fixture
def toy_sections(monkeypatch):
    mods = [_toy("first"), _toy("second"), _toy("third", depends=("first",))]
    for m in mods:
        monkeypatch.setitem(sys.modules, m.__name__, m)
    monkeypatch.setattr(builder, "SECTION_MODULES", tuple(m.__name__ for m in mods))
    monkeypatch.setattr(builder.inspect, "getsource", lambda m: m.__name__)
    RUNS.clear()
    return mods


def _sections_in(index: Path) -> list[str]:
    meta = json.loads((index.parent / "report.json").read_text())
    return [s["key"] for s in meta["sections"]]


def test_partial_rebuild_keeps_other_sections(toy_sections, tmp_path):
    first = tmp_path / "report"
    builder.build_report(first, ReportSettings(mode="fast"), command="test")
    assert RUNS == ["first", "second", "third"]
    copy = tmp_path / "r2"
    shutil.copytree(first, copy)  # the issue's `cp -r report r2`
    RUNS.clear()
    index = builder.build_report(
        copy, ReportSettings(mode="fast"), sections=["second"], use_cache=False, command="t"
    )
    assert RUNS == ["second"]  # only the asked section ran ...
    assert _sections_in(index) == ["first", "second", "third"]  # ... and none was dropped
    html = index.read_text()
    for key in ("first", "second", "third"):
        assert f"paragraph of {key}" in html
        assert f"id='{key}'" in html


def test_partial_rebuild_of_a_dependent_section_uses_the_cached_upstream(toy_sections, tmp_path):
    out = tmp_path / "report"
    builder.build_report(out, ReportSettings(mode="fast"), command="test")
    RUNS.clear()
    index = builder.build_report(
        out, ReportSettings(mode="fast"), sections=["third"], use_cache=False, command="t"
    )
    assert RUNS == ["third"]
    assert _sections_in(index) == ["first", "second", "third"]


def test_dependent_section_alone_in_an_empty_folder_is_refused(toy_sections, tmp_path):
    from locopower.errors import ConfigError

    with pytest.raises(ConfigError, match="needs section"):
        builder.build_report(tmp_path / "new", ReportSettings(mode="fast"), sections=["third"])


def test_sections_of_another_mode_are_not_mixed_in(toy_sections, tmp_path):
    out = tmp_path / "report"
    builder.build_report(out, ReportSettings(mode="fast"), command="test")
    index = builder.build_report(out, ReportSettings(mode="default"), sections=["second"])
    assert _sections_in(index) == ["second"]


def test_reproduce_into_an_unwritable_folder_is_one_error_line(user_error):
    # /proc refuses new folders (FileNotFoundError from mkdir); a path below a file is the
    # portable sibling (NotADirectoryError).
    if Path("/proc").is_dir():
        user_error(["reproduce", "--out", "/proc/lp_rep", "--section", "chart"], "/proc/lp_rep")


def test_reproduce_below_a_file_is_one_error_line(user_error, tmp_path):
    f = tmp_path / "a_file"
    f.write_text("x")
    user_error(["reproduce", "--out", f / "sub", "--fast"], "cannot create output folder")


def test_reproduce_help_lists_every_section_key(run_cli):
    code, out, _ = run_cli("reproduce", "--help")
    assert code == 0
    for key, title in builder.section_index():
        assert key in out and title[:30] in out


def test_read_only_report_folder_is_one_error_line(user_error, tmp_path):
    import os

    if os.geteuid() == 0:
        pytest.skip("root ignores folder permissions")
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        user_error(["reproduce", "--out", ro, "--section", "xrl_models"], "--out")
    finally:
        ro.chmod(0o700)
