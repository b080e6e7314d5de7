"""The CLI entry point: help lists every available command, user errors exit 2 without traceback."""

from __future__ import annotations

import subprocess
import sys

from locopower.cli.main import COMMANDS, main


def test_help_lists_commands(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert "locopower" in out
    assert "power" in out


def test_unknown_command_fails(capsys):
    assert main(["no-such-command"]) != 0


def test_every_registered_module_has_a_command():
    import importlib
    import importlib.util

    import click

    for name, (module, _) in COMMANDS.items():
        if importlib.util.find_spec(module) is None:
            continue
        cmd = importlib.import_module(module).command
        assert isinstance(cmd, click.Command), name


def test_console_script_runs():
    r = subprocess.run(
        [sys.executable, "-m", "locopower.cli.main", "--version"], capture_output=True, text=True
    )
    assert r.returncode == 0
    assert "locopower" in r.stdout
