"""The kernel caches are verified before loading (issue 27).

Before: a truncated ahead-of-time ``.so`` in the cache killed ``plan`` with SIGBUS (the dynamic
loader maps the file past its end), ``build-kernel --check`` called a truncated or random file
built (exit 0) and it was never replaced; a damaged numba cache file was a traceback. Oracles:
the stamp is the SHA-256 and size of the file (recomputed here with hashlib), the verdicts are
the exit status and the kernel the plan reports; the crash cases run in a subprocess, so a
signal would show as a negative return code rather than kill the test run.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import textwrap

import pytest

from locopower.planning.backends.compiled import aot


@pytest.fixture
def cache(monkeypatch, tmp_path):
    """An empty ahead-of-time cache folder of this test."""
    folder = tmp_path / "kernels"
    folder.mkdir()
    monkeypatch.setenv("LOCOPOWER_KERNEL_CACHE", str(folder))
    return folder


def _fake_build(payload: bytes):
    """An 'extension' file of the current key with its stamp (verification never imports)."""
    path = aot.extension_path()
    path.write_bytes(payload)
    aot._write_stamp(aot.build_key(), path)
    return path


def test_the_stamp_is_the_files_sha256_and_size(cache):
    payload = os.urandom(5000)
    path = _fake_build(payload)
    doc = json.loads(path.with_name(path.name.split(".")[0] + ".stamp").read_text())
    assert doc == {"sha256": hashlib.sha256(payload).hexdigest(), "size": 5000}
    assert aot.verify() == (True, "")


@pytest.mark.parametrize(
    ("damage", "needle"),
    [
        ("truncate", "truncated"),
        ("random", "damaged"),
        ("no-stamp", "no build stamp"),
        ("bad-stamp", "unreadable build stamp"),
        ("empty", "truncated"),
    ],
)
def test_a_damaged_build_is_not_verified(cache, damage, needle):
    path = _fake_build(os.urandom(5000))
    stamp = cache / (path.name.split(".")[0] + ".stamp")
    if damage == "truncate":
        path.write_bytes(path.read_bytes()[:3000])
    elif damage == "random":
        path.write_bytes(os.urandom(5000))  # same size, other bytes
    elif damage == "no-stamp":
        stamp.unlink()
    elif damage == "bad-stamp":
        stamp.write_bytes(b"\x00\xff garbage")
    else:
        path.write_bytes(b"")
    ok, why = aot.verify()
    assert not ok and needle in why, why
    search, why_load = aot.load()
    assert search is None and why_load == why  # never imported


@pytest.mark.parametrize("damage", ["truncate", "random"])
def test_build_kernel_check_reports_a_damaged_build_exit_1(cache, run_cli, damage):
    path = _fake_build(os.urandom(5000))
    path.write_bytes(os.urandom(3000 if damage == "truncate" else 5000))
    code, out, err = run_cli("build-kernel", "--check")
    assert code == 1, (out, err)  # before: "already built", exit 0
    assert "not built" in out and ("truncated" in out or "damaged" in out), out
    code, out, _ = run_cli("build-kernel", "--check", "--json")
    doc = json.loads(out)
    assert code == 1 and doc["built"] is False and doc["not_built"]


def test_build_kernel_refuses_a_cache_path_that_is_a_file(monkeypatch, tmp_path, user_error):
    blocker = tmp_path / "afile"
    blocker.write_text("x")
    for where in (blocker, blocker / "sub"):
        monkeypatch.setenv("LOCOPOWER_KERNEL_CACHE", str(where))
        monkeypatch.setattr(aot, "can_build", lambda: (True, ""))
        user_error(["build-kernel"], "not a writable folder", str(where), "LOCOPOWER_KERNEL_CACHE")


@pytest.mark.parametrize("value", ["garbage", "AOTT", "1"])
def test_an_unknown_kernel_mode_is_refused(monkeypatch, user_error, value):
    monkeypatch.setenv("LOCOPOWER_KERNEL", value)
    # before: plan fell back to the Python backend without a word
    user_error(["plan", "A"], f"LOCOPOWER_KERNEL={value!r}", "auto, aot, jit")


def test_the_cli_knows_the_backends_kernel_modes():
    from locopower.cli import main as cli_main
    from locopower.planning.backends.compiled.backend import KERNEL_MODES

    assert cli_main.KERNEL_MODES == KERNEL_MODES


def _plan_in_subprocess(cache_dir, *extra_env) -> tuple[subprocess.CompletedProcess, dict]:
    env = {
        **os.environ,
        "LOCOPOWER_KERNEL_CACHE": str(cache_dir),
        "LOCOPOWER_KERNEL": "auto",
        "LOCOPOWER_KERNEL_BUILD": "0",
        **dict(extra_env),
    }
    proc = subprocess.run(
        [sys.executable, "-m", "locopower.cli.main", "plan", "A", "--json"],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    doc = json.loads(proc.stdout) if proc.returncode == 0 else {}
    return proc, doc


@pytest.mark.xdist_group("aot-kernel")
@pytest.mark.parametrize("damage", ["intact", "truncate", "random", "no-stamp"])
def test_plan_with_a_damaged_cached_kernel_succeeds_on_the_jit(aot_kernel, tmp_path, damage):
    """A copy of the real build, damaged; before, the truncated one was SIGBUS (rc -7)."""
    folder = tmp_path / "kernels"
    folder.mkdir()
    so = folder / aot_kernel.name
    shutil.copy(aot_kernel, so)
    stamp = aot_kernel.with_name(aot_kernel.name.split(".")[0] + ".stamp")
    shutil.copy(stamp, folder / stamp.name)
    size = so.stat().st_size
    if damage == "truncate":
        with open(so, "r+b") as fh:
            fh.truncate(size // 3)
    elif damage == "random":
        so.write_bytes(os.urandom(size))
    elif damage == "no-stamp":
        (folder / stamp.name).unlink()
    proc, doc = _plan_in_subprocess(folder)
    assert proc.returncode == 0, (proc.returncode, proc.stderr[-2000:])
    assert doc["status"] == "found"
    if damage == "intact":  # the control: the verified build is the one loaded
        assert doc["kernel"] == "aot"
        return
    assert doc["kernel"] == "jit"
    assert "ahead-of-time kernel is not used" in doc["backend_note"], doc["backend_note"]
    assert "ahead-of-time kernel is not used" in proc.stderr  # one warning says so


def test_plan_with_a_cache_path_that_is_a_file_falls_back_saying_so(tmp_path):
    blocker = tmp_path / "afile"
    blocker.write_text("x")
    proc, doc = _plan_in_subprocess(blocker, ("LOCOPOWER_KERNEL_BUILD", "1"))
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert doc["status"] == "found" and doc["kernel"] == "jit"
    assert "not a writable folder" in proc.stderr and "Traceback" not in proc.stderr


_NUMBA_MODULE = """
from numba import njit

