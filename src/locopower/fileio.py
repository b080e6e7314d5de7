"""Reading every file the tool opens: one place for checks, size caps and error messages.

Each reader takes ``what`` (how the user knows the file: ``"--params file"``, ``"summary
table"``) and ``fix`` (one sentence saying what to give instead) and raises one
:class:`~locopower.errors.DataError` (or the ``error`` class asked for) naming the file, what is
wrong with it and the fix; never a traceback, never a half-read file.

What is checked, before anything is parsed:

- the path names a regular file that can be opened (not missing, not a folder; documents may
  also come from a pipe such as ``/dev/stdin``, read up to the cap, so ``/dev/zero`` is refused
  after 64 MiB rather than read until the memory is gone);
- its size is under a cap (:data:`MAX_TABLE_BYTES` for tables, :data:`MAX_DOCUMENT_BYTES` for
  JSON/YAML documents, :data:`MAX_IMAGE_BYTES` for images), so that a wrong file is refused
  before it is loaded into memory;
- text is text: a NUL byte in the first 64 KiB means binary, and the bytes must be UTF-8;
- images declare at most :data:`MAX_IMAGE_PIXELS` pixels in their header, checked before the
  pixels are decoded (a 30000 x 30000 px PNG header would otherwise allocate 2.7 GB).

Tables (:func:`read_table`) are CSV (``#`` comment lines allowed, ``# key: value`` header lines
returned as metadata), TSV or Parquet; their metadata says whether the file is labelled
synthetic. Numbers inside the files are checked by :mod:`locopower.numbers`.
"""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path
from typing import Any

from locopower.errors import DataError, LocopowerError

__all__ = [
    "MAX_DOCUMENT_BYTES",
    "MAX_IMAGE_BYTES",
    "MAX_IMAGE_PIXELS",
    "MAX_TABLE_BYTES",
    "TABLE_SUFFIXES",
    "check_input_file",
    "read_image",
    "read_json",
    "read_table",
    "read_text",
    "read_yaml",
]

#: Largest table (CSV/Parquet log, results, measurements) read [bytes]: 1 GiB.
MAX_TABLE_BYTES = 1 << 30
#: Largest JSON/YAML document (model, parameter, scenario, sidecar, topics file) [bytes]: 64 MiB.
MAX_DOCUMENT_BYTES = 64 << 20
#: Largest image file (terrain, occupancy map) [bytes]: 256 MiB.
MAX_IMAGE_BYTES = 256 << 20
#: Most pixels an image may declare (a 6000 x 6000 px map; ~36 MB as grey levels).
MAX_IMAGE_PIXELS = 36_000_000
#: Table file types by suffix.
TABLE_SUFFIXES = {
    ".csv": "csv", ".txt": "csv", ".tsv": "tsv", ".parquet": "parquet", ".pq": "parquet",
}  # fmt: skip
#: How much of a text file is searched for NUL bytes [bytes].
_SNIFF_BYTES = 65536
#: First-line label of a synthetic log (``# SYNTHETIC ...``).
SYNTHETIC_LABEL = "SYNTHETIC"


def _mib(n: float) -> str:
    return f"{n / (1 << 20):.4g} MiB" if n >= 1 << 20 else f"{int(n):,} bytes"


def _fail(error: type[LocopowerError], what: str, path: Path, problem: str, fix: str):
    msg = f"{what} {str(path)!r} {problem}"
    if fix:
        msg += f"; {fix}"
    return error(msg.rstrip(".") + ".")


