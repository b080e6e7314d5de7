"""``locopower build-kernel``: build the planner's compiled kernel ahead of time."""

from __future__ import annotations

import time

import click

from locopower.cli._common import emit_json, json_option


@click.command(
    "build-kernel",
    help="Build the SBMPO planner's compiled kernel ahead of time (numba.pycc, needs a C "
    "compiler; about 20 s of CPU, once per installation and kernel version) into the per-user "
    "cache ($LOCOPOWER_KERNEL_CACHE, else ~/.cache/locopower/kernels). Optional: the first plan "
    "starts this build in the background by itself, and without a C compiler the planner runs "
    "numba's JIT kernel. A plan with the built kernel starts in a fraction of a second; its "
    "--json output says which kernel ran ('kernel': 'aot' or 'jit'). A build counts only with "
    "its stamp (the extension's SHA-256 and size, written after a complete build): a truncated "
    "or damaged extension is reported, never loaded, and rebuilt. --check only reports.",
)
@click.option(
    "--check",
    is_flag=True,
    help="Only say whether it is built and matches its stamp (exit 1 if not).",
)
@json_option
def command(check: bool, as_json: bool) -> None:
    from locopower.errors import ConfigError
    from locopower.planning.backends.compiled import aot

    path = aot.extension_path()
    ok, why = aot.can_build()
    built, unverified = aot.verify()
    doc = {"path": str(path), "key": aot.build_key(), "built": built, "buildable": ok}
    if not ok:
        doc["reason"] = why
    if not built:
        doc["not_built"] = unverified
    if not check and not built:
        if not ok:
            raise ConfigError(f"the kernel cannot be built ahead of time here: {why}.")
        t = time.perf_counter()
        try:
            aot.build()
        except aot.BuildError as exc:
            raise ConfigError(f"the ahead-of-time kernel build failed: {exc}") from None
        doc.update(built=True, build_s=round(time.perf_counter() - t, 1))
        doc.pop("not_built")
    if as_json:
        emit_json(doc)
    elif doc["built"]:
        what = f"built in {doc['build_s']} s" if "build_s" in doc else "already built"
        click.echo(f"planner kernel {what}: {path}")
    else:
        fix = why or "run locopower build-kernel"
        click.echo(f"planner kernel not built: {unverified} ({fix})")
    if check and not doc["built"]:
        raise click.exceptions.Exit(1)
