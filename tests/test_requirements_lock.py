"""requirements.lock (what the README's first command installs) holds exactly what locopower
runs: the closure of its dependencies' requirements, read from the installed packages' own
metadata; the test tools live in the ``test`` extra, fully pinned."""

from __future__ import annotations

import tomllib
from importlib import metadata
from pathlib import Path

from packaging.markers import default_environment
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]


def _pins(lines) -> dict[str, str]:
    out = {}
    for line in lines:
        line = line.split("#")[0].strip()
        if line:
            name, version = line.split("==")
            out[canonicalize_name(name)] = version
    return out


def _closure(roots) -> set[str]:
    """Every package the ``roots`` need, following each installed package's Requires-Dist
    (markers evaluated for this interpreter, extras not taken)."""
    env = {**default_environment(), "extra": ""}
    seen, todo = set(), [Requirement(r) for r in roots]
    while todo:
        req = todo.pop()
        if req.marker is not None and not req.marker.evaluate(env):
            continue
        name = canonicalize_name(req.name)
        if name in seen:
            continue
        seen.add(name)
        todo += [Requirement(r) for r in metadata.requires(name) or ()]
    return seen


def test_the_lock_is_the_runtime_closure_and_the_test_extra_is_pinned():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    lock = _pins((ROOT / "requirements.lock").read_text().splitlines())
    runtime = _closure(project["dependencies"])
    assert set(lock) == runtime, (
        f"missing from the lock: {sorted(runtime - set(lock))}; "
        f"not needed at run time: {sorted(set(lock) - runtime)}"
    )
    for name, version in lock.items():  # the lock pins what is installed
        assert metadata.version(name) == version, name
    test = _pins(project["optional-dependencies"]["test"])
    test_closure = _closure(project["optional-dependencies"]["test"]) - runtime
    assert set(test) == test_closure, sorted(test_closure ^ set(test))
    for name, version in test.items():
        assert metadata.version(name) == version, name
