"""The compiled kernel built ahead of time (``numba.pycc``) into a per-user cache.

A process that plans with the JIT kernel imports numba and loads its cached machine code,
about 0.6 s before the first plan; the same kernel built ahead of time is a plain C extension
module that imports in a millisecond, without numba. This module builds and loads that
extension:

- :func:`build` compiles ``kernel.search`` with the signature of :mod:`.kernel_types`
  (:func:`signature`) for this machine's CPU, into :func:`cache_dir` (``$LOCOPOWER_KERNEL_CACHE``,
  else ``$XDG_CACHE_HOME/locopower/kernels``, else ``~/.cache/locopower/kernels``), as a module
  named after :func:`build_key`: the SHA-256 of the kernel's sources (the stamp of the JIT cache,
  :func:`.cache.sources_digest`), the Python ABI, the numba version and the CPU. About 15-20 s on
  2 cores, once; it needs a C compiler (``numba.pycc`` links with it).
- :func:`load` imports the extension of the *current* key only: after any edit or upgrade of a
  kernel source the key changes, the old build is never imported, and the JIT kernel serves
  until the new one is built.
- A build is complete only with its stamp (:func:`verify`): ``<module>.stamp``, the SHA-256 and
  size of the extension, written after the extension is in place. :func:`load` checks the
  stamp before importing (a truncated shared object is mapped past its end by the dynamic
  loader, which kills the process with SIGBUS); an extension without a stamp or with another
  size or hash is never imported: it is rebuilt (in the background, or by ``locopower
  build-kernel``) and replaced, and the JIT kernel plans meanwhile.
- :func:`start_background_build` runs :func:`build` in a detached, low-priority process
  (``python -m locopower.planning.backends.compiled.aot``), one at a time (a lock file), so the
  first plans of a fresh installation run on the JIT kernel while the extension is built; a
  failed build (no C compiler) is recorded next to it and not retried for that key
  (``locopower build-kernel`` retries and prints the error).

Which kernel a plan uses is chosen by :func:`locopower.planning.backends.compiled.backend.kernel`
(``LOCOPOWER_KERNEL``); every result says which one ran (``PlanResult.kernel``).

The ahead-of-time build needs the kernel's clock as a C call (Linux's ``clock_gettime``, see
:func:`.kernel_types.clock_is_monotonic_gettime`); elsewhere only the JIT kernel exists.
``numba.pycc`` is pending deprecation in numba (it warns on import; checked with numba 0.68.1);
if a later numba drops it, :func:`build` fails with that reason and the JIT kernel stays in use.
"""

from __future__ import annotations

import hashlib
import os
import sys
import sysconfig
import time
from pathlib import Path

# (argparse, platform, shutil, subprocess, tempfile, traceback: imported where used, so that a
# plan that loads the built kernel does not pay for them at start-up.)

__all__ = [
    "BuildError",
    "build",
    "build_key",
    "cache_dir",
    "can_build",
    "extension_path",
    "load",
    "signature",
    "start_background_build",
    "verify",
]

#: Environment variable naming the folder of the ahead-of-time builds.
ENV_CACHE = "LOCOPOWER_KERNEL_CACHE"
#: A build lock older than this is taken to be left by a killed build [s].
STALE_LOCK_S = 900.0

_MODULE_PREFIX = "locopower_sbmpo_"
_loaded: dict[str, object] = {}  # extension path -> its ``search``
_loaded_at: dict[tuple, object] = {}  # (key, the cache folder's variables) -> its ``search``
_key: str | None = None  # build_key() of this process


class BuildError(RuntimeError):
    """The ahead-of-time build failed (no C compiler, no ``numba.pycc``, a compile error)."""


def cache_dir() -> Path:
    """The folder of the ahead-of-time builds (not created here)."""
    env = os.environ.get(ENV_CACHE)
    if env:
        return Path(env).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "locopower" / "kernels"