def check_input_file(
    path: str | Path,
    what: str,
    *,
    fix: str = "",
    max_bytes: int | None = None,
    error: type[LocopowerError] = DataError,
    streams: bool = False,
) -> Path:
    """Return ``path`` as a :class:`~pathlib.Path` if it is a readable regular file under the
    size cap; otherwise raise ``error`` saying what it is instead and ``fix``.

    Parameters
    ----------
    path
        The file.
    what
        How the user knows the file (``"--params file"``), the start of the message.
    fix
        What to give instead (one sentence, no final full stop).
    max_bytes
        Size cap [bytes]; default :data:`MAX_DOCUMENT_BYTES` (read when called).
    error
        The :class:`~locopower.errors.LocopowerError` subclass raised.
    streams
        Also accept a pipe or character device (``/dev/stdin``, ``<(...)``); the caller then
        reads at most ``max_bytes`` from it (:func:`read_text` does).
    """
    p = Path(path)
    max_bytes = MAX_DOCUMENT_BYTES if max_bytes is None else max_bytes
    if str(path) == "":
        raise error(f"{what}: the path is empty; {fix or 'give a file path'}.")
    try:
        st = p.stat()
    except FileNotFoundError:
        raise _fail(error, what, p, "does not exist", fix) from None
    except OSError as exc:
        raise _fail(error, what, p, f"cannot be opened ({exc.strerror or exc})", fix) from None
    if stat.S_ISDIR(st.st_mode):
        raise _fail(error, what, p, "is a folder, not a file", fix)
    stream = stat.S_ISFIFO(st.st_mode) or stat.S_ISCHR(st.st_mode)
    if not stat.S_ISREG(st.st_mode) and not (streams and stream):
        raise _fail(error, what, p, "is not a regular file (a device, pipe or socket)", fix)
    if st.st_size > max_bytes:
        raise _fail(
            error,
            what,
            p,
            f"is {_mib(st.st_size)}, more than the {_mib(max_bytes)} this input may be",
            fix or "check that it is the right file",
        )
    if not os.access(p, os.R_OK):
        raise _fail(error, what, p, "cannot be read (permission denied)", fix)
    return p


def _read_bytes(p: Path, what: str, fix: str, error: type[LocopowerError], max_bytes: int) -> bytes:
    try:
        with p.open("rb") as fh:
            data = fh.read(max_bytes + 1)  # bounded: a pipe or /dev/zero has no size
    except OSError as exc:
        raise _fail(error, what, p, f"cannot be read ({exc.strerror or exc})", fix) from None
    if len(data) > max_bytes:
        raise _fail(
            error, what, p, f"holds more than the {_mib(max_bytes)} this input may be",
            fix or "check that it is the right file",
        )  # fmt: skip
    return data


def _check_text(
    data: bytes, p: Path, what: str, fix: str, error: type[LocopowerError], *, partial: bool
) -> str:
    nul = data.find(b"\x00", 0, _SNIFF_BYTES)
    if nul >= 0:
        raise _fail(error, what, p, f"is binary (a NUL byte at offset {nul}), not text", fix)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        if partial and exc.start >= len(data) - 3:  # a character cut by the sniff window
            return data[: exc.start].decode("utf-8-sig")
        raise _fail(
            error,
            what,
            p,
            f"is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})",
            fix,
        ) from None


def read_text(
    path: str | Path,
    what: str,
    *,
    fix: str = "",
    max_bytes: int | None = None,
    error: type[LocopowerError] = DataError,
) -> str:
    """The UTF-8 text of a file (checked by :func:`check_input_file`; binary refused)."""
    max_bytes = MAX_DOCUMENT_BYTES if max_bytes is None else max_bytes
    p = check_input_file(path, what, fix=fix, max_bytes=max_bytes, error=error, streams=True)
    data = _read_bytes(p, what, fix, error, max_bytes)
    return _check_text(data, p, what, fix, error, partial=False)


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


def read_json(
    path: str | Path,
    what: str,
    *,
    fix: str = "",
    max_bytes: int | None = None,
    error: type[LocopowerError] = DataError,
    expect: type | None = dict,
) -> Any:
    """A JSON document read from a text file; ``expect`` (default ``dict``) is the type its top
    level must have (``None``: any)."""
    p = Path(path)
    text = read_text(p, what, fix=fix, max_bytes=max_bytes, error=error)
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise _fail(
            error, what, p, f"is not valid JSON ({exc.msg} at line {exc.lineno}, column "
            f"{exc.colno})", fix,
        ) from None  # fmt: skip
    except (ValueError, RecursionError) as exc:  # e.g. a 5000-digit integer, deep nesting
        raise _fail(error, what, p, f"is not valid JSON ({_one_line(exc)[:120]})", fix) from None
    if expect is not None and not isinstance(doc, expect):
        want = {dict: "an object {...}", list: "a list [...]"}.get(expect, expect.__name__)
        raise _fail(error, what, p, f"holds a JSON {type(doc).__name__}, not {want}", fix)
    return doc


