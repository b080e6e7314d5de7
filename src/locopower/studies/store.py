"""Append-only CSV store of sweep rows: written row by row as points finish, read back to resume.

Each row is one line (error messages are flattened to one line), written with one ``write`` and
flushed, so a sweep killed at any moment leaves at most one partial last line; :class:`ResultStore`
drops it on open. Rows are keyed by ``(point_id, settings_hash)``; a later row for the same key
replaces an earlier one. If a new row brings columns the file lacks, the file is rewritten with
the union of columns (atomically, through a temporary file).

Only the process that runs the sweep writes the file (workers return rows to it). A store opened
with ``exclusive=True`` holds an advisory lock (``flock`` on a hidden ``.<name>.lock`` file beside
it, released when the store closes or the process dies), so a second sweep on the same file stops
with a clear error instead of interleaving rows (POSIX only; no lock on Windows).

The lock file records the owner's process id and host. ``flock`` belongs to the open file, which
forked children inherit: if a sweep is killed (``kill -9``) while worker processes it forked are
still alive, they would keep the lock although nobody writes the file any more. So when the lock
is held, the recorded owner is checked: if it ran on this host and is no longer running, the lock
is stale; a new lock file replaces it atomically (``os.replace``) and a message on stderr says
so. (The workers themselves are made to die with their parent, see
:mod:`locopower.studies.executors`; this covers what escapes that, e.g. a Dask-less fork.)
"""

from __future__ import annotations

import csv
import io
import math
import os
import socket
import sys
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

from locopower.errors import ConfigError, DataError

#: Columns kept as text when a file is read back (everything else is parsed as bool or number).
TEXT_COLUMNS = frozenset(
    {"point_id", "settings_hash", "status", "function", "locopower_version", "error"}
)
#: Columns read back as integers.
INT_COLUMNS = frozenset({"seed"})

Key = tuple[str, str]


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "True" if value else "False"
    if isinstance(value, float):
        return repr(value)  # shortest text that reads back to the same float
    if hasattr(value, "item"):  # numpy scalar
        return _cell(value.item())
    return " | ".join(str(value).splitlines())


def _parse(column: str, text: str) -> Any:
    if text == "":
        return None
    if column in TEXT_COLUMNS:
        return text
    if column in INT_COLUMNS:
        return int(text)
    if text in ("True", "False"):
        return text == "True"
    try:
        return float(text)
    except ValueError:
        return text


def _key(row: Mapping[str, Any]) -> Key:
    return (str(row["point_id"]), str(row["settings_hash"]))