def _numba_tag() -> str:
    """numba's version, from its installed metadata folder (found without importing numba or
    ``importlib.metadata``, ~30 ms)."""
    import importlib.util

    spec = importlib.util.find_spec("numba")
    if spec is None or not spec.submodule_search_locations:
        return "numba-missing"
    site = Path(next(iter(spec.submodule_search_locations))).parent
    found = sorted(p.name for p in site.glob("numba-*.dist-info"))
    return found[0] if found else "numba-unknown"


def _cpu_tag() -> str:
    """What the build's machine code depends on: the CPU model and its feature flags (Linux),
    else the processor name (the extension is built for the host CPU)."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
            wanted = {}
            for line in fh:
                if not line.strip():
                    break  # the first processor's block
                k, _, v = line.partition(":")
                k = k.strip()
                if k in ("vendor_id", "model name", "flags", "Features", "CPU part"):
                    wanted[k] = v.strip()
        if wanted:
            return repr(sorted(wanted.items()))
    except OSError:
        pass
    import platform

    return f"{platform.machine()} {platform.processor()}"


def build_key(*, fresh: bool = False) -> str:
    """The key that names the extension: a change to any kernel source (the JIT cache's stamp),
    to this file, the Python ABI, the numba version or the CPU gives another key (and another
    build). Computed once per process (~1 ms; the sources a process has imported do not change
    under it), again with ``fresh=True`` (a build checks that its sources did not change)."""
    global _key
    if _key is not None and not fresh:
        return _key
    from locopower.planning.backends.compiled.cache import sources_digest

    h = hashlib.sha256()
    h.update(Path(__file__).read_bytes())  # this file: the exported signature, the target
    for part in (
        sources_digest(),
        sys.implementation.cache_tag or "",
        sysconfig.get_config_var("EXT_SUFFIX") or "",
        _numba_tag(),
        _cpu_tag(),
    ):
        h.update(part.encode() + b"\0")
    _key = h.hexdigest()[:32]
    return _key


def _module_name(key: str) -> str:
    return _MODULE_PREFIX + key


def extension_path(key: str | None = None) -> Path:
    """Where the extension of ``key`` (default: the current one) lives."""
    key = key or build_key()
    return cache_dir() / (_module_name(key) + (sysconfig.get_config_var("EXT_SUFFIX") or ".so"))


def _marker(key: str, what: str) -> Path:
    return cache_dir() / f"{_module_name(key)}.{what}"


def can_build() -> tuple[bool, str]:
    """Whether an ahead-of-time build can be tried here, and why not."""
    from locopower.planning.backends.compiled.kernel_types import clock_is_monotonic_gettime

    if not clock_is_monotonic_gettime():
        return False, "the kernel's clock is a Python call on this platform (JIT only)"
    import shutil

    cc = (sysconfig.get_config_var("CC") or "cc").split()[0]
    if shutil.which(cc) is None:
        return False, f"no C compiler ({cc!r} is not on PATH)"
    return True, ""


def load(key: str | None = None):
    """The ahead-of-time ``search`` of the current sources, or ``(None, why not)``."""
    key = key or build_key()
    where = (key, *(os.environ.get(v) for v in (ENV_CACHE, "XDG_CACHE_HOME", "HOME")))
    hit = _loaded_at.get(where)  # (each plan asks: no path built once loaded)
    if hit is not None:
        return hit, ""
    path = extension_path(key)
    if str(path) in _loaded:
        _loaded_at[where] = _loaded[str(path)]
        return _loaded[str(path)], ""
    ok, why = verify(key)
    if not ok:  # absent, partial or damaged: never imported (:func:`build` replaces it)
        return None, why
    import importlib.machinery
    import importlib.util

    name = _module_name(key)
    try:
        loader = importlib.machinery.ExtensionFileLoader(name, str(path))
        spec = importlib.util.spec_from_file_location(name, path, loader=loader)
        module = importlib.util.module_from_spec(spec)
        loader.exec_module(module)
        search = module.search
    except (ImportError, OSError, AttributeError) as exc:
        return None, f"the ahead-of-time kernel {path} could not be loaded ({exc})"
    _loaded[str(path)] = search
    _loaded_at[where] = search
    return search, ""


def _stamp_path(key: str) -> Path:
    return _marker(key, "stamp")


def _file_digest(path: Path) -> tuple[str, int]:
    """SHA-256 (hex) and size [bytes] of ``path`` (about 2 ms for the 1 MB extension)."""
    h = hashlib.sha256()
    size = 0
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
            size += len(block)
    return h.hexdigest(), size


def verify(key: str | None = None) -> tuple[bool, str]:
    """Whether the extension of ``key`` (default: the current one) is a complete build: present,
    with a stamp (written after the build) whose size and SHA-256 match. Returns ``(ok, why
    not)``; never imports the extension."""
    import json

    key = key or build_key()
    path = extension_path(key)
    try:
        if not path.is_file():
            return False, f"no ahead-of-time kernel built for these sources ({path} absent)"
        stamp = _stamp_path(key)
        if not stamp.is_file():
            return False, f"{path} has no build stamp {stamp.name} (an incomplete build)"
        doc = json.loads(stamp.read_text(encoding="utf-8"))
        want_hash, want_size = str(doc["sha256"]), int(doc["size"])
        have_hash, have_size = _file_digest(path)
    except OSError as exc:
        return False, f"the ahead-of-time kernel {path} cannot be read ({exc})"
    except (ValueError, KeyError, TypeError, UnicodeDecodeError):
        return False, f"{path} has an unreadable build stamp (an incomplete build)"
    if have_size != want_size:
        return False, f"{path} is {have_size} bytes, its build stamp says {want_size} (truncated)"
    if have_hash != want_hash:
        return False, f"{path} does not match its build stamp's SHA-256 (damaged)"
    return True, ""


def _discard(key: str) -> None:
    """Remove the extension of ``key`` and its stamp (an unverified build), if possible."""
    for p in (extension_path(key), _stamp_path(key)):
        try:
            p.unlink(missing_ok=True)
        except OSError:
            pass


def _write_stamp(key: str, path: Path) -> None:
    """Write the stamp of the complete build ``path`` (atomically: a temporary file replaced)."""
    import json

    digest, size = _file_digest(path)
    stamp = _stamp_path(key)
    tmp = stamp.with_name(f".{stamp.name}.{os.getpid()}")
    tmp.write_text(json.dumps({"sha256": digest, "size": size}) + "\n", encoding="utf-8")
    os.replace(tmp, stamp)


def signature():
    """numba signature of ``kernel.search`` (from :mod:`.kernel_types`): the start state, the
    five tables, the clock origin, the workspace; the output tuple (the workspace's arrays in
    it as a plain tuple)."""
    from numba import types

    from locopower.planning.backends.compiled import kernel_types as kt

    scalars = {"f8": types.float64, "i8": types.int64, "b1": types.boolean}

    def nb(kind: str):
        base, nd = kt.parse_type(kind)
        return scalars[base] if nd == 0 else types.Array(scalars[base], nd, "C")

    tables = [
        types.NamedTuple([nb(k) for k in kt.FIELD_TYPES[t.__name__].values()], t) for t in kt.TABLES
    ]
    ws = [nb(k) for k in kt.WORKSPACE_TYPES.values()]
    out = types.Tuple(
        [types.Tuple(ws) if k == "Workspace" else nb(k) for k in kt.OUTPUT_TYPES.values()]
    )
    return out(
        types.Array(types.float64, 1, "C"), *tables, types.float64,
        types.NamedTuple(ws, kt.Workspace),
    )  # fmt: skip


def build() -> Path:
    """Build the extension of the current sources now (blocking) and return its path; an
    existing build of the same key is kept. Raises :class:`BuildError` with the reason."""
    ok, why = can_build()
    if not ok:
        raise BuildError(why)
    key = build_key(fresh=True)
    final = extension_path(key)
    if verify(key)[0]:
        return final
    folder = cache_dir()
    import shutil
    import tempfile
    import warnings

    try:
        folder.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=".build-", dir=folder))
    except OSError as exc:
        raise BuildError(
            f"the kernel cache folder {folder} is not a writable folder ({exc}); set "
            f"{ENV_CACHE} to one"
        ) from None
    _discard(key)  # an unverified extension of this key (partial or damaged) is replaced
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # numba.pycc's pending-deprecation warning
            try:
                from numba.pycc import CC
            except ImportError as exc:
                raise BuildError(f"numba.pycc is not available ({exc})") from exc
            from locopower.planning.backends.compiled import kernel

            cc = CC(_module_name(key))
            cc.output_dir = str(tmp)
            cc.target_cpu = "host"  # as the JIT: the same code and speed (the key holds the CPU)
            cc.verbose = False
            cc.export("search", signature())(kernel.search.py_func)
            try:
                cc.compile()
            except Exception as exc:  # compiler or linker failure: say which
                raise BuildError(f"numba.pycc could not build the kernel: {exc}") from exc
        if build_key(fresh=True) != key:  # a source changed while building: it is stale
            raise BuildError("the kernel sources changed during the build; run it again")
        built = sorted(tmp.glob(_module_name(key) + "*"))
        if not built:
            raise BuildError(f"numba.pycc wrote no extension into {tmp}")
        os.replace(built[0], final)  # atomic: a reader never sees a partial file
        _write_stamp(key, final)  # last: the build is complete (see :func:`verify`)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return final


def _take_lock(key: str) -> bool:
    lock = _marker(key, "lock")
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                if time.time() - lock.stat().st_mtime > STALE_LOCK_S:
                    lock.unlink()  # left by a killed build
                    continue
            except FileNotFoundError:
                continue
            return False
        os.write(fd, str(os.getpid()).encode())
        os.close(fd)
        return True
    return False


def start_background_build() -> str:
    """Start building the extension of the current sources in a detached process, unless one
    is running or an earlier one failed for this key; returns what happened (one sentence)."""
    ok, why = can_build()
    if not ok:
        return f"no ahead-of-time build: {why}"
    key = build_key()
    failed = _marker(key, "failed")
    try:
        cache_dir().mkdir(parents=True, exist_ok=True)
        if failed.is_file():
            return (
                f"an earlier ahead-of-time build failed (see {failed}); "
                "`locopower build-kernel` retries"
            )
        if not _take_lock(key):
            return "the ahead-of-time kernel is being built by another process"
        log = open(_marker(key, "log"), "w")
    except OSError as exc:
        return (
            f"no ahead-of-time build: the kernel cache folder {cache_dir()} is not a writable "
            f"folder ({exc}); set {ENV_CACHE} to one"
        )
    import subprocess

    with log:
        subprocess.Popen(
            [sys.executable, "-m", __name__, "--background", "--key", key],
            stdin=subprocess.DEVNULL,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,  # outlives this process (and its Ctrl-C)
            close_fds=True,
        )
    return f"the ahead-of-time kernel is being built in the background into {cache_dir()}"


def main(argv: list[str] | None = None) -> int:
    """``python -m locopower.planning.backends.compiled.aot [--background --key KEY]``."""
    import argparse
    import traceback

    parser = argparse.ArgumentParser(description="Build the SBMPO kernel ahead of time.")
    parser.add_argument("--background", action="store_true", help="low priority; owns the lock")
    parser.add_argument("--key", default="", help="the key whose lock this build owns")
    args = parser.parse_args(argv)
    if args.background:
        try:
            os.nice(10)
        except OSError:  # pragma: no cover
            pass
    key = args.key or build_key()
    t = time.perf_counter()
    try:
        path = build()
    except Exception as exc:
        if args.background:
            _marker(key, "failed").write_text(traceback.format_exc())
        print(f"ahead-of-time kernel build failed: {exc}", file=sys.stderr)
        return 1
    finally:
        if args.background:
            _marker(key, "lock").unlink(missing_ok=True)
    print(f"built {path} in {time.perf_counter() - t:.1f} s")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