@njit(cache=True)
def twice(x):
    return 2 * x
"""


@pytest.mark.parametrize("damage", ["truncate", "random"])
def test_a_damaged_numba_cache_file_is_recompiled_not_a_traceback(tmp_path, damage):
    (tmp_path / "tiny_kernel.py").write_text(textwrap.dedent(_NUMBA_MODULE))
    script = (
        "import sys; sys.path.insert(0, sys.argv[1])\n"
        "from locopower.planning.backends.compiled import cache; cache.install()\n"
        "import tiny_kernel; print(tiny_kernel.twice(21))\n"
    )
    run = [sys.executable, "-c", script, str(tmp_path)]
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    first = subprocess.run(run, capture_output=True, text=True, timeout=300, env=env)
    assert first.returncode == 0 and first.stdout.strip() == "42", first.stderr[-2000:]
    files = sorted((tmp_path / "__pycache__").glob("tiny_kernel.twice-*.nb*"))
    assert {f.suffix for f in files} == {".nbi", ".nbc"}
    for f in files:
        data = f.read_bytes()
        f.write_bytes(data[: len(data) // 2] if damage == "truncate" else os.urandom(len(data)))
    again = subprocess.run(run, capture_output=True, text=True, timeout=300, env=env)
    assert again.returncode == 0, again.stderr[-2000:]  # before: UnpicklingError traceback
    assert again.stdout.strip() == "42" and "Traceback" not in again.stderr
    assert "is damaged" in again.stderr and "compiling again" in again.stderr
    third = subprocess.run(run, capture_output=True, text=True, timeout=300, env=env)
    assert third.returncode == 0 and "damaged" not in third.stderr  # the file was rewritten


@pytest.mark.slow
def test_build_kernel_rebuilds_a_truncated_build(aot_kernel, tmp_path, monkeypatch, run_cli):
    folder = tmp_path / "kernels"
    folder.mkdir()
    so = folder / aot_kernel.name
    shutil.copy(aot_kernel, so)
    stamp = aot_kernel.with_name(aot_kernel.name.split(".")[0] + ".stamp")
    shutil.copy(stamp, folder / stamp.name)
    with open(so, "r+b") as fh:
        fh.truncate(1000)
    monkeypatch.setenv("LOCOPOWER_KERNEL_CACHE", str(folder))
    code, out, err = run_cli("build-kernel")
    assert code == 0 and "built in" in out, (out, err)  # rebuilt, not "already built"
    assert aot.verify() == (True, "")
    assert run_cli("build-kernel", "--check")[0] == 0
