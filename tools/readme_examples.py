"""Run the README's examples as tests, and regenerate the outputs they show.

Every fenced ``console`` block of README.md is a sequence of ``$ command`` lines, each followed
by the output it prints (stdout; stderr too when the output shown starts with ``Error:``).
Every fenced ``python`` block is a script. All blocks run in order in one fresh folder, so an
example may use the files an earlier one wrote. The comparison and its masks are documented in
CONTRIBUTING.md ("README examples"):

- a line holding only ``...`` matches any number of lines (none included);
- ``...`` inside a line matches any text on that line;
- a number followed by ``~`` matches a number within 10 % of it (relative to the number
  written: ``1.036~``), ``~P%`` sets the tolerance (``0.1637~50%``);
- runs of spaces match any run of spaces (column alignment may change).

A comment line ``<!-- readme-test: slow (reason) -->`` just above a block marks it as too slow
for the fast test suite (it runs with ``pytest -m slow`` and with ``--slow`` here);
``<!-- readme-test: skip (reason) -->`` marks a block that cannot run here (it needs a cluster):
it is never run and keeps its text.

Usage::

    python tools/readme_examples.py            # check the fast blocks, print differences
    python tools/readme_examples.py --slow     # ... and the slow ones
    python tools/readme_examples.py --update [--slow]   # rewrite the outputs in README.md

``--update`` keeps every shown line that still matches (so its masks survive) and replaces the
others with what the command printed now; review the diff (``git diff README.md``) and re-add a
mask (``...`` or ``~``) where a new line holds a timing.
"""

from __future__ import annotations

import argparse
import difflib
import os
import re
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
_MARKER = re.compile(r"^<!--\s*readme-test:\s*(slow|skip)\b\s*(.*?)\s*-->\s*$")
_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_TOKEN = re.compile(rf"(?P<dots>\.\.\.)|(?P<num>{_NUM})~(?:(?P<tol>\d+(?:\.\d+)?)%)?|(?P<ws>\s+)")
DEFAULT_TOLERANCE = 0.10
#: Seconds one command may run (fast blocks, slow blocks).
TIMEOUT_S = {"fast": 600, "slow": 3600}


@dataclass
class Command:
    """One ``$ command`` of a console block with the output the README shows."""

    text: str
    expected: list[str]
    line: int  # README line number of the ``$`` line (1-based)


@dataclass
class Block:
    """A fenced block: its language, README line span, marker and content."""

    lang: str
    start: int  # index of the opening fence line (0-based)
    end: int  # index of the closing fence line
    kind: str = "fast"  # fast, slow or skip
    reason: str = ""
    commands: list[Command] = field(default_factory=list)
    code: str = ""

    @property
    def label(self) -> str:
        first = self.commands[0].text if self.commands else self.code.splitlines()[0]
        return f"README.md:{self.start + 1} {first[:60]}"


def parse(text: str) -> list[Block]:
    """The console and python blocks of a README text, in order."""
    lines = text.splitlines()
    blocks: list[Block] = []
    i = 0
    while i < len(lines):
        fence = lines[i].strip()
        if fence in ("```console", "```python"):
            j = i + 1
            while j < len(lines) and lines[j].strip() != "```":
                j += 1
            block = Block(lang=fence[3:], start=i, end=j)
            k = i - 1
            while k >= 0 and not lines[k].strip():
                k -= 1
            m = _MARKER.match(lines[k].strip()) if k >= 0 else None
            if m:
                block.kind, block.reason = m.group(1), m.group(2).strip("() ")
            body = lines[i + 1 : j]
            if block.lang == "python":
                block.code = "\n".join(body) + "\n"
            else:
                block.commands = _commands(body, i + 2)
            blocks.append(block)
            i = j
        i += 1
    return blocks


def _commands(body: list[str], first_line: int) -> list[Command]:
    out: list[Command] = []
    n = 0
    while n < len(body):
        line = body[n]
        if line.startswith("$ "):
            text, start = line[2:], n
            while text.endswith("\\") and n + 1 < len(body):
                n += 1
                text = text[:-1] + " " + body[n].strip()
            out.append(Command(text=text, expected=[], line=first_line + start))
        elif out:
            out[-1].expected.append(line)
        n += 1
    return out


# --- matching ------------------------------------------------------------------------------------
def _line_pattern(line: str, tolerances: list[tuple[float, float]]) -> str:
    parts = ["[ \\t]*"]
    pos = 0
    for m in _TOKEN.finditer(line):
        parts.append(re.escape(line[pos : m.start()]))
        if m.group("dots"):
            parts.append("[^\\n]*?")
        elif m.group("num"):
            tol = float(m.group("tol")) / 100 if m.group("tol") else DEFAULT_TOLERANCE
            tolerances.append((float(m.group("num")), tol))
            parts.append(f"({_NUM})")
        else:
            parts.append("[ \\t]+")
        pos = m.end()
    parts.append(re.escape(line[pos:]))
    parts.append("[ \\t]*\\n")
    return "".join(parts)


def matches(expected: list[str], actual: str) -> bool:
    """Whether ``actual`` output matches the ``expected`` lines (with the masks above)."""
    tolerances: list[tuple[float, float]] = []
    pattern = "".join(
        "(?:[^\\n]*\\n)*?" if ln.strip() == "..." else _line_pattern(ln.strip(), tolerances)
        for ln in expected
    )
    text = "".join(ln.rstrip() + "\n" for ln in actual.splitlines())
    m = re.fullmatch(pattern, text)
    if m is None:
        return False
    for (want, tol), got in zip(tolerances, m.groups(), strict=True):
        if abs(float(got) - want) > tol * abs(want):  # relative to the README's value
            return False
    return True


