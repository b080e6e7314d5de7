"""Sections that run no simulation (``BESIDE = True``) run in a side process while the main
process runs the others; the report is the same as a serial build.

Toy sections (registered as modules, forked into the side process) record the process they
ran in and what they read, so the test checks the builder's scheduling, not the studies.
"""

from __future__ import annotations

import json
import os
import sys
import types

import pandas as pd
import pytest

import locopower.cli.reproduce  # noqa: F401  (its help lists the real sections: import it first)
from locopower.errors import ConfigError
from locopower.report import builder
from locopower.report.model import ReportSettings


def _toy(key: str, *, beside: bool = False, depends: tuple[str, ...] = (), fail: bool = False):
    mod = types.ModuleType(f"toy_lane_{key}")
    src = (
        f"KEY = {key!r}\nTITLE = 'Toy section {key}'\nDEPENDS = {depends!r}\nBESIDE = {beside!r}\n"
    )
    exec(compile(src, mod.__name__, "exec"), mod.__dict__)
    mod.params = lambda settings: {"seed": settings.seed}

    def run(w, settings):
        if fail:
            raise ConfigError(f"toy section {key} refuses")
        read = [str(pd.read_csv(w.root / d / "t.csv")["who"].iloc[0]) for d in depends]
        w.text(f"{key} ran in {os.getpid()} after reading {read}")
        w.table(pd.DataFrame({"who": [f"{key}@{os.getpid()}"]}), "t", f"table of {key}")

    mod.run = run
    return mod


@pytest.fixture
def lane_sections(monkeypatch):
    def install(*mods):
        for m in mods:
            monkeypatch.setitem(sys.modules, m.__name__, m)
        monkeypatch.setattr(builder, "SECTION_MODULES", tuple(m.__name__ for m in mods))
        monkeypatch.setattr(builder.inspect, "getsource", lambda m: m.__name__)

    return install


def _texts(out):
    meta = json.loads((out / "report.json").read_text())
    return [s["key"] for s in meta["sections"]], {
        s["key"]: s["summary"][0] for s in meta["sections"]
    }


def test_beside_sections_run_in_another_process_and_are_joined_before_their_readers(
    lane_sections, tmp_path
):
    lane_sections(
        _toy("plans", beside=True),
        _toy("models", beside=True),
        _toy("sims"),
        _toy("card", depends=("plans", "sims")),
    )
    out = tmp_path / "report"
    builder.build_report(out, ReportSettings(mode="fast", workers=2), command="t")
    order, text = _texts(out)
    assert order == ["plans", "models", "sims", "card"]  # report order, not finishing order
    me = str(os.getpid())
    assert f"ran in {me} " in text["sims"] and f"ran in {me} " in text["card"]
    side = text["plans"].split()[3]
    assert side != me and text["models"].split()[3] == side  # one side process, both there
    # the reader saw the side section's finished table (written in the side process)
    assert f"plans@{side}" in text["card"] and f"sims@{me}" in text["card"]
    # a second build reuses every section from the cache, the side ones included
    index = builder.build_report(out, ReportSettings(mode="fast", workers=2), command="t")
    meta = json.loads((index.parent / "report.json").read_text())
    assert all(s["cached"] for s in meta["sections"])


def test_one_worker_runs_every_section_in_this_process(lane_sections, tmp_path):
    lane_sections(_toy("plans", beside=True), _toy("sims"))
    out = tmp_path / "report"
    builder.build_report(out, ReportSettings(mode="fast", workers=1), command="t")
    _, text = _texts(out)
    assert all(f"ran in {os.getpid()} " in t for t in text.values())
    assert builder.side_sections([sys.modules["toy_lane_plans"]], ReportSettings()) == []


def test_an_error_in_a_side_section_is_the_build_error(lane_sections, tmp_path):
    lane_sections(_toy("plans", beside=True, fail=True), _toy("sims"))
    with pytest.raises(ConfigError, match="toy section plans refuses"):
        builder.build_report(tmp_path / "r", ReportSettings(mode="fast", workers=2), command="t")


@pytest.mark.parametrize(("before", "after"), [(None, "0"), ("1", "1")])
def test_reproduce_starts_no_background_kernel_build_unless_asked(
    lane_sections, tmp_path, run_cli, monkeypatch, before, after
):
    """The ahead-of-time kernel build (~20 s of CPU) would compete with the report's
    simulations: reproduce turns it off unless LOCOPOWER_KERNEL_BUILD is set."""
    from locopower.planning.backends.compiled.backend import ENV_BUILD

    lane_sections(_toy("plans", beside=True), _toy("sims"))
    if before is None:
        monkeypatch.delenv(ENV_BUILD, raising=False)
    else:
        monkeypatch.setenv(ENV_BUILD, before)
    code, _, _ = run_cli("reproduce", "--fast", "--out", tmp_path / "r", "--json")
    assert code == 0
    assert os.environ.get(ENV_BUILD) == after
