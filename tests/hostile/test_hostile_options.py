"""Hostile inputs for options, cache and outcomes (issue 27), run in process.

The cases and their verdicts are in :mod:`hostile_cases` (an option that does not apply to the
chosen lateral law, gear model, gait or planning mode; ``LOCOPOWER_KERNEL`` and the kernel
cache; degenerate simulations; sweep versus simulate; calibrate's options; YAML errors; bag
fields and joints). Each must end with its expected verdict: a clean error (exit 2, one
``Error:`` line naming the option or value), or a correct result. ``tally.py`` counts the
verdicts of the same cases in subprocesses (before/after figures for the report).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

from locopower.cli.main import main

sys.path.insert(0, str(Path(__file__).resolve().parent))  # the case table beside this file
import hostile_cases as hc


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    root = tmp_path_factory.mktemp("hostile")
    return {**hc.make_files(root / "files"), **hc.make_bags(root / "bags")}


def _ids():
    # the case list needs paths only to build argv: ids from a placeholder tree
    return [c.id for c in hc.cases(_placeholder())]


def _placeholder():
    names = (
        "yaml_bad1 yaml_bad2 yaml_bad3 yaml_tab params_rigid params_fds params_constant "
        "mt_inf_power mt_neg_inf_power mt_nan_power mt_inf_speed cal_out_of_range afile out "
        "root fit_bag topics topics_bad_yaml topics_unknown_joint meas_bag"
    ).split()
    return {n: f"<{n}>" for n in names}


CASE_IDS = _ids()


def test_there_are_enough_distinct_cases():
    assert len(CASE_IDS) >= 150 and len(set(CASE_IDS)) == len(CASE_IDS)


@pytest.mark.parametrize("case_id", CASE_IDS)
def test_hostile_case(case_id, files, capsys, monkeypatch):
    case = next(c for c in hc.cases(files) if c.id == case_id)
    monkeypatch.setenv("LOCOPOWER_KERNEL_BUILD", "0")
    monkeypatch.setattr("locopower.planning.backends.compiled.backend._build_note", None)
    for k, v in case.env.items():
        monkeypatch.setenv(k, v)
    try:
        code = main(list(case.argv))
    except BaseException as exc:
        code, err = 1, f"Traceback (most recent call last): {type(exc).__name__}: {exc}"
        cap = capsys.readouterr()
        out = cap.out
    else:
        cap = capsys.readouterr()
        out, err = cap.out, cap.err
    verdict = hc.classify(case, code, out, err)
    want = "clean error" if case.expect == "refuse" else "correct"
    if os.environ.get("HOSTILE_TALLY"):
        with open(os.environ["HOSTILE_TALLY"], "a") as fh:
            fh.write(f"{verdict}\t{case.id}\n")
    assert verdict == want, (case.argv, code, out[-1000:], err[-2000:])
