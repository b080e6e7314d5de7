"""`measure`: corrupt Parquet logs and options that would be ignored give one error line."""

from __future__ import annotations

import pytest


def test_corrupt_parquet_log(user_error, tmp_path):
    f = tmp_path / "run.parquet"
    f.write_bytes(b"\x89PNG\r\n\x1a\nnot parquet at all")
    user_error(["measure", f, "--mass-kg", "10", "--json"], "run.parquet", "readable Parquet")


@pytest.mark.parametrize(
    ("opts", "needles"),
    [
        (["--window", "60:200", "--tolerance", "0.1"], ["--tolerance", "--window 60:200"]),
        (["--window", "60:200", "--rolling-s", "5"], ["--rolling-s", "does not apply"]),
        (["--seed", "5"], ["--seed applies to --uncertainty block-bootstrap only"]),
    ],
)
def test_options_that_would_be_ignored_are_refused(user_error, opts, needles):
    user_error(["measure", "--demo", *opts, "--json"], *needles)


def test_seed_with_bootstrap_still_works(run_cli):
    code, _, err = run_cli(
        "measure", "--demo", "--uncertainty", "block-bootstrap", "--seed", "5", "--json"
    )
    assert code == 0, err