def read_yaml(
    path: str | Path,
    what: str,
    *,
    fix: str = "",
    max_bytes: int | None = None,
    error: type[LocopowerError] = DataError,
) -> Any:
    """A YAML document (``yaml.safe_load``) read from a text file; syntax errors in one line."""
    import yaml

    p = Path(path)
    text = read_text(p, what, fix=fix, max_bytes=max_bytes, error=error)
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        from locopower.errors import yaml_error_line

        raise _fail(error, what, p, f"is not valid YAML: {yaml_error_line(exc)}", fix) from None
    except RecursionError:
        raise _fail(error, what, p, "is not valid YAML (nested too deeply)", fix) from None


def _header_meta(text: str) -> dict[str, str]:
    """``# key: value`` lines at the top of a CSV, as a dict (the first line also as
    ``label`` when it is a comment)."""
    meta: dict[str, str] = {}
    for line in text.splitlines():
        if not line.startswith("#"):
            break
        key, sep, value = line[1:].partition(":")
        if sep and key.strip():
            meta[key.strip()] = value.strip()
    return meta


def read_table(
    path: str | Path,
    what: str = "table",
    *,
    fix: str = "pass a CSV or Parquet table",
    max_bytes: int | None = None,
    error: type[LocopowerError] = DataError,
    keep_default_na: bool = True,
    dtype: Any = None,
    suffixes: tuple[str, ...] = tuple(TABLE_SUFFIXES),
    other_as_csv: bool = False,
):
    """Read a CSV/TSV (``#`` comment lines allowed) or Parquet table into a DataFrame.

    ``df.attrs`` holds ``source`` (the path), ``meta`` (``# key: value`` header lines of a CSV,
    the ``locopower.*`` keys of a Parquet file's metadata), ``label`` (a CSV's first comment
    line, or Parquet ``locopower.label``) and ``synthetic`` (labelled ``SYNTHETIC``).

    Parameters
    ----------
    keep_default_na
        Passed to :func:`pandas.read_csv`; ``False`` keeps words such as ``nan``, ``inf`` or
        ``NA`` as text (only empty cells are missing), for readers that give them a meaning.
    dtype
        Passed to :func:`pandas.read_csv` (``str``: every cell as text, typed by the caller).
    suffixes
        File types accepted (keys of :data:`TABLE_SUFFIXES`).
    other_as_csv
        Read a file of any other type as CSV (``run.log``) instead of refusing it.
    """
    import pandas as pd

    p = Path(path)
    kind = TABLE_SUFFIXES.get(p.suffix.lower()) if p.suffix.lower() in suffixes else None
    if kind is None and other_as_csv:
        kind = "csv"
    if kind is None:
        types = ", ".join(dict.fromkeys(suffixes))
        raise _fail(error, what, p, f"has an unknown type {p.suffix!r} (expected {types})", fix)
    max_bytes = MAX_TABLE_BYTES if max_bytes is None else max_bytes
    p = check_input_file(p, what, fix=fix, max_bytes=max_bytes, error=error)
    if kind == "parquet":
        import pyarrow.parquet as pq

        try:
            table = pq.read_table(p)
            md = table.schema.metadata or {}
            df = table.to_pandas()
        except Exception as exc:  # pyarrow raises several unrelated types for a bad file
            why = _one_line(str(exc).replace(f"'{p}'", "").replace(str(p), "")).split(". ")[0]
            raise _fail(
                error, what, p, f"is not a readable Parquet file ({why[:160]})", fix
            ) from None
        meta = {
            k.decode(errors="replace")[len("locopower.") :]: v.decode(errors="replace")
            for k, v in md.items()
            if k.startswith(b"locopower.")
        }
        label = meta.get("label", "")
        synthetic = meta.get("synthetic", "").lower() == "true"
        attrs = dict(df.attrs)
        if b"PANDAS_ATTRS" in md:  # DataFrame.attrs as pandas writes them (pd.read_parquet)
            try:
                attrs = {**attrs, **json.loads(md[b"PANDAS_ATTRS"])}
            except (ValueError, TypeError):
                pass
    else:
        try:
            with p.open("rb") as fb:
                head = fb.read(_SNIFF_BYTES)
        except OSError as exc:
            raise _fail(error, what, p, f"cannot be read ({exc.strerror or exc})", fix) from None
        text = _check_text(head, p, what, fix, error, partial=True)
        try:
            df = pd.read_csv(
                p,
                comment="#",
                sep="\t" if kind == "tsv" else ",",
                skipinitialspace=True,
                keep_default_na=keep_default_na,
                na_values=None if keep_default_na else [""],
                dtype=dtype,
                encoding="utf-8-sig",
            )
        except pd.errors.EmptyDataError:
            raise _fail(error, what, p, "is empty (no header line)", fix) from None
        except (pd.errors.ParserError, UnicodeDecodeError, OSError, ValueError) as exc:
            raise _fail(
                error, what, p, f"is not a readable CSV table ({_one_line(exc)[:160]})", fix
            ) from None
        meta = _header_meta(text)
        first = text.split("\n", 1)[0]
        label = first.lstrip("# ").strip() if first.startswith("#") else ""
        synthetic = first.lstrip("# ").upper().startswith(SYNTHETIC_LABEL)
        attrs = {}
    synthetic = synthetic or str(attrs.get("synthetic", "")).lower() in ("true", "1")
    label = label or str(attrs.get("label", ""))
    df.attrs = {**attrs, "source": str(p), "meta": meta, "label": label, "synthetic": synthetic}
    return df


