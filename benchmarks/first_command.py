"""Wall and CPU time of the README's first command in fresh clones of two or more commits.

Usage::

    python benchmarks/first_command.py 3f57cad HEAD             # one run each, alternated
    python benchmarks/first_command.py 3f57cad HEAD --rounds 2  # base, new, base, new
    python benchmarks/first_command.py HEAD --fast              # `reproduce --fast` instead

For each commit (in turn, ``--rounds`` times, so that every commit sees the same load) it
clones this repository into a temporary folder, checks the commit out and runs the README's
first command there, as that commit's README writes it, timing its two halves: the install
(everything before ``&& .venv/bin/locopower``, e.g. ``python3.11 -m venv .venv &&
.venv/bin/pip install -q --no-compile -r requirements.lock -e .``) and the main job
(``.venv/bin/locopower reproduce --out report``; its log gives each section's seconds).

``LOCOPOWER_KERNEL_CACHE`` points into the clone (empty: a first installation compiles the
planner kernel, as a fresh clone on a new machine does). CPU time is the user + system time of
each half and of the processes it waited for (worker pools included; a detached background
build is not). The load average is printed before and after each run: on a shared machine
compare commits only within one invocation. Prints a table and, with ``--json``, one JSON
document. The clones are deleted unless ``--keep``.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

MAIN_JOB = " && .venv/bin/locopower "


def first_command(readme: Path) -> tuple[str, str]:
    """The README's first command split into (install, main job): the first line of its first
    ``bash`` block, cut before ``&& .venv/bin/locopower``."""
    lines = readme.read_text(encoding="utf-8").splitlines()
    start = lines.index("```bash") + 1
    cmd = next(line for line in lines[start:] if line.strip())
    if MAIN_JOB not in cmd:
        sys.exit(f"{readme}: its first command {cmd!r} does not run .venv/bin/locopower")
    install, job = cmd.split(MAIN_JOB, 1)
    return install, ".venv/bin/locopower " + job


SECTION_LINE = re.compile(r"^\[\d+/\d+\] (?P<title>.+): done \((?P<s>[\d.]+) s")


def _timed(cmd: str, cwd: Path, env: dict[str, str], log: Path) -> tuple[float, float]:
    """Run ``cmd`` in a shell; (wall, CPU of the waited-for children) [s]."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    with log.open("w") as f:
        subprocess.run(cmd, shell=True, cwd=cwd, env=env, stdout=f, stderr=subprocess.STDOUT,
                       check=True)  # fmt: skip
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def run_once(repo: Path, commit: str, work: Path, fast: bool) -> dict:
    """One fresh clone of ``commit`` and the README's first command in it."""
    clone = work / f"clone-{commit}-{time.monotonic_ns()}"
    subprocess.run(["git", "clone", "-q", str(repo), str(clone)], check=True)
    subprocess.run(["git", "checkout", "-q", commit], cwd=clone, check=True)
    env = {**os.environ, "LOCOPOWER_KERNEL_CACHE": str(clone / ".kcache")}
    load0 = os.getloadavg()[0]
    install, cmd = first_command(clone / "README.md")
    iw, ic = _timed(install, clone, env, clone / "install.log")
    rw, rc = _timed(cmd + (" --fast" if fast else ""), clone, env, clone / "reproduce.log")
    sections = {}
    for line in (clone / "reproduce.log").read_text().splitlines():
        m = SECTION_LINE.match(line)
        if m:
            sections[m["title"]] = float(m["s"])
    return {
        "commit": commit,
        "install": install,
        "clone": str(clone),
        "load_before": load0,
        "load_after": os.getloadavg()[0],
        "install_wall_s": iw,
        "install_cpu_s": ic,
        "reproduce_wall_s": rw,
        "reproduce_cpu_s": rc,
        "total_wall_s": iw + rw,
        "sections_s": sections,
    }


def _git(*args: str) -> str:
    here = Path(__file__).resolve().parent
    out = subprocess.run(["git", *args], capture_output=True, text=True, check=True, cwd=here)
    return out.stdout.strip()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("commits", nargs="+", help="commits to compare (any git revision)")
    ap.add_argument("--rounds", type=int, default=1, help="runs per commit, alternated")
    ap.add_argument("--fast", action="store_true", help="time `reproduce --fast`")
    ap.add_argument("--keep", action="store_true", help="keep the clones")
    ap.add_argument("--json", action="store_true", help="print one JSON document only")
    args = ap.parse_args()
    repo = Path(__file__).resolve().parent / _git("rev-parse", "--git-common-dir")  # or absolute
    commits = [_git("rev-parse", "--short", c) for c in args.commits]
    work = Path(tempfile.mkdtemp(prefix="locopower-first-command-"))
    runs = []
    try:
        for _ in range(args.rounds):
            for c in commits:
                runs.append(run_once(repo, c, work, args.fast))
                if not args.json:
                    r = runs[-1]
                    print(f"{c}: install {r['install_wall_s']:.1f} s, reproduce "
                          f"{r['reproduce_wall_s']:.1f} s, total {r['total_wall_s']:.1f} s "
                          f"(load {r['load_before']:.1f} -> {r['load_after']:.1f})",
                          file=sys.stderr, flush=True)  # fmt: skip
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    if args.json:
        print(json.dumps({"cpu_cores": os.cpu_count(), "runs": runs}, indent=1))
        return
    print(f"{'commit':10s} {'load':>9s} {'install s':>10s} {'(cpu)':>7s} {'reproduce s':>12s} "
          f"{'(cpu)':>7s} {'total s':>8s}")  # fmt: skip
    for r in runs:
        print(f"{r['commit']:10s} {r['load_before']:4.1f}-{r['load_after']:<4.1f} "
              f"{r['install_wall_s']:10.1f} {r['install_cpu_s']:7.1f} "
              f"{r['reproduce_wall_s']:12.1f} {r['reproduce_cpu_s']:7.1f} "
              f"{r['total_wall_s']:8.1f}")  # fmt: skip
    titles = list(dict.fromkeys(t for r in runs for t in r["sections_s"]))
    print("\nsection seconds (as the reproduce log reports them):")
    for t in titles:
        cells = " ".join(f"{r['sections_s'].get(t, float('nan')):7.1f}" for r in runs)
        print(f"  {t[:60]:60s} {cells}")


if __name__ == "__main__":
    main()
