"""`synth-logs --kind raw` refuses impossible sizes and bad rates up front, naming the values."""

from __future__ import annotations

import pytest


@pytest.mark.parametrize(
    ("opts", "needles"),
    [
        (["--sample-rate-hz", "1e7"], ["sample_rate_hz=1e+07", "1.18e+10 sample rows", "limit"]),
        (["--cycles", "100000"], ["cycles=100000", "--cycles"]),
        (["--sample-rate-hz", "nan"], ["--sample-rate-hz='nan'", "finite number"]),
        (["--sample-rate-hz", "0"], ["sample_rate_hz=0"]),
        (["--cycles", "0"], ["cycles=0", ">= 1"]),
    ],
)
def test_raw_size_and_rate_checked(user_error, tmp_path, opts, needles):
    user_error(["synth-logs", "--out", tmp_path, "--kind", "raw", *opts], *needles)
    assert not list(tmp_path.iterdir())  # nothing half-written


@pytest.mark.parametrize(
    ("opts", "needle"),
    [
        (["--sample-rate-hz", "50"], "--sample-rate-hz applies to --kind raw only"),
        (["--cycles", "2"], "--cycles applies to --kind raw only"),
        (["--noise-free", "--noise-scale", "2"], "no effect with --noise-free"),
    ],
)
def test_options_that_would_be_ignored_are_refused(user_error, tmp_path, opts, needle):
    user_error(["synth-logs", "--out", tmp_path, *opts], needle)
