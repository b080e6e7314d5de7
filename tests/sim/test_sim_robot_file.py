"""Robot files (issue 26): the built-in robot as a file, reading, writing, and invalid files."""

from __future__ import annotations

import json
import math

import pytest

from locopower.errors import ConfigError
from locopower.sim.robot import builtin_robot, design_parameters, with_design
from locopower.sim.robot_file import load_robot, parse_yaml, robot_from_mapping, robot_yaml

BUILTIN = builtin_robot()


def test_builtin_file_holds_the_spec_values_and_the_calibrated_rotor_inertia():
    r = BUILTIN
    assert r.total_mass_kg == 37.6 and r.wheel_radius_m == 0.0425  # spec section 1
    assert r.gear_ratios == (693.0, 863.0, 551.0) and r.gear_eta_forward == 0.5  # section 5
    assert (r.motor_r_a_ohm, r.motor_r_h_ohm, r.motor_k_nm_per_a) == (2.27, 55.8, 0.0118)
    assert r.basal_power_w == 82.0  # study 6
    # one rotor inertia: the robot file's is the calibration's (no second default elsewhere)
    from importlib import resources

    cal = json.loads(
        resources.files("locopower").joinpath("data/roller_walker_calibrated.json").read_text()
    )
    assert r.rotor_inertia_kgm2 == cal["params"]["rotor_inertia_kgm2"]
    assert r.body_mass_kg == pytest.approx(25.6, abs=1e-12)


def test_written_robot_reads_back_equal(tmp_path):
    p = tmp_path / "rw.yaml"
    p.write_text(robot_yaml(BUILTIN))
    again = load_robot(p)
    assert again == BUILTIN and again.hash == BUILTIN.hash
    # a file giving only what differs takes the rest from the built-in robot
    (tmp_path / "small.yaml").write_text("name: small\nwheel: {radius_m: 0.05}\n")
    small = load_robot(tmp_path / "small.yaml")
    assert small.wheel_radius_m == 0.05 and small.thigh_length_m == BUILTIN.thigh_length_m
    assert small.hash != BUILTIN.hash
    # the hash is the physics: a renamed copy is the same robot
    (tmp_path / "renamed.yaml").write_text("name: other-name\n")
    assert load_robot(tmp_path / "renamed.yaml").hash == BUILTIN.hash


def test_eta_max_gives_r_h_by_the_spec_formula(tmp_path):
    p = tmp_path / "m.yaml"
    p.write_text("motor: {r_a_ohm: 2.0, eta_max: 0.8}\n")
    r = load_robot(p)
    assert r.motor_r_h_ohm == pytest.approx(4 * 0.8 * 2.0 / (1 - 0.8) ** 2, rel=1e-12)
    assert r.motor().eta_max == pytest.approx(0.8, rel=1e-9)


def test_design_parameters_and_scaling():
    assert {"wheel_radius_m", "total_mass_kg", "gear_ratio_scale", "mass_scale"} <= set(
        design_parameters()
    )
    r = with_design(BUILTIN, {"gear_ratio_scale": 2.0, "wheel_radius_m": 0.05})
    assert r.gear_ratios == (1386.0, 1726.0, 1102.0) and r.wheel_radius_m == 0.05
    heavy = with_design(BUILTIN, {"mass_scale": 2.0})
    assert heavy.total_mass_kg == 75.2 and heavy.body_mass_kg == pytest.approx(51.2)
    with pytest.raises(ConfigError, match="wheel_radius_m"):
        with_design(BUILTIN, {"wheel_radius": 0.05})


