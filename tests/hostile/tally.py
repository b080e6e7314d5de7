"""Count the verdicts of the hostile cases (:mod:`hostile_cases`), one subprocess per case.

    python tests/hostile/tally.py [--src SRC] [--timeout S] [--jobs N] [--out FILE] [--ids FILE]

``--src`` runs another tree's ``locopower`` (``PYTHONPATH=SRC``: e.g. the code before the
change, extracted with ``git archive``); a case still running after ``--timeout`` seconds was
accepted and doing work (a refusal is immediate). A clean error counts whatever its wording
(the test, not the tally, checks the reason). Prints the count per verdict and, with ``--out``,
one line per case (verdict, id, exit status and last stderr line).
"""

from __future__ import annotations

import argparse
import collections
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from tests.hostile import hostile_cases as hc


def run_case(case: hc.Case, src: str | None, timeout: float) -> tuple[str, hc.Case]:
    env = {**os.environ, "LOCOPOWER_KERNEL_BUILD": "0", **case.env}
    env.setdefault("LOCOPOWER_KERNEL", "jit")
    if src:
        env["PYTHONPATH"] = src
    cmd = [sys.executable, "-m", "locopower.cli.main", *case.argv]
    try:
        p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
        code, out, err = p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired:
        code, out, err = None, "", ""
    lines = [ln for ln in err.splitlines() if ln.strip()]
    what = f"rc={code} {lines[-1][:160] if lines else ''}"
    return hc.classify(case, code, out, err, strict=False), case, what


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--src", default=None)
    ap.add_argument("--timeout", type=float, default=20.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=None)
    ap.add_argument("--ids", default=None, help="only the case ids listed in this file")
    args = ap.parse_args()
    root = Path(tempfile.mkdtemp(prefix="hostile-"))
    files = {**hc.make_files(root / "files"), **hc.make_bags(root / "bags")}
    cases = hc.cases(files)
    if args.ids:
        wanted = set(Path(args.ids).read_text().splitlines())
        cases = [c for c in cases if c.id in wanted]
    with ThreadPoolExecutor(args.jobs) as pool:
        results = list(pool.map(lambda c: run_case(c, args.src, args.timeout), cases))
    counts = collections.Counter(v for v, _, _ in results)
    print(f"{len(cases)} cases")
    for v in hc.VERDICTS:
        if counts[v]:
            print(f"{v:20s} {counts[v]}")
    if args.out:
        Path(args.out).write_text("".join(f"{v}\t{c.id}\t{w}\n" for v, c, w in results))


if __name__ == "__main__":
    main()
