"""numba's disk cache of the compiled kernels, keyed by *all* the sources each is built from.

numba stamps a cached function with a hash of the one file that defines it, so an edit of a
helper in another file (``kernel_parts.py`` inlined into ``kernel.search``), or an upgrade that
changes only that file, kept a stale kernel running. Here every ``@njit(cache=True)`` function
of this folder gets the stamp of the kernel its file belongs to: the SHA-256 of the contents of
that kernel's sources (:data:`KERNELS`: the planner's :data:`KERNEL_SOURCES`, the label
search's :data:`LABEL_KERNEL_SOURCES`; this file is in both). A file both kernels use
(:data:`SHARED_SOURCES`: the helpers of :mod:`.kernel_parts` and :mod:`.kernel_edges`) is
stamped by the shared files alone, since its functions are compiled from them alone; the
kernels' own files by all their sources, helpers included. Any change to any source of a
kernel makes numba's index of that kernel stale, so it is recompiled and the cache rewritten;
an unchanged copy of the tree elsewhere reuses the cache (the stamp is content, not path or
time). ``tests/planning/core/test_kernel_cache.py`` checks that each kernel's list holds every
module its files import.

Mechanism: numba picks a cache locator from ``numba.core.caching.CacheImpl._locator_classes``
(``_CacheImpl`` in older numba; in order; the first whose ``from_function`` accepts the file
wins). :func:`install` puts three locators in front, for the same three places numba uses
(``NUMBA_CACHE_DIR``, the source folder's ``__pycache__``, the user-wide cache), each accepting
only the kernels' files and overriding ``get_source_stamp``. That list is numba's internal API
(checked with numba 0.68); if it is missing, :func:`install` raises ``ImportError`` and the
planner falls back to the Python backend saying why, rather than risk a stale kernel.

A damaged cache file (truncated, random bytes: a full disk, a copy cut short) made numba's
``IndexDataCacheFile`` raise ``UnpicklingError`` from inside the first plan, a traceback.
:func:`install` also makes an unreadable index or data file a cache miss (one warning naming
the file): numba then compiles the kernel again and overwrites the file. This applies to
every numba-cached function of the process (the simulation's too), never to a readable file.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

__all__ = [
    "KERNELS",
    "KERNEL_SOURCES",
    "LABEL_KERNEL_SOURCES",
    "SHARED_SOURCES",
    "install",
    "sources_digest",
    "stamps",
]

HERE = Path(__file__).resolve().parent
#: The files both kernels are compiled from (relative to this folder).
SHARED_SOURCES: tuple[str, ...] = (
    "cache.py",
    "kernel_edges.py",
    "kernel_parts.py",
    "kernel_types.py",
)
#: The files the planner's kernel is compiled from (the ahead-of-time build's key, :mod:`.aot`).
KERNEL_SOURCES: tuple[str, ...] = (*SHARED_SOURCES, "kernel.py", "kernel_store.py")
#: The files the label search's kernel is compiled from.
LABEL_KERNEL_SOURCES: tuple[str, ...] = (
    *SHARED_SOURCES,
    "label_bounds.py",
    "label_kernel.py",
    "label_store.py",
    "label_successors.py",
)
#: Kernel name -> its sources.
KERNELS: dict[str, tuple[str, ...]] = {
    "planner": KERNEL_SOURCES,
    "labels": LABEL_KERNEL_SOURCES,
}

_installed = False


def sources_digest(folder: Path = HERE, sources: tuple[str, ...] = KERNEL_SOURCES) -> str:
    """SHA-256 (hex) of the names and contents of ``sources`` (default
    :data:`KERNEL_SOURCES`) in ``folder``."""
    h = hashlib.sha256()
    for name in sources:
        h.update(name.encode() + b"\0")
        h.update((folder / name).read_bytes())
        h.update(b"\0")
    return h.hexdigest()


def stamps(folder: Path = HERE) -> dict[str, tuple[str, str]]:
    """File name -> the stamp of its cached functions: ``(kernel, digest of its sources)``;
    a shared file's kernel is ``"shared"`` (see the module docstring)."""
    out = {name: ("shared", sources_digest(folder, SHARED_SOURCES)) for name in SHARED_SOURCES}
    for kernel, sources in KERNELS.items():
        digest = sources_digest(folder, sources)
        for name in sources:
            out.setdefault(name, (kernel, digest))
    return out


def install() -> None:
    """Register the locators (idempotent); call before the first ``@njit(cache=True)`` of
    every kernel file."""
    global _installed
    if _installed:
        return
    from numba.core import caching

    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)
    classes = getattr(impl, "_locator_classes", None)
    bases = tuple(
        getattr(caching, name, None) or getattr(caching, "_" + name, None)
        for name in ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator")
    )
    if not isinstance(classes, list) or None in bases:
        raise ImportError(
            "numba.core.caching.CacheImpl._locator_classes or its locators are missing (numba "
            "changed); the kernel cache cannot be keyed by all its sources"
        )
    by_file = {HERE / name: stamp for name, stamp in stamps().items()}

    def kernel_locator(base):
        class KernelSourcesLocator(base):
            @classmethod
            def from_function(cls, py_func, py_file):
                stamp = by_file.get(Path(py_file).resolve())
                if stamp is None:
                    return None
                self = super().from_function(py_func, py_file)
                if self is not None:
                    self._locopower_stamp = stamp
                return self

            def get_source_stamp(self):
                return self._locopower_stamp

        KernelSourcesLocator.__name__ = KernelSourcesLocator.__qualname__ = (
            f"KernelSources{base.__name__}"
        )
        return KernelSourcesLocator

    classes[:0] = [kernel_locator(b) for b in bases]
    _guard_cache_files(caching)
    _installed = True


def _guard_cache_files(caching) -> None:
    """Make an unreadable numba cache file a cache miss (see the module docstring)."""
    cls = getattr(caching, "IndexDataCacheFile", None)
    if cls is None or getattr(cls, "_locopower_guarded", False):
        return
    import logging
    import pickle

    load_index, load_data = cls._load_index, cls._load_data
    damaged = (pickle.UnpicklingError, EOFError, ValueError, TypeError, AttributeError,
               ImportError, IndexError, KeyError, MemoryError)  # fmt: skip

    def warn(path, exc) -> None:
        logging.getLogger(__name__).warning(
            "locopower: numba cache file %s is damaged (%s: %s); compiling again (it is "
            "overwritten).",
            path,
            type(exc).__name__,
            exc,
        )

    def _load_index(self):
        try:
            return load_index(self)
        except damaged as exc:
            warn(self._index_path, exc)
            return {}  # a miss: compiled and saved again

    def _load_data(self, name):
        try:
            return load_data(self, name)
        except damaged as exc:
            warn(self._data_path(name), exc)
            raise OSError(f"damaged numba cache file {name}") from exc  # load(): a miss

    cls._load_index, cls._load_data = _load_index, _load_data
    cls._locopower_guarded = True
