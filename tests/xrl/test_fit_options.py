"""`fit` option values outside their domain are refused up front, naming value and fix."""

from __future__ import annotations

from importlib import resources

import pytest

SUMMARY = resources.files("locopower") / "data" / "xrl_synthetic_summary.csv"


@pytest.mark.parametrize("radius", ["-3", "0", "nan", "inf"])
def test_torque_inner_min_radius_must_be_positive_finite(user_error, radius):
    user_error(
        ["fit", "--summary", SUMMARY, "--torque-inner-min-radius-m", radius, "--json"],
        # nan and inf are refused as numbers by the option's type, the others by the range
        *(
            [f"inner_torque_min_radius_m={radius}", "> 0 m"]
            if radius in ("-3", "0")
            else [f"--torque-inner-min-radius-m='{radius}'", "finite number"]
        ),
    )


def test_printed_torque_range_matches_the_model_file(run_cli, tmp_path):
    import json
    import re

    out_file = tmp_path / "model.json"
    code, out, _ = run_cli("fit", "--summary", SUMMARY, "--out", out_file)
    assert code == 0
    m = re.search(r"torque inner: .* valid ([\d.]+)-([\d.]+) m", out)
    assert m, out
    lo, hi = json.loads(out_file.read_text())["torque"]["inner_radius_range_m"]
    assert float(m.group(1)) == pytest.approx(lo, rel=1e-5)
    assert float(m.group(2)) == pytest.approx(hi, rel=1e-5)


@pytest.mark.parametrize(
    ("opts", "needle"),
    [
        (["--split", "held-out-speeds", "--test-fraction", "0.5"], "does not apply"),
        (["--holdout-frequencies-hz", "0.6"], "applies to --split held-out-speeds only"),
        (["--split", "random", "--holdout-frequencies-hz", "0.6"], "got --split random"),
    ],
)
def test_split_options_that_would_be_ignored_are_refused(user_error, opts, needle):
    user_error(["fit", "--summary", SUMMARY, *opts], needle)


def test_split_options_that_apply_still_work(run_cli):
    code, out, _ = run_cli(
        "fit", "--summary", SUMMARY, "--split", "held-out-speeds", "--holdout-frequencies-hz", "0.6"
    )
    assert code == 0
    assert "7 held out, split=held-out-speeds" in out
