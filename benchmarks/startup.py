"""Whole-process start-up time of ``locopower plan A --json`` (or any CLI command line).

Usage::

    python benchmarks/startup.py                      # plan A --json, 11 runs
    python benchmarks/startup.py --runs 21 -- plan B --json
    python benchmarks/startup.py --python-floor       # also `python -c pass` and `import numpy`

Each run starts a fresh interpreter (``python -m locopower.cli.main ARGS``, the same code the
``locopower`` script runs) and times it from ``fork`` to exit with ``time.perf_counter``: the
figure a user waits for, interpreter start and teardown included. One warm-up run first (it
may compile the kernel or write ``.pyc`` files), then the median, best and worst of ``--runs``.
The environment is inherited (``PYTHONDONTWRITEBYTECODE=1`` makes every run recompile every
source; the script says whether it is set). The ``backend`` line says which kernel the planner
used (``backend`` and ``backend_note`` of the JSON summary), read from one extra run.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time


def _time(cmd: list[str]) -> tuple[float, float]:
    """Wall time and CPU time (user + system, of the child) [s] of one run."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def measure(cmd: list[str], runs: int) -> dict:
    """Median, best and worst wall time [s] of ``runs`` fresh processes after one warm-up, and
    the median CPU time (less sensitive than wall time to other load on a shared machine)."""
    _time(cmd)
    runs_ = [_time(cmd) for _ in range(runs)]
    times = [w for w, _ in runs_]
    return {
        "median_s": statistics.median(times),
        "best_s": min(times),
        "worst_s": max(times),
        "cpu_s": statistics.median(c for _, c in runs_),
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=11, help="timed runs (median, best, worst)")
    parser.add_argument(
        "--python-floor", action="store_true", help="also time `python -c pass`, `import numpy`"
    )
    parser.add_argument("args", nargs="*", help="CLI arguments (default: plan A --json)")
    args = parser.parse_args(argv)
    cli_args = args.args or ["plan", "A", "--json"]
    cmd = [sys.executable, "-m", "locopower.cli.main", *cli_args]
    rows = []
    if args.python_floor:
        rows.append(("python -c pass", measure([sys.executable, "-c", "pass"], args.runs)))
        rows.append(("import numpy", measure([sys.executable, "-c", "import numpy"], args.runs)))
    rows.append((f"locopower {' '.join(cli_args)}", measure(cmd, args.runs)))
    out = subprocess.run(cmd, capture_output=True, text=True)
    backend = "?"
    try:
        doc = json.loads(out.stdout)
        backend = f"{doc.get('backend', '?')} {doc.get('backend_note', '')}".strip()
    except json.JSONDecodeError:
        pass
    print(f"PYTHONDONTWRITEBYTECODE={os.environ.get('PYTHONDONTWRITEBYTECODE', '')!r}, "
          f"{os.cpu_count()} CPUs, {args.runs} runs after one warm-up")  # fmt: skip
    print(f"{'command':32s} {'median s':>9s} {'best s':>7s} {'worst s':>8s} {'cpu s':>6s}")
    for name, r in rows:
        print(
            f"{name:32s} {r['median_s']:9.3f} {r['best_s']:7.3f} {r['worst_s']:8.3f} "
            f"{r['cpu_s']:6.3f}"
        )
    print(f"backend: {backend}")


if __name__ == "__main__":
    main()
