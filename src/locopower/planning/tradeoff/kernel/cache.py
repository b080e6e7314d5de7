"""numba's disk cache of the label kernel, keyed by *all* the sources it is built from.

numba stamps a cached function with a hash of its own defining file only, so an edit of a
helper in :mod:`.heap`, :mod:`.cells` or :mod:`.bounds` (called from :mod:`.search`) would keep
a stale kernel running. As for the planner's kernel
(:mod:`locopower.planning.backends.compiled.cache`, whose locators this reuses), every
``@njit(cache=True)`` function of this folder gets one stamp: the SHA-256 of the contents of
:data:`LABEL_KERNEL_SOURCES` (this file included). Every module of this folder calls
:func:`install` before its first ``@njit(cache=True)``.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["LABEL_KERNEL_SOURCES", "install", "sources_digest"]

HERE = Path(__file__).resolve().parent
#: The files the label kernel is compiled from (relative to this folder).
LABEL_KERNEL_SOURCES: tuple[str, ...] = (
    "__init__.py",
    "bounds.py",
    "cache.py",
    "cells.py",
    "heap.py",
    "search.py",
    "store.py",
    "successors.py",
)

_installed = False


def sources_digest() -> str:
    """SHA-256 (hex) of the names and contents of :data:`LABEL_KERNEL_SOURCES`."""
    from locopower.planning.backends.compiled import cache

    return cache.sources_digest(HERE, LABEL_KERNEL_SOURCES)


def install() -> None:
    """Register this folder's cache locators (idempotent)."""
    global _installed
    if _installed:
        return
    from locopower.planning.backends.compiled import cache

    cache.install_for(HERE, LABEL_KERNEL_SOURCES, "locopower-label-kernel-sources")
    _installed = True
