"""Output folders: created on demand, with a clear error when that is impossible."""

from __future__ import annotations

from pathlib import Path

from locopower.errors import ConfigError


def ensure_out_dir(path: str | Path, *, option: str = "--out / --plots") -> Path:
    """Create and return an output folder.

    Parameters
    ----------
    path
        Folder to create (parents included); an existing folder is fine.
    option
        The CLI option(s) the folder comes from, named in the error message.

    Raises
    ------
    ConfigError
        When the folder cannot be created (a file of that name exists, no permission, ...).
    """
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(
            f"cannot create output folder {str(p)!r} ({exc.strerror or exc}); "
            f"pass a writable folder path ({option})."
        ) from None
    return p
