"""Negative seeds are usage errors (exit 2) on every command that takes --seed, not tracebacks."""

from __future__ import annotations

from importlib import resources

import pytest

SUMMARY = resources.files("locopower") / "data" / "xrl_synthetic_summary.csv"


@pytest.mark.parametrize(
    "args",
    [
        ["fit", "--summary", SUMMARY],
        ["synth-logs", "--out", "{tmp}"],
        ["measure", "--demo", "--uncertainty", "block-bootstrap"],
    ],
)
def test_negative_seed_is_a_usage_error(run_cli, tmp_path, args):
    args = [str(a).replace("{tmp}", str(tmp_path / "o")) for a in args]
    code, out, err = run_cli(*args, "--seed", "-1")
    assert code == 2
    assert out == ""
    assert "Traceback" not in err
    assert "--seed=-1 is outside the range; expected an integer >= 0" in err
