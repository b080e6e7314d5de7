"""`measure` with a corrupt Parquet log: one error line, not a pyarrow traceback."""

from __future__ import annotations


def test_corrupt_parquet_log(user_error, tmp_path):
    f = tmp_path / "run.parquet"
    f.write_bytes(b"\x89PNG\r\n\x1a\nnot parquet at all")
    user_error(["measure", f, "--mass-kg", "10", "--json"], "run.parquet", "as Parquet")
