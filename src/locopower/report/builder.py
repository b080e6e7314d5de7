"""Run the report sections (with caching and a progress display) and write ``index.html``."""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import inspect
import json
import platform
import shlex
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, replace
from datetime import UTC, datetime
from pathlib import Path
from types import ModuleType

from locopower import __version__
from locopower.report.html import render_index
from locopower.report.model import ReportSettings, SectionResult
from locopower.report.writer import SectionWriter

#: Section modules in report order. Each defines KEY, TITLE, ``params(settings) -> dict`` (what
#: its output depends on), ``run(writer, settings) -> None`` and optionally ``DEPENDS`` (keys of
#: earlier sections whose CSV outputs it reads; their cache keys enter its own) and ``CODE``
#: (the packages it runs: their source and data files enter its cache key, so a change in the
#: simulation or the planner reruns the sections that use it) and ``BESIDE`` (True: it runs no
#: simulation and is single-threaded, so it may run in a side process beside the simulation
#: studies, which use the worker pool; see :func:`side_sections`).
SECTION_MODULES: tuple[str, ...] = (
    "locopower.report.sections.xrl_models",
    "locopower.report.sections.xrl_physics",
    "locopower.report.sections.xrl_planning",
    "locopower.report.sections.plan_execution",
    "locopower.report.sections.skating_trace",
    "locopower.report.sections.skating_map",
    "locopower.report.sections.skating_sweeps",
    "locopower.report.sections.calibration",
    "locopower.report.sections.crawl",
    "locopower.report.sections.modes",
    "locopower.report.sections.chart",
    "locopower.report.sections.scorecard",
)


def section_index() -> list[tuple[str, str]]:
    """``(key, title)`` of every report section, in report order (keys for ``--section``)."""
    return [(mod.KEY, mod.TITLE) for mod in (importlib.import_module(m) for m in SECTION_MODULES)]


def _provenance(command: str) -> dict[str, str]:
    versions = {"locopower": __version__, "python": platform.python_version()}
    for mod in ("numpy", "scipy", "pandas", "matplotlib", "mujoco", "dask"):
        try:
            versions[mod] = importlib.import_module(mod).__version__
        except Exception:  # pragma: no cover - optional at report time
            versions[mod] = "not installed"
    return {
        "command": command,
        "generated": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "machine": f"{platform.machine()}, {platform.system()} {platform.release()}",
        **{f"version {k}": v for k, v in versions.items()},
    }


_CODE_SUFFIXES = (".py", ".xml", ".yaml", ".csv", ".json", ".parquet")


def code_hash(packages: Sequence[str]) -> str:
    """SHA-256 over the source and data files of ``packages`` (sorted, path and content)."""
    h = hashlib.sha256()
    for name in sorted(packages):
        spec = importlib.util.find_spec(name)
        roots = list(spec.submodule_search_locations or []) if spec else []
        for root in roots:
            for f in sorted(Path(root).rglob("*")):
                if f.suffix in _CODE_SUFFIXES and "__pycache__" not in f.parts:
                    h.update(f.relative_to(root).as_posix().encode())
                    h.update(f.read_bytes())
    return h.hexdigest()


def _cache_key(module: ModuleType, settings: ReportSettings, upstream: dict[str, str]) -> str:
    payload = {
        "code": code_hash(getattr(module, "CODE", ())),
        "params": module.params(settings),
        "depends": {k: upstream[k] for k in getattr(module, "DEPENDS", ())},
        "sim_params": None if settings.sim_params is None else settings.sim_params.to_dict(),
        "robot": None if settings.robot is None else settings.robot.hash,
        "version": __version__,
        "source": hashlib.sha256(inspect.getsource(module).encode()).hexdigest(),
    }
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()


def run_section(
    module: ModuleType,
    root: Path,
    settings: ReportSettings,
    *,
    use_cache: bool = True,
    upstream: dict[str, str] | None = None,
) -> tuple[SectionResult, str]:
    """Run one section, or reuse its cached result when nothing it depends on changed.

    Returns the result and its cache key. ``upstream`` maps earlier section keys to their cache
    keys (needed for sections with ``DEPENDS``).
    """
    upstream = upstream or {}
    missing = [k for k in getattr(module, "DEPENDS", ()) if k not in upstream]
    if missing:
        from locopower.errors import ConfigError

        raise ConfigError(
            f"report section {module.KEY!r} needs section(s) {', '.join(missing)} first; "
            "include them (or drop --section)."
        )
    cache_file = root / ".cache" / f"{module.KEY}.json"
    key = _cache_key(module, settings, upstream)
    if use_cache and cache_file.is_file():
        cached = json.loads(cache_file.read_text())
        if cached.get("key") == key:
            result = SectionResult.from_dict(cached["result"])
            if result.all_exist(root):
                result.cached = True
                return result, key
    writer = SectionWriter(root, module.KEY, module.TITLE)
    module.run(writer, settings)
    result = writer.finish(module.params(settings), settings.mode)
    result.recreates = getattr(module, "RECREATES", "")
    cache_file.parent.mkdir(parents=True, exist_ok=True)
    cache_file.write_text(json.dumps({"key": key, "result": result.to_dict()}, default=str))
    return result, key