class ResultStore:
    """Rows of one results file (or of memory only, with ``path=None``).

    Parameters
    ----------
    path
        CSV file to read and append to; created (with its folder) on the first row.
    exclusive
        Lock the file against other writers until :meth:`close`.

    Raises
    ------
    ConfigError
        With ``exclusive``, if another process holds the lock.
    """

    def __init__(self, path: str | Path | None = None, *, exclusive: bool = False) -> None:
        self.path = None if path is None else Path(path)
        self.columns: list[str] = []
        self._rows: dict[Key, dict[str, Any]] = {}
        self._file: io.TextIOWrapper | None = None
        self._lock: io.TextIOWrapper | None = None
        if self.path is not None and exclusive:
            self._acquire_lock()
        if self.path is not None and self.path.exists():
            try:
                self._load()
            except BaseException:
                self.close()  # a refused file must not leave the lock held (or its file open)
                raise

    def _acquire_lock(self) -> None:
        try:
            import fcntl
        except ImportError:  # pragma: no cover - Windows
            return
        assert self.path is not None
        self.path.parent.mkdir(parents=True, exist_ok=True)
        lock_path = self.path.with_name(f".{self.path.name}.lock")
        for _ in range(5):  # retried only if another process replaced the file meanwhile
            lock = lock_path.open("a+")
            try:
                fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                owner = _lock_owner(lock)
                lock.close()
                if owner is None or _owner_alive(*owner):
                    who = "" if owner is None else f" (process {owner[0]} on {owner[1]})"
                    raise ConfigError(
                        f"{self.path} is being written by another sweep{who}, which holds the "
                        "lock; wait for it to finish or use another output folder (--out)."
                    ) from None
                lock = _replace_stale_lock(lock_path, owner, fcntl)
                if lock is None:
                    continue
            if not _same_file(lock, lock_path):
                lock.close()  # replaced by a take-over between open and flock: try again
                continue
            lock.seek(0)
            lock.truncate()
            lock.write(f"{os.getpid()} {socket.gethostname()}\n")
            lock.flush()
            self._lock = lock
            return
        raise ConfigError(  # pragma: no cover - needs five take-over races in a row
            f"could not lock {self.path}: other sweeps keep replacing its lock file; run one "
            "sweep per output folder (--out)."
        )

    # -- reading -----------------------------------------------------------------------------
    def _load(self) -> None:
        assert self.path is not None
        from locopower.fileio import MAX_TABLE_BYTES, read_text

        text = read_text(
            self.path, "sweep results table", max_bytes=MAX_TABLE_BYTES,
            fix="choose another output folder (--out) or delete the file",
        )  # fmt: skip
        if text and not text.endswith("\n"):
            # A sweep was killed while writing its last row: drop the partial line for good.
            text = text[: text.rfind("\n") + 1]
            self.path.write_text(text, encoding="utf-8")
        reader = csv.reader(io.StringIO(text))
        header = next(reader, None)
        if header is None:
            return
        missing = {"point_id", "settings_hash", "status"} - set(header)
        if missing:
            raise DataError(
                f"{self.path} is not a locopower sweep file (no {sorted(missing)} columns); "
                "choose another output folder or delete the file."
            )
        self.columns = header
        for lineno, cells in enumerate(reader, start=2):
            if len(cells) != len(header):
                raise DataError(
                    f"{self.path}, line {lineno}: {len(cells)} fields, expected {len(header)}; "
                    "the file was edited or corrupted: repair or delete that line."
                )
            try:
                row = {c: _parse(c, t) for c, t in zip(header, cells, strict=True)}
            except ValueError as exc:
                raise DataError(
                    f"{self.path}, line {lineno}: {exc}; the file was edited or corrupted: "
                    "repair or delete that line."
                ) from None
            self._rows[_key(row)] = row

    def get(self, point_id: str, settings_hash: str) -> dict[str, Any] | None:
        """The stored row for a point under given settings, or ``None``."""
        return self._rows.get((point_id, settings_hash))

    def rows(self) -> list[dict[str, Any]]:
        """All rows, in file order (the latest row of each key)."""
        return list(self._rows.values())

    def __len__(self) -> int:
        return len(self._rows)

    # -- writing -----------------------------------------------------------------------------
    def append(self, row: Mapping[str, Any]) -> None:
        """Store ``row`` (it must have ``point_id``, ``settings_hash``, ``status``) and write it."""
        row = dict(row)
        key = _key(row)
        replaced = key in self._rows
        self._rows.pop(key, None)
        self._rows[key] = row
        if self.path is None:
            self.columns += [c for c in row if c not in self.columns]
            return
        if replaced or not set(row) <= set(self.columns):
            self.columns += [c for c in row if c not in self.columns]
            self._rewrite()
            return
        self._write_line(row)

    def discard(self, predicate: Callable[[Mapping[str, Any]], bool]) -> int:
        """Remove the rows for which ``predicate(row)`` is true (rewriting the file); return how
        many were removed."""
        drop = [k for k, r in self._rows.items() if predicate(r)]
        for k in drop:
            del self._rows[k]
        if drop and self.path is not None:
            self._rewrite()
        return len(drop)

    def _line(self, row: Mapping[str, Any]) -> str:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow([_cell(row.get(c)) for c in self.columns])
        return buf.getvalue()

    def _write_line(self, row: Mapping[str, Any]) -> None:
        if self._file is None:
            assert self.path is not None
            self.path.parent.mkdir(parents=True, exist_ok=True)
            new = not self.path.exists() or self.path.stat().st_size == 0
            self._file = self.path.open("a", encoding="utf-8", newline="")
            if new:
                self._file.write(self._line({c: c for c in self.columns}))
        self._file.write(self._line(row))
        self._file.flush()

    def _rewrite(self) -> None:
        assert self.path is not None
        self._close_file()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(self.path.name + ".tmp")
        with tmp.open("w", encoding="utf-8", newline="") as f:
            f.write(self._line({c: c for c in self.columns}))
            for row in self._rows.values():
                f.write(self._line(row))
        os.replace(tmp, self.path)

    def extend(self, rows: Iterable[Mapping[str, Any]]) -> None:
        """Append several rows."""
        for row in rows:
            self.append(row)

    def close(self) -> None:
        """Close the file handle and release the lock (the store stays readable and writable,
        unlocked; the next write reopens the file)."""
        self._close_file()
        if self._lock is not None:
            self._lock.close()  # releases the flock
            self._lock = None

    def _close_file(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def is_finite_number(value: Any) -> bool:
    """True for a real, finite number (not a bool, not None, not NaN/inf)."""
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _lock_owner(lock: io.TextIOWrapper) -> tuple[int, str] | None:
    """(pid, host) recorded in a lock file, or ``None`` if it records none (an old version)."""
    try:
        lock.seek(0)
        pid_text, host = lock.read(200).split()[:2]
        return int(pid_text), host
    except (OSError, ValueError):
        return None


def _owner_alive(pid: int, host: str) -> bool:
    """Whether the process that took a lock may still be running (always true for another
    host: its processes cannot be checked from here)."""
    if host != socket.gethostname():
        return True
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # exists, owned by another user
    return not _is_zombie(pid)


def _is_zombie(pid: int) -> bool:
    """True if ``pid`` has exited but not been reaped (Linux ``/proc``; False elsewhere)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat[stat.rfind(")") + 2 :].startswith("Z")


def _same_file(f: io.TextIOWrapper, path: Path) -> bool:
    try:
        a, b = os.fstat(f.fileno()), os.stat(path)
    except OSError:
        return False
    return (a.st_dev, a.st_ino) == (b.st_dev, b.st_ino)


def _replace_stale_lock(
    lock_path: Path, owner: tuple[int, str], fcntl: Any
) -> io.TextIOWrapper | None:
    """Take over a lock whose owner is gone: lock a fresh file and move it over the old one.

    Returns the new, locked file, or ``None`` if another process got there first.
    """
    tmp = lock_path.with_name(f"{lock_path.name}.{os.getpid()}.tmp")
    new = tmp.open("w+")
    try:
        fcntl.flock(new, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:  # pragma: no cover - a fresh private file cannot be locked by others
        new.close()
        tmp.unlink(missing_ok=True)
        return None
    os.replace(tmp, lock_path)
    data = lock_path.with_name(lock_path.name[1:-5])
    print(
        f"locopower: the lock on {data} belonged to process {owner[0]}, which is "
        "no longer running (killed?); taking it over. Processes it left behind may still hold "
        "the old lock but do not write the file.",
        file=sys.stderr,
    )
    return new
