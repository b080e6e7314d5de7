"""The spec's study presets parse, fit the simulation's ranges and match the spec's values."""

from __future__ import annotations

import math

import pytest

from locopower.errors import ConfigError
from locopower.sim.api import SKATING_BOUNDS
from locopower.studies.grid import ParameterGrid, check_bounds
from locopower.studies.presets import STUDIES, UNITS, point_function, study_preset


def test_map_preset_is_the_spec_study_2():
    g = ParameterGrid.from_specs(STUDIES["map"].specs)
    assert g.shape == (6, 15, 1, 1) and g.varying == ("d0_m", "theta0_rad")
    assert g.axes["d0_m"][0] == 0.03 and g.axes["d0_m"][-1] == 0.08
    assert g.axes["theta0_rad"][0] == 0.05 and g.axes["theta0_rad"][-1] == 0.4
    assert g.axes["omega_radps"] == (math.pi,) and g.axes["phi_rad"] == (math.pi / 2,)


@pytest.mark.parametrize(
    ("name", "swept", "fixed"),
    [
        ("omega", "omega_radps", {"d0_m": 0.05, "theta0_rad": 0.15}),
        ("d0", "d0_m", {"theta0_rad": 0.15, "omega_radps": 3.14}),
        ("theta0", "theta0_rad", {"d0_m": 0.08, "omega_radps": 3.14}),
    ],
)
def test_one_parameter_presets_follow_the_spec(name, swept, fixed):
    p = study_preset(name)
    g = ParameterGrid.from_specs(p.specs)
    assert g.varying == (swept,)
    for k, v in fixed.items():
        assert g.axes[k] == (v,)
    check_bounds(g, SKATING_BOUNDS, units=UNITS)


def test_unknown_preset_and_gait():
    with pytest.raises(ConfigError, match="choose one of"):
        study_preset("nope")
    with pytest.raises(ConfigError, match="--gait"):
        point_function("hopping")


@pytest.mark.parametrize(
    ("section", "study", "sweep_name"),
    [
        ("skating_map", "map", None),
        ("skating_sweeps", "omega", "omega"),
        ("skating_sweeps", "d0", "d0"),
        ("skating_sweeps", "theta0", "theta0"),
        ("crawl", "crawl", None),
    ],
)
def test_report_runs_the_sweep_presets(section, study, sweep_name):
    """One definition per study: the report's default mode runs exactly `sweep --study NAME`,
    and its full mode the same ranges with every swept axis of n values refined to 2n - 1."""
    import importlib

    from locopower.report.model import ReportSettings

    mod = importlib.import_module(f"locopower.report.sections.{section}")
    preset = ParameterGrid.from_specs(study_preset(study).specs).axes
    for mode, refine in (("default", 1), ("full", 2)):
        params = mod.params(ReportSettings(mode=mode))
        axes = params["sweeps"][sweep_name] if sweep_name else params
        for name, values in preset.items():
            want = (
                values
                if len(values) == 1
                else [
                    values[0] + i * (values[-1] - values[0]) / (refine * (len(values) - 1))
                    for i in range(refine * (len(values) - 1) + 1)
                ]
            )
            assert axes[name] == pytest.approx(want, abs=1e-6), (mode, name)


def test_sweep_out_is_required(tmp_path, monkeypatch):
    """sweep writes many files: without --out it refuses (exit 2) and writes nothing here."""
    from locopower.cli.main import main

    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "--d0-m", "0.05", "--no-plots"]) == 2
    assert list(tmp_path.iterdir()) == []