def _existing_sections(root: Path, settings: ReportSettings) -> dict[str, SectionResult]:
    """Sections of an earlier build in ``root`` (from report.json) whose files all still exist
    and that were built in the same mode; empty when there is none or it cannot be read."""
    try:
        meta = json.loads((root / "report.json").read_text())
        old_mode = json.loads(meta["provenance"]["settings"]).get("mode")
        found = [SectionResult.from_dict(d) for d in meta["sections"]]
    except (OSError, ValueError, KeyError, TypeError):
        return {}
    if old_mode != settings.mode:
        return {}
    return {r.key: r for r in found if r.all_exist(root)}


def _cached_keys(root: Path, section_keys: Sequence[str]) -> dict[str, str]:
    """Cache keys of sections already built in ``root`` (those with a readable cache file)."""
    out = {}
    for k in section_keys:
        try:
            out[k] = json.loads((root / ".cache" / f"{k}.json").read_text())["key"]
        except (OSError, ValueError, KeyError, TypeError):
            continue
    return out


def _section_bar(total: int, show: bool):
    """A tqdm bar over the sections (done of total, elapsed, estimate) on stderr, or ``None``."""
    if not show:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="report", unit="section", file=sys.stderr, leave=True)


def _scorecard_rows(root: Path, results: Sequence[SectionResult]) -> list[dict]:
    """The scorecard's rows (id, published, computed, deviation, tolerance, verdict, ...) for
    report.json; empty when the scorecard section is not part of this report."""
    if not any(r.key == "scorecard" for r in results):
        return []
    try:
        return json.loads((root / "scorecard" / "scorecard.json").read_text())
    except (OSError, ValueError):
        return []


def side_sections(modules: Sequence[ModuleType], settings: ReportSettings) -> list[ModuleType]:
    """The sections of ``modules`` that run in a side process beside the others: those that say
    so (``BESIDE = True``: single-threaded, no simulation) and read no other section (no
    ``DEPENDS``). None when ``settings.workers`` is 1, on a single core, or when they would be
    all the sections (nothing to run beside)."""
    import os

    if settings.workers == 1 or (settings.workers is None and (os.cpu_count() or 1) < 2):
        return []
    side = [m for m in modules if getattr(m, "BESIDE", False) and not getattr(m, "DEPENDS", ())]
    return side if len(side) < len(modules) else []


