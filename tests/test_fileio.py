"""One reader for every file the tool opens (locopower.fileio, issue 27)."""

from __future__ import annotations

import struct
import tracemalloc
import zlib

import pandas as pd
import pytest

from locopower import fileio
from locopower.errors import ConfigError, DataError


def _png(width: int, height: int) -> bytes:
    def chunk(kind: bytes, body: bytes) -> bytes:
        crc = struct.pack(">I", zlib.crc32(kind + body))
        return struct.pack(">I", len(body)) + kind + body + crc

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IEND", b"")


def test_size_cap_is_exact(tmp_path, monkeypatch):
    monkeypatch.setattr(fileio, "MAX_DOCUMENT_BYTES", 100)
    f = tmp_path / "p.json"
    f.write_text('{"a": "' + "x" * 91 + '"}')  # 100 bytes: at the cap
    assert f.stat().st_size == 100
    assert fileio.read_json(f, "--params file")["a"] == "x" * 91
    f.write_text('{"a": "' + "x" * 92 + '"}')
    with pytest.raises(
        DataError, match=r"--params file '.*p.json' is 101 bytes, more than the 100"
    ):
        fileio.read_json(f, "--params file")


@pytest.mark.parametrize(
    ("content", "needle"),
    [
        (b'{"a": 1}\x00junk', "is binary (a NUL byte at offset 8)"),
        (b'{"a": "caf\xe9"}', "is not UTF-8 text (byte 0xe9 at offset 10)"),
        (b'{"a": 1', "is not valid JSON (Expecting ',' delimiter at line 1, column 8)"),
        (b"[1, 2]", "holds a JSON list, not an object"),
        (b"[" * 50000 + b"]" * 50000, "is not valid JSON"),
    ],
)
def test_json_problems_are_one_line(tmp_path, content, needle):
    f = tmp_path / "m.json"
    f.write_bytes(content)
    with pytest.raises(ConfigError) as exc:
        fileio.read_json(f, "model file", fix="pass a model", error=ConfigError)
    msg = str(exc.value)
    assert needle in msg and msg.endswith("; pass a model.") and "\n" not in msg


def test_streams_are_read_up_to_the_cap(monkeypatch):
    # /dev/zero read to the end took 24 GB and the OOM killer (--params /dev/zero, before)
    monkeypatch.setattr(fileio, "MAX_DOCUMENT_BYTES", 1000)
    with pytest.raises(DataError, match="holds more than the 1,000 bytes this input may be"):
        fileio.read_text("/dev/zero", "--params file")
    assert fileio.read_text("/dev/null", "--params file") == ""  # a pipe or device is fine
    with pytest.raises(DataError, match="is not a regular file"):  # tables are files
        fileio.check_input_file("/dev/zero", "log", max_bytes=fileio.MAX_TABLE_BYTES)


def test_missing_and_folder(tmp_path):
    with pytest.raises(DataError, match="does not exist; give one"):
        fileio.read_text(tmp_path / "nope.yaml", "scenario file", fix="give one")
    with pytest.raises(DataError, match="is a folder, not a file"):
        fileio.read_table(tmp_path.joinpath("d.csv").mkdir() or tmp_path / "d.csv", "log")


def test_yaml_syntax_error_in_one_line(tmp_path):
    f = tmp_path / "t.yaml"
    f.write_text("topics:\n  a: [1, 2\n")
    with pytest.raises(DataError) as exc:
        fileio.read_yaml(f, "topic mapping file")
    assert "is not valid YAML" in str(exc.value) and "line 3" in str(exc.value)
    assert "\n" not in str(exc.value)


def test_csv_and_parquet_tables_carry_their_labels(tmp_path):
    csv = tmp_path / "s.csv"
    csv.write_text("# SYNTHETIC logs\n# mass_kg: 37.6\nt,v\n0,1\n1,2\n")
    df = fileio.read_table(csv, "log")
    assert list(df.columns) == ["t", "v"] and df["v"].tolist() == [1, 2]
    assert df.attrs["synthetic"] and df.attrs["meta"]["mass_kg"] == "37.6"
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(pd.DataFrame({"t": [0.0]}))
    table = table.replace_schema_metadata(
        {**table.schema.metadata, b"locopower.synthetic": b"true", b"locopower.label": b"x"}
    )
    pq.write_table(table, tmp_path / "s.parquet")
    df = fileio.read_table(tmp_path / "s.parquet", "log")
    assert df.attrs["synthetic"] and df.attrs["label"] == "x"
    (tmp_path / "junk.parquet").write_bytes(b"PAR1 not really")
    with pytest.raises(DataError, match="is not a readable Parquet file"):
        fileio.read_table(tmp_path / "junk.parquet", "log")
    with pytest.raises(DataError, match=r"unknown type '.xlsx' \(expected .csv"):
        fileio.read_table(tmp_path / "s.xlsx", "log")


def test_image_header_is_checked_before_any_pixel_is_allocated(tmp_path):
    f = tmp_path / "bomb.png"
    f.write_bytes(_png(30000, 30000))  # 2.7 GB as RGB
    tracemalloc.start()
    with pytest.raises(DataError, match=r"declares 30000 x 30000 px \(900,000,000 pixels\)"):
        fileio.read_image(f, "surface image", mode="RGB")
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < 10e6  # bytes: the header only was read


def test_small_image_reads(tmp_path):
    from PIL import Image

    Image.new("RGB", (4, 3), (10, 20, 30)).save(tmp_path / "ok.png")
    rgb = fileio.read_image(tmp_path / "ok.png", "surface image", mode="RGB")
    assert rgb.shape == (3, 4, 3) and rgb[0, 0].tolist() == [10, 20, 30]
    (tmp_path / "t.png").write_text("text")
    with pytest.raises(DataError, match="is not an image PIL can read"):
        fileio.read_image(tmp_path / "t.png", "surface image")
