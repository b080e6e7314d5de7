"""Scenario files: built-ins match the reference problems; bad files give clear errors."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import yaml

from locopower.errors import ConfigError
from locopower.planning.planner import plan
from locopower.planning.scenarios.loading import (
    builtin_scenario_info,
    builtin_scenarios,
    load_scenario,
    scenario_from_dict,
    scenario_from_yaml,
)
from locopower.planning.scenarios.reference import REFERENCE_PROBLEMS
from locopower.planning.scenarios.running import build_problem, plan_scenario, planner_config
from locopower.xrl.model import published_model


def test_builtins_listed_and_load():
    names = builtin_scenarios()
    assert {"A", "B", "C", "D", "E", "E-recharge"} <= set(names)
    assert all(desc for desc in names.values())
    info = {d["name"]: d for d in builtin_scenario_info()}
    assert info["E"]["model"] == "xrl" and info["E-recharge"]["stations"] == 3
    for name in names:
        assert load_scenario(name).name == name


@pytest.mark.parametrize("name", ["A", "B", "C", "D"])
def test_reference_scenarios_equal_the_reference_problems(name):
    scen = load_scenario(name)
    prob, cfg = REFERENCE_PROBLEMS[name]()
    mine = build_problem(scen)
    np.testing.assert_array_equal(mine.start, prob.start)
    g1, g2 = mine.goal, prob.goal  # angle_dims only matter for box tolerances on angles
    assert (g1.center, g1.radius, g1.box_tolerance) == (g2.center, g2.radius, g2.box_tolerance)
    u1, d1 = mine.sampler.samples(mine.start)
    u2, d2 = prob.sampler.samples(prob.start)
    np.testing.assert_allclose(u1, u2, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(d1, d2)
    mc = planner_config(scen)
    assert mc.grid_resolution == pytest.approx(cfg.grid_resolution)
    assert (mc.max_expansions, mc.max_generations) == (cfg.max_expansions, cfg.max_generations)
    assert mc.cost_quantum == cfg.cost_quantum
    assert type(mine.model) is type(prob.model) and mine.model == prob.model
    assert getattr(mine.world, "circles", ()) == getattr(prob.world, "circles", ())
    assert getattr(mine.world, "bounds_m", None) == getattr(prob.world, "bounds_m", None)
    assert type(mine.objective) is type(prob.objective)
    assert mine.objective.tie_break_name == prob.objective.tie_break_name
    rng = np.random.default_rng(0)
    states = prob.start + rng.normal(0.0, 1.0, (20, prob.start.size))
    states[:, -1] = np.abs(states[:, -1]) if name == "C" else states[:, -1]
    np.testing.assert_allclose(
        mine.objective.heuristics(states, mine.goal), prob.objective.heuristics(states, prob.goal)
    )
    if name == "B":  # the fastest: plan both and compare the numbers
        a, b = plan(mine, mc), plan(prob, cfg)
        assert (a.cost, a.expansions, a.status) == (b.cost, b.expansions, b.status)


def test_expressions_and_linspace():
    a = load_scenario("A")
    u, _ = a.sampler.samples(a.start)
    np.testing.assert_allclose(np.unique(u[:, 1]), np.arange(-4, 5) * math.pi / 16)
    assert a.planner.resolution[2] == pytest.approx(math.pi / 32)
    d = load_scenario("D")
    np.testing.assert_allclose(d.sampler.samples(d.start)[0][:, 0], np.linspace(-1, 1, 7))


def _bad(small_dict, match, **edits):
    d = copy.deepcopy(small_dict)
    for path, value in edits.items():
        keys = path.split("__")
        node = d
        for k in keys[:-1]:
            node = node[k]
        if value is KeyError:
            del node[keys[-1]]
        else:
            node[keys[-1]] = value
    with pytest.raises(ConfigError, match=match) as info:
        scenario_from_dict(d, source="bad.yaml")
    assert "bad.yaml" in str(info.value)
    return str(info.value)


def test_missing_key(small_dict):
    msg = _bad(small_dict, "missing required key 'start'", start=KeyError)
    assert "Fix: add 'start:'" in msg
    _bad(small_dict, "missing required key 'robot.model'", robot__model=KeyError)
    _bad(small_dict, "missing required key 'planner.resolution'", planner__resolution=KeyError)


def test_wrong_type(small_dict):
    _bad(small_dict, r"'start\[1\]'='north' is not a number", start=[0, "north", 0])
    _bad(small_dict, "'goal.radius'=.*not a number", goal__radius=[1])
    _bad(small_dict, "'robot.extrapolate'=.*true or false", robot__extrapolate="yes please")
    _bad(small_dict, "'start' has 2 values; expected 3", start=[0, 0])
    _bad(small_dict, "'world' must be a mapping", world=[1, 2])


def test_out_of_range_value(small_dict):
    msg = _bad(
        small_dict,
        r"'samples.frequencies_hz\[1\]'=1.5 Hz is outside",
        samples__frequencies_hz=[0.5, 1.5],
    )
    assert "[0.5, 1.1]" in msg
    _bad(small_dict, r"'samples.turn_gains\[0\]'=-0.1", samples__turn_gains=[-0.1])
    _bad(
        small_dict,
        "'battery.usable_fraction'=1.2",
        battery={"capacity_wh": 1, "usable_fraction": 1.2},
    )
    _bad(small_dict, "'goal.radius'=-1 m", goal__radius=-1)
    _bad(small_dict, "exclude every sampled control", power_limits={"max_total_power_w": 1.0})


def test_unknown_model_and_keys(small_dict):
    msg = _bad(small_dict, "'robot.model'='xrll' is not one of", robot__model="xrll")
    assert "did you mean 'xrl'" in msg
    msg = _bad(small_dict, "unknown key 'planner.max_expansion'", planner__max_expansion=5)
    assert "did you mean 'max_expansions'" in msg
    _bad(small_dict, "'cost'='energy' needs a power model", robot={"model": "unicycle"})
    _bad(small_dict, "'cost'='power' is not one of", cost="power")
    _bad(small_dict, "is not a number", start=[0, "pi/", 0])


def test_obstacle_covering_start_or_goal(small_dict):
    msg = _bad(small_dict, r"'start'=\[4.0, 0.0\] is inside an obstacle", start=[4.0, 0.0, 0.0])
    assert "Fix: move it" in msg
    _bad(small_dict, "'goal.center'=.*inside an obstacle", goal__center=[8.5, 1.5])
    _bad(small_dict, "outside the bounds", start=[-1.9, 0.0, 0.0])  # body radius 0.3
    _bad(
        small_dict,
        "'stations' need a 'battery'",
        stations=[{"name": "S", "xy_m": [1, 1]}],
    )


def test_yaml_and_file_errors(tmp_path):
    with pytest.raises(ConfigError, match="not valid YAML"):
        scenario_from_yaml("a: [1, 2", source="x.yaml")
    with pytest.raises(ConfigError, match="is empty"):
        scenario_from_yaml("", source="x.yaml")
    with pytest.raises(ConfigError, match="neither a scenario file nor a built-in"):
        load_scenario("no-such-scenario")
    with pytest.raises(ConfigError, match="does not exist"):
        load_scenario(tmp_path / "missing.yaml")


def test_occupancy_grid_png_and_fitted_model_file(small_dict, tmp_path):
    from PIL import Image

    img = np.full((120, 160), 255, dtype=np.uint8)  # 16 m x 12 m at 0.1 m/px, origin (-2, -5)
    img[50:90, 50:70] = 0  # block x in [3, 5], y in [-1, 3] (rows count from the top)
    Image.fromarray(img).save(tmp_path / "map.png")
    small_dict["world"] = {
        "body_radius_m": 0.3,
        "occupancy": {"image": "map.png", "metres_per_pixel": 0.1, "origin_m": [-2, -5]},
    }
    text = yaml.safe_dump(small_dict)
    (tmp_path / "s.yaml").write_text(text)
    scen = load_scenario(tmp_path / "s.yaml")
    assert not scen.world.positions_free(np.array([[4.0, 1.0]]))[0]
    out = plan_scenario(scen)
    assert out.result.found
    dense = np.vstack(out.result.edges)
    assert np.all(scen.world.positions_free(dense[:, :2]))
    # a start inside the black block is refused
    small_dict["start"] = [4.0, 1.0, 0.0]
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(small_dict))
    with pytest.raises(ConfigError, match="inside an obstacle"):
        load_scenario(tmp_path / "bad.yaml")
    # a fitted model file (here: the published model with doubled outer slope)
    d = published_model().to_dict()
    d["power"]["outer"]["a"]["C"] *= 2
    from locopower.xrl.model import XrlModel

    XrlModel.from_dict(d).save(tmp_path / "fit.json")
    small_dict["start"] = [0.0, 0.0, 0.0]
    small_dict["robot"]["model_file"] = "fit.json"
    (tmp_path / "fit.yaml").write_text(yaml.safe_dump(small_dict))
    fitted = load_scenario(tmp_path / "fit.yaml")
    assert fitted.robot.power.outer.a.C == pytest.approx(2 * 106.9)
    same = scen.with_robot(XrlModel.load(tmp_path / "fit.json"))
    assert same.robot.power.outer.a.C == pytest.approx(2 * 106.9)
    assert scen.with_robot(straight="gentlest-arc").robot.power.straight == "gentlest-arc"