def read_image(
    path: str | Path,
    what: str,
    *,
    mode: str = "L",
    fix: str = "give a PNG or PGM image",
    max_bytes: int | None = None,
    max_pixels: int | None = None,
    error: type[LocopowerError] = DataError,
):
    """The pixels of an image as a NumPy array, converted to PIL ``mode`` (``"L"``: grey,
    shape ``(h, w)``; ``"RGB"``: shape ``(h, w, 3)``), uint8.

    The header's size is checked against ``max_pixels`` before any pixel is decoded; PIL's own
    decompression-bomb limit and every decoding error become ``error``.
    """
    import numpy as np
    from PIL import Image, UnidentifiedImageError

    max_bytes = MAX_IMAGE_BYTES if max_bytes is None else max_bytes
    max_pixels = MAX_IMAGE_PIXELS if max_pixels is None else max_pixels
    p = check_input_file(path, what, fix=fix, max_bytes=max_bytes, error=error)
    limit, Image.MAX_IMAGE_PIXELS = Image.MAX_IMAGE_PIXELS, None  # our cap, checked below
    try:
        with Image.open(p) as img:  # reads the header only
            Image.MAX_IMAGE_PIXELS = limit
            w, h = img.size
            if w <= 0 or h <= 0 or w * h > max_pixels:
                raise _fail(
                    error,
                    what,
                    p,
                    f"declares {w} x {h} px ({w * h:,} pixels), more than the {max_pixels:,} an "
                    "image may have here",
                    "scale it down (a coarser metres_per_pixel) or crop it",
                )
            return np.asarray(img.convert(mode), dtype=np.uint8)
    except LocopowerError:
        raise
    except UnidentifiedImageError:
        raise _fail(error, what, p, "is not an image PIL can read", fix) from None
    except (Image.DecompressionBombError, Image.DecompressionBombWarning) as exc:
        raise _fail(error, what, p, f"is too large to decode ({_one_line(exc)})", fix) from None
    except (OSError, ValueError, SyntaxError, EOFError, MemoryError) as exc:
        raise _fail(error, what, p, f"cannot be decoded ({_one_line(exc)[:160]})", fix) from None
    finally:
        Image.MAX_IMAGE_PIXELS = limit