# --- running -------------------------------------------------------------------------------------
def environment() -> dict[str, str]:
    """The environment of the examples: this interpreter's scripts first on PATH (so
    ``locopower`` and ``python`` are the project's), a non-interactive Matplotlib backend."""
    env = dict(os.environ)
    bindir = str(Path(sys.executable).parent)
    env["PATH"] = bindir + os.pathsep + env.get("PATH", "")
    env["MPLBACKEND"] = "Agg"
    env.pop("COLUMNS", None)
    return env


@dataclass
class Outcome:
    command: Command
    returncode: int
    stdout: str
    stderr: str

    @property
    def shown(self) -> str:
        """The part of the output the README compares: stdout, or stderr for an error."""
        if self.command.expected and self.command.expected[0].startswith("Error:"):
            return self.stderr
        return self.stdout

    @property
    def ok(self) -> bool:
        wants_error = bool(self.command.expected) and self.command.expected[0].startswith("Error:")
        if self.returncode != (2 if wants_error else 0):
            return False
        return matches(self.command.expected, self.shown)

    def explain(self) -> str:
        head = f"README.md:{self.command.line}: $ {self.command.text}\nexit {self.returncode}"
        diff = "\n".join(
            difflib.unified_diff(
                self.command.expected,
                self.shown.splitlines(),
                "README",
                "printed",
                lineterm="",
            )
        )
        err = f"\nstderr:\n{self.stderr[-3000:]}" if self.returncode else ""
        return f"{head}\n{diff}{err}"


def run_command(cmd: Command, cwd: Path, kind: str = "fast") -> Outcome:
    proc = subprocess.run(
        ["bash", "-c", cmd.text],
        cwd=cwd,
        env=environment(),
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S[kind],
        stdin=subprocess.DEVNULL,
    )
    return Outcome(cmd, proc.returncode, proc.stdout, proc.stderr)


def run_python(block: Block, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", block.code],
        cwd=cwd,
        env=environment(),
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S[block.kind if block.kind != "skip" else "fast"],
        stdin=subprocess.DEVNULL,
    )


def runnable(block: Block, slow: bool) -> bool:
    return block.kind == "fast" or (block.kind == "slow" and slow)


# --- updating ------------------------------------------------------------------------------------
def updated_output(expected: list[str], actual: str) -> list[str]:
    """New lines for a command's output: each printed line, or the README line (with its masks)
    that matches it when one does, in order."""
    printed = [ln.rstrip() for ln in actual.splitlines()]
    if matches(expected, actual):
        return expected
    old = [ln for ln in expected if ln.strip() != "..."]
    out: list[str] = []
    j = 0
    for line in printed:
        for k in range(j, min(j + 4, len(old))):
            if matches([old[k]], line + "\n"):
                out.append(old[k])
                j = k + 1
                break
        else:
            out.append(line)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--slow", action="store_true", help="also run the blocks marked slow")
    ap.add_argument("--update", action="store_true", help="rewrite the outputs in README.md")
    ap.add_argument("--keep", metavar="DIR", help="run in DIR (kept) instead of a temp folder")
    args = ap.parse_args(argv)
    text = README.read_text(encoding="utf-8")
    lines = text.splitlines()
    blocks = parse(text)
    failures = 0
    replacements: dict[int, list[str]] = {}  # README line index of a $ line -> new output
    with tempfile.TemporaryDirectory(prefix="readme-examples-") as tmp:
        cwd = Path(args.keep) if args.keep else Path(tmp)
        cwd.mkdir(parents=True, exist_ok=True)
        for block in blocks:
            if not runnable(block, args.slow):
                print(f"-- {block.label}: not run ({block.kind}: {block.reason})")
                continue
            if block.lang == "python":
                proc = run_python(block, cwd)
                status = "ok" if proc.returncode == 0 else f"FAILED (exit {proc.returncode})"
                print(f"-- {block.label}: python block {status}")
                if proc.returncode:
                    failures += 1
                    print(proc.stderr[-3000:])
                continue
            for cmd in block.commands:
                res = run_command(cmd, cwd, block.kind)
                print(f"-- README.md:{cmd.line}: $ {cmd.text}: {'ok' if res.ok else 'DIFFERS'}")
                if not res.ok:
                    failures += 1
                    print(res.explain())
                    if args.update and res.returncode in (0, 2):
                        replacements[cmd.line - 1] = updated_output(cmd.expected, res.shown)
    if args.update and replacements:
        out: list[str] = []
        i = 0
        while i < len(lines):
            out.append(lines[i])
            if i in replacements:
                new_output = replacements[i]
                while lines[i].endswith("\\") and i + 1 < len(lines):  # continuation lines
                    i += 1
                    out.append(lines[i])
                i += 1
                while i < len(lines) and not lines[i].startswith("$ ") and lines[i] != "```":
                    i += 1  # the old output
                out.extend(new_output)
                continue
            i += 1
        README.write_text("\n".join(out) + "\n", encoding="utf-8")
        print(f"updated {len(replacements)} command output(s) in {README}; review git diff")
    return 1 if failures and not args.update else 0


if __name__ == "__main__":
    sys.exit(main())