BAD_FILES = [
    # (file text, needles of the one error line)
    ("wheel: {radus_m: 0.05}\n", ["wheel.radus_m", "did you mean 'radius_m'"]),
    ("wheels: {radius_m: 0.05}\n", ["unknown section 'wheels'", "did you mean 'wheel'"]),
    ("body: {mass_kg: 40}\n", ["body.mass_kg", "belongs in wheel.mass_kg"]),
    ("legs: {thigh_mass_kg: -1.0}\n", ["legs.thigh_mass_kg=-1.0", "> 0"]),
    ("legs: {thigh_mass_kg: zero}\n", ["legs.thigh_mass_kg='zero'", "must be a number"]),
    ("legs: {thigh_mass_kg: true}\n", ["legs.thigh_mass_kg=True", "must be a number"]),
    ("legs: {thigh_mass_kg: .nan}\n", ["legs.thigh_mass_kg", "finite"]),
    ("wheel: {radius_m: 1e308}\n", ["wheel.radius_m", "smaller than legs.shank_length_m"]),
    ("gears: {ratios: [693, 863]}\n", ["gears.ratios", "3 numbers"]),
    ("gears: {ratios: [693, 0, 551]}\n", ["gears.ratios", "> 0"]),
    ("gears: {eta_forward: 1.5}\n", ["gears.eta_forward=1.5", "(0, 1]"]),
    ("body: {total_mass_kg: 10}\n", ["body.total_mass_kg=10.0", "no mass for the body"]),
    ("legs: {thigh_length_m: 0.1, shank_length_m: 0.1}\n", ["cannot reach d in", "workspace"]),
    ("workspace: {reach_span_m: 0.5}\n", ["cannot reach d in [0.22, 0.72] m"]),
    ("wheel: {radius_m: 0.3}\n", ["wheel.radius_m=0.3", "shank"]),
    ("hips: {FR_xy_m: [0.25, 0.15]}\n", ["hips.FR_xy_m", "right (y < 0)"]),
    ("joints: {knee_range_rad: [-1.0, -0.3]}\n", ["joints.knee_range_rad", "excludes"]),
    ("joints: {yaw_limit_rad: 3.0}\n", ["joints.yaw_limit_rad=3.0", "pi/2"]),
    ("motor: {r_h_ohm: 50, eta_max: 0.7}\n", ["r_h_ohm or eta_max, not both"]),
    ("supply: {voltage_v: 0}\n", ["supply.voltage_v=0.0", "> 0"]),
    ("name: [1, 2]\n", ["name=[1, 2]", "text"]),
    ("- 1\n- 2\n", ["expected a mapping of sections"]),
    ("wheel: 0.05\n", ["section 'wheel' must be a mapping"]),
    ("wheel: {radius_m: [0.05\n", ["not valid YAML", "at line"]),
    ("", ["is empty"]),
]


@pytest.mark.parametrize(("text", "needles"), BAD_FILES, ids=[b[0][:24] for b in BAD_FILES])
def test_invalid_robot_files_give_one_clear_error(tmp_path, user_error, text, needles):
    p = tmp_path / "bad.yaml"
    p.write_text(text)
    line = user_error(["robot", "show", str(p), "--out", str(tmp_path / "o")], *needles)
    assert str(p) in line  # names the file


def test_unreadable_robot_files(tmp_path, user_error):
    user_error(["robot", "show", str(tmp_path / "none.yaml")], "does not exist")
    (tmp_path / "bin.yaml").write_bytes(b"\x00\x01\x02robot")
    user_error(["robot", "show", str(tmp_path / "bin.yaml")], "binary")
    (tmp_path / "latin.yaml").write_bytes(b"name: caf\xe9\n")
    user_error(["robot", "show", str(tmp_path / "latin.yaml")], "UTF-8")
    (tmp_path / "huge.yaml").write_text("# " + "x" * 300_000 + "\n")
    user_error(["robot", "show", str(tmp_path / "huge.yaml")], "bytes")
    user_error(["simulate", "--robot", str(tmp_path / "none.yaml")], "--robot", "does not exist")


def test_every_built_in_key_is_needed_by_the_reader():
    """The built-in file alone (no defaults under it) must give every field: a key missing
    from it is refused by name."""
    doc = parse_yaml(robot_yaml(BUILTIN), "x")
    del doc["wheel"]["width_m"]
    with pytest.raises(ConfigError, match=r"missing wheel\.width_m"):
        robot_from_mapping(doc, base=None)


def test_robot_show_writes_the_model_it_builds(run_cli, tmp_path):
    import mujoco

    (tmp_path / "big.yaml").write_text("name: big-wheels\nwheel: {radius_m: 0.06}\n")
    code, out, err = run_cli(
        "robot", "show", str(tmp_path / "big.yaml"), "--out", str(tmp_path), "--json"
    )
    assert code == 0, err
    doc = json.loads(out)
    assert doc["robot"]["wheel"]["radius_m"] == 0.06 and doc["name"] == "big-wheels"
    m = mujoco.MjModel.from_xml_path(str(tmp_path / "big-wheels.xml"))
    assert m.geom("tyre_FL").size[0] == pytest.approx(0.06)
    assert float(m.body_mass.sum()) == pytest.approx(37.6, rel=1e-12)
    assert load_robot(tmp_path / "big-wheels.yaml").wheel_radius_m == 0.06
    assert doc["derived"]["d0_m_range"] == [0.0, 0.08]
    assert math.isclose(doc["derived"]["body_mass_kg"], 25.6)
