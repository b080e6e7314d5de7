"""Entry point of the ``locopower`` command.

Commands are registered by name in :data:`COMMANDS` and imported only when used, so
``locopower --help`` stays fast and the core library never imports CLI code. Each command module
exposes a ``click.Command`` named ``command``.
"""

from __future__ import annotations

import gc
import importlib
import sys

import click

from locopower.errors import LocopowerError

#: command name -> (module path, one-line help shown by ``locopower --help``)
COMMANDS: dict[str, tuple[str, str]] = {
    "power": ("locopower.cli.power", "Evaluate an XRL power model at speeds and turn radii."),
    "fit": ("locopower.cli.fit", "Fit kinematic, torque and power models from robot logs."),
    "synth-logs": ("locopower.cli.synth_logs", "Write synthetic XRL logs (labelled synthetic)."),
    "plan": ("locopower.cli.plan", "Plan a minimum-energy/distance/time path with SBMPO."),
    "check-plan": ("locopower.cli.check_plan", "Compare a logged run with its plan's predictions."),
    "scenarios": ("locopower.cli.scenarios", "List the built-in planning scenarios."),
    "build-kernel": ("locopower.cli.build_kernel", "Build the planner kernel ahead of time."),
    "simulate": ("locopower.cli.simulate", "Simulate the Roller-Walker in MuJoCo (one run)."),
    "robot": ("locopower.cli.robot", "Show a robot file resolved, and the MJCF it builds."),
    "sweep": ("locopower.cli.sweep", "Sweep gait parameters and map specific resistance."),
    "calibrate": ("locopower.cli.calibrate", "Fit simulation parameters to measured runs."),
    "optimize": ("locopower.cli.optimize", "Find gait parameters minimising specific resistance."),
    "mode-table": ("locopower.cli.mode_table", "Cost of transport per mode and surface (MuJoCo)."),
    "measure": ("locopower.cli.measure", "Specific resistance from a logged battery/velocity run."),
    "chart": ("locopower.cli.chart", "Draw the Gabrielli-von Karman specific-resistance chart."),
    "reproduce": ("locopower.cli.reproduce", "Regenerate every study into one HTML report."),
}


#: ``LOCOPOWER_KERNEL``'s values (:data:`locopower.planning.backends.compiled.backend.
#: KERNEL_MODES`, not imported here: ``locopower --help`` stays fast; a test keeps them equal).
KERNEL_MODES = ("auto", "aot", "jit")


class LazyGroup(click.Group):
    """A click group that imports a command's module only when that command runs."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return list(COMMANDS)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        if cmd_name not in COMMANDS:
            return None
        module_name, short_help = COMMANDS[cmd_name]
        # No cyclic garbage collection while the command's modules are imported: they create
        # no garbage cycles, and each collection would rescan every object imported so far.
        gc_was_enabled = gc.isenabled()
        gc.disable()
        try:
            cmd = importlib.import_module(module_name).command
        finally:
            if gc_was_enabled:
                gc.enable()
        cmd.short_help = cmd.short_help or short_help
        return cmd

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        rows = [(name, COMMANDS[name][1]) for name in self.list_commands(ctx)]
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="locopower", prog_name="locopower")
def cli() -> None:
    """locopower: energetics of legged and leg-wheel robots.

    Fit power models from logs, simulate leg-wheel locomotion in MuJoCo and measure its specific
    resistance, optimise gaits, and plan energy-optimal paths (SBMPO). SI units throughout. Every
    command that prints results accepts --json (one JSON object or list on stdout, nothing else).
    Run `locopower COMMAND --help` for a command's inputs, outputs and units.
    """


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; user errors print one clear line on stderr and exit with status 2."""
    try:
        return _run(argv)
    finally:
        # Everything alive now lives until exit: move it out of the collector's reach, so that
        # the interpreter's final collection skips the ~100k objects of the imported modules
        # (0.1-0.2 s of a short command). atexit handlers and stream flushing still run.
        gc.freeze()


def _run(argv: list[str] | None) -> int:
    try:
        _check_environment()
        rv = cli.main(args=argv, prog_name="locopower", standalone_mode=False)
    except click.exceptions.Abort:
        click.echo("Aborted.", err=True)
        return 130
    except click.UsageError as exc:  # one line, like every other user error
        path = exc.ctx.command_path if exc.ctx is not None else "locopower"
        message = " ".join(exc.format_message().split())
        click.echo(f"Error: {message} (see '{path} --help')", err=True)
        return exc.exit_code
    except click.ClickException as exc:
        exc.show()
        return exc.exit_code
    except LocopowerError as exc:
        click.echo(f"Error: {exc}", err=True)
        return 2
    except click.exceptions.Exit as exc:
        return exc.exit_code
    # Without standalone mode click returns a command's ``click.exceptions.Exit(code)`` as
    # the code (e.g. ``build-kernel --check`` when not built): keep it as the exit status.
    return rv if isinstance(rv, int) and not isinstance(rv, bool) else 0


def _check_environment() -> None:
    """Refuse environment settings the commands would otherwise ignore or misread, before any
    work (``LOCOPOWER_KERNEL``: one of its modes)."""
    import os

    from locopower.errors import ConfigError

    value = os.environ.get("LOCOPOWER_KERNEL")
    modes = KERNEL_MODES
    if value is not None and value.strip().lower() not in ("", *modes):
        raise ConfigError(
            f"LOCOPOWER_KERNEL={value!r} is not one of {', '.join(modes)} (which planner "
            "kernel runs: auto = the ahead-of-time one when built, else the JIT); unset it or "
            "pick one."
        )


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