def _echo_err(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def _run_side_lane(
    names: Sequence[str],
    root: Path,
    settings: ReportSettings,
    use_cache: bool,
    numbers: dict[str, int],
    total: int,
    log: bool,
) -> list[tuple[dict, str]]:
    """Run the sections ``names`` (module names) in order, in this (side) process; returns
    each one's result (as a dict) and cache key. ``log``: one status line per section on
    stderr, as the main process writes them."""
    out = []
    for name in names:
        module = importlib.import_module(name)
        i = numbers[module.KEY]
        if log:
            _echo_err(f"[{i}/{total}] {module.TITLE} ...")
        t0 = time.perf_counter()
        res, key = run_section(module, root, settings, use_cache=use_cache)
        if log:
            how = "cached" if res.cached else f"{time.perf_counter() - t0:.1f} s"
            _echo_err(f"[{i}/{total}] {module.TITLE}: done ({how}, beside the simulations)")
        out.append((res.to_dict(), key))
    return out


def _start_side_lane(side, root, settings, use_cache, numbers, total, progress):
    """Submit the side sections to a one-process pool; ``(pool, future)`` or ``None``."""
    if not side:
        return None
    from locopower.studies.executors import process_pool

    pool = process_pool(1)
    names = [m.__name__ for m in side]
    # the side process shows no bars of its own (the main process's bar counts its sections)
    side_settings = replace(settings, progress=False)
    future = pool.submit(
        _run_side_lane, names, root, side_settings, use_cache, numbers, total, progress is not None
    )
    return pool, future


def build_report(
    out_dir: str | Path,
    settings: ReportSettings | None = None,
    *,
    sections: Sequence[str] | None = None,
    use_cache: bool = True,
    command: str | None = None,
    progress: Callable[[str], None] | None = None,
) -> Path:
    """Build the report into ``out_dir``; returns the path of ``index.html``.

    Parameters
    ----------
    out_dir
        Output folder (created).
    settings
        Mode, seed and workers; defaults to :class:`ReportSettings()`.
    sections
        Section keys to include (default: all, in report order).
    use_cache
        Reuse sections whose inputs and code did not change.
    command
        The command line shown in the report (default: this process's argv).
    progress
        Called with a status line before each section and after it finishes (the plain-text
        log for a non-terminal); ``settings.progress`` shows a progress bar over the sections
        instead (and the sections' own bars).
    """
    from locopower.outdir import ensure_out_dir

    settings = settings or ReportSettings()
    all_modules = [importlib.import_module(m) for m in SECTION_MODULES]
    modules = all_modules
    if sections is not None:
        unknown = sorted(set(sections) - {m.KEY for m in all_modules})
        if unknown:
            from locopower.errors import ConfigError

            raise ConfigError(
                f"unknown report section(s) {', '.join(unknown)}; choose from "
                f"{', '.join(m.KEY for m in all_modules)}."
            )
        modules = [m for m in all_modules if m.KEY in sections]
    root = ensure_out_dir(out_dir, option="--out")
    command = command or " ".join(shlex.quote(a) for a in ["locopower", *sys.argv[1:]])
    # A partial rebuild (sections given) keeps the sections already in the folder: their
    # results come from report.json, and a section that reads an earlier one's CSVs takes that
    # section's cache key from its cache file.
    kept = _existing_sections(root, settings) if sections is not None else {}
    keys: dict[str, str] = {}
    if sections is not None:
        keys.update(_cached_keys(root, [m.KEY for m in all_modules if m not in modules]))
    numbers = {m.KEY: i for i, m in enumerate(modules, 1)}
    # Sections that run no simulation and read no other section (the XRL models and plans) are
    # single-threaded: they run in one side process while this one runs the simulation studies
    # on the worker pool, and are joined before the first section that needs them.
    side = side_sections(modules, settings)
    lane = _start_side_lane(side, root, settings, use_cache, numbers, len(modules), progress)
    bar = _section_bar(len(modules), settings.progress)
    fresh: dict[str, SectionResult] = {}

    def join_side() -> None:
        nonlocal lane
        if lane is None:
            return
        pool, future = lane
        lane = None
        try:
            for d, key in future.result():
                res = SectionResult.from_dict(d)
                fresh[res.key], keys[res.key] = res, key
                if bar is not None:
                    bar.update(1)
        finally:
            pool.shutdown(wait=True, cancel_futures=True)

    try:
        for module in modules:
            if module in side:
                continue
            if any(k in {m.KEY for m in side} for k in getattr(module, "DEPENDS", ())):
                join_side()
            i = numbers[module.KEY]
            if progress:
                progress(f"[{i}/{len(modules)}] {module.TITLE} ...")
            if bar is not None:
                bar.set_description(f"report: {module.KEY}")
            t0 = time.perf_counter()
            fresh[module.KEY], keys[module.KEY] = run_section(
                module, root, settings, use_cache=use_cache, upstream=keys
            )
            if bar is not None:
                bar.update(1)
            if progress:
                res = fresh[module.KEY]
                how = "cached" if res.cached else f"{time.perf_counter() - t0:.1f} s"
                progress(f"[{i}/{len(modules)}] {module.TITLE}: done ({how})")
        join_side()
    finally:
        if lane is not None:  # an error in this process: drop the side lane's queued sections
            # (the running one finishes on its own; the side process dies with this one)
            lane[0].shutdown(wait=False, cancel_futures=True)
    results = [fresh[m.KEY] for m in modules]
    if bar is not None:
        bar.set_description("report")
        bar.close()
    if kept:
        results = [
            fresh.get(m.KEY) or kept[m.KEY] for m in all_modules if m.KEY in fresh or m.KEY in kept
        ]
    provenance = _provenance(command)
    provenance["settings"] = json.dumps(asdict(settings))
    index = root / "index.html"
    try:
        index.write_text(
            render_index(root, results, command=command, provenance=provenance, mode=settings.mode)
        )
        meta = {"provenance": provenance, "sections": [r.to_dict() for r in results]}
        meta["scorecard"] = _scorecard_rows(root, results)
        (root / "report.json").write_text(json.dumps(meta, indent=2, default=str))
    except OSError as exc:
        from locopower.errors import ConfigError

        raise ConfigError(
            f"cannot write the report into {str(root)!r} ({exc.strerror or exc}); pass a "
            "writable folder (--out)."
        ) from None
    return index
