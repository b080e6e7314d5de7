"""The CLI entry point: help lists every available command, user errors exit 2 without traceback."""

from __future__ import annotations

import subprocess
import sys

from locopower.cli.main import COMMANDS, main

#: every command the README documents; a registry entry that disappears must fail a test
EXPECTED_COMMANDS = (
    "power",
    "fit",
    "synth-logs",
    "plan",
    "check-plan",
    "scenarios",
    "build-kernel",
    "simulate",
    "robot",
    "sweep",
    "optimize",
    "mode-table",
    "calibrate",
    "measure",
    "chart",
    "reproduce",
)


def test_help_lists_commands(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert "locopower" in out
    listed = {ln.split()[0] for ln in out.split("Commands:")[1].splitlines() if ln.strip()}
    assert listed == set(EXPECTED_COMMANDS)


def test_registry_holds_every_documented_command():
    assert set(COMMANDS) == set(EXPECTED_COMMANDS)


def test_unknown_command_fails(capsys):
    assert main(["no-such-command"]) != 0


def test_every_registered_module_has_a_command():
    import importlib
    import importlib.util

    import click

    for name, (module, _) in COMMANDS.items():
        # a missing module is a failure, never a skip (deleting cli/plan.py must fail here)
        assert importlib.util.find_spec(module) is not None, f"{name}: module {module} missing"
        cmd = importlib.import_module(module).command
        assert isinstance(cmd, click.Command), name


def test_every_command_has_help(capsys):
    for name in EXPECTED_COMMANDS:
        assert main([name, "--help"]) == 0, name
        assert "Usage: locopower " + name in capsys.readouterr().out, name


def test_console_script_runs():
    r = subprocess.run(
        [sys.executable, "-m", "locopower.cli.main", "--version"], capture_output=True, text=True
    )
    assert r.returncode == 0
    assert "locopower" in r.stdout
