"""Run every hostile case of ``files_numbers_cases.py`` in this process and count the verdicts.

    python tests/hostile/tally_files_numbers.py [--timeout-s 20] [--only SUBSTRING] [--verbose]

Verdicts: ``traceback`` (an exception escaped the CLI), ``silently accepted`` (exit 0 where an
error was due), ``nonsense`` (a plausibility case answered with numbers and no warning),
``poor error`` (exit 2 but not one ``Error:`` line naming the value), ``clean error`` (as
expected), ``correct`` (a valid input accepted), ``wrongly refused`` (a valid input refused),
``ran`` (still running after the timeout: accepted and simulating).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import signal
import sys
import tempfile
import traceback
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import files_numbers_cases as hostile


class _Timeout(BaseException):
    pass


def _alarm(signum, frame):
    raise _Timeout


def _has(line: str, needle: str) -> bool:
    """Whether ``line`` holds ``needle`` (alternatives separated by ``|``)."""
    return any(n in line for n in needle.split("|"))


def run_case(case: hostile.Case, d: Path, timeout_s: float) -> tuple[str, str]:
    from locopower.cli.main import main

    out, err = io.StringIO(), io.StringIO()
    signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, timeout_s)
    code: object
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(case.argv(d))
    except _Timeout:
        return "ran", "timeout"
    except SystemExit as exc:
        code = exc.code
    except MemoryError:
        return "crash (memory)", "MemoryError under the tally's 10 GB address-space limit"
    except BaseException:  # the point is to see what escapes
        return "traceback", traceback.format_exc().strip().splitlines()[-1]
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
    e = err.getvalue()
    lines = [ln for ln in e.splitlines() if ln.strip()]
    if "Traceback (most recent call last)" in e:
        return "traceback", lines[-1] if lines else ""
    if case.expect == "ok":
        return ("correct", "") if code == 0 else ("wrongly refused", e.strip()[-300:])
    if code == 0:
        warned = [ln for ln in lines if ln.lower().startswith("warning")]
        if case.expect == "warn":
            ok = any(all(_has(ln, n) for n in case.needles) for ln in warned)
            return ("correct", warned[0]) if ok else ("nonsense", "; ".join(warned)[:300])
        if case.needles and ("stride" in case.needles or "leg" in case.needles):
            return "nonsense", "exit 0"
        return "silently accepted", "exit 0"
    one = len(lines) == 1 and lines[0].startswith("Error:")
    if code == 2 and one and all(_has(lines[0], n) for n in case.needles):
        return ("clean error" if case.expect == "error" else "wrongly refused"), lines[0]
    return "poor error", f"exit {code}: " + " | ".join(lines)[:400]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--timeout-s", type=float, default=20.0)
    ap.add_argument("--only", default="")
    ap.add_argument("--start", default="", help="skip the cases before this id")
    ap.add_argument("--verbose", action="store_true")
    args = ap.parse_args()
    import resource

    # a case that reads without end (/dev/zero) must not take the machine's memory with it
    resource.setrlimit(resource.RLIMIT_AS, (10 << 30, 10 << 30))
    try:  # the caps the cases are written for (absent before the fileio module existed)
        import locopower.fileio as fileio

        fileio.MAX_DOCUMENT_BYTES = hostile.SMALL_DOCUMENT_BYTES
        fileio.MAX_TABLE_BYTES = hostile.SMALL_TABLE_BYTES
    except ImportError:
        pass
    tally: Counter[str] = Counter()
    with tempfile.TemporaryDirectory() as tmp:
        d = hostile.make_files(Path(tmp) / "f")
        started = not args.start
        for case in hostile.CASES:
            started = started or case.id == args.start
            if not started or (args.only and args.only not in case.id):
                continue
            verdict, detail = run_case(case, d, args.timeout_s)
            tally[verdict] += 1
            if args.verbose or verdict not in ("clean error", "correct"):
                print(f"{verdict:18s} {case.id}: {detail}", flush=True)
    print(f"\n{sum(tally.values())} cases")
    for k, n in tally.most_common():
        print(f"  {k:18s} {n}")


if __name__ == "__main__":
    main()
