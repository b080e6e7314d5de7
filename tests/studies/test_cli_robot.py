"""``--robot FILE`` and ``--robot-param`` on sweep and optimize (issue 26), with short runs."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from locopower.sim.robot import builtin_robot

FAST = ["--d0-m", "0.05", "--theta0-rad", "0.2", "--omega-radps", "6.283", "--duration-s",
        "4", "--workers", "1"]  # fmt: skip


def test_design_sweep_records_each_design_and_refuses_another_robot(run_cli, user_error, tmp_path):
    out = tmp_path / "s"
    args = ["sweep", *FAST, "--robot-param", "wheel_radius_m=0.04,0.05", "--no-plots",
            "--out", str(out)]  # fmt: skip
    # a design the robot checks refuse is refused before any run, naming it
    user_error([*args[:-4], "wheel_radius_m=0.04,0.3", "--out", str(tmp_path / "x")],
               "--robot-param wheel_radius_m=0.3", "shank")  # fmt: skip
    code, _, err = run_cli(*args)
    assert code == 0, err
    rows = pd.read_csv(out / "results.csv")
    assert list(rows["wheel_radius_m"]) == [0.04, 0.05]
    ok = rows.iloc[0]
    assert ok["status"] == "ok" and ok["robot_base_hash"] == builtin_robot().hash
    assert ok["robot_hash"] == builtin_robot().with_(wheel_radius_m=0.04).hash
    summary = json.loads((out / "summary.json").read_text())
    assert summary["robot"]["hash"] == builtin_robot().hash
    assert summary["design_parameters"] == ["wheel_radius_m"]
    # the same folder with another robot is refused, even with --mixed-settings
    other = tmp_path / "other.yaml"
    other.write_text("name: other\nbody: {total_mass_kg: 40.0}\n")
    user_error([*args, "--robot", str(other), "--mixed-settings"], "another robot", "other")


@pytest.mark.parametrize(
    ("param", "needles"),
    [
        ("wheel_radius=0.04", ["wheel_radius", "did you mean 'wheel_radius_m'"]),
        ("wheel_radius_m", ["NAME=SPEC"]),
        ("d0_m=0.05", ["not a robot design parameter"]),
        ("wheel_radius_m=abc", ["--robot-param wheel_radius_m", "abc"]),
    ],
)
def test_bad_robot_param_gives_one_error(user_error, tmp_path, param, needles):
    user_error(["sweep", *FAST, "--robot-param", param, "--out", str(tmp_path / "x")], *needles)


def test_optimize_per_design_writes_the_optimum_per_design(run_cli, user_error, tmp_path):
    out = tmp_path / "o"
    code, stdout, err = run_cli(
        "optimize", "--d0-m", "0.04:0.08", "--theta0-rad", "0.2", "--omega-radps", "6.283",
        "--duration-s", "4", "--workers", "1", "--grid-points", "3", "--max-evals", "3",
        "--robot-param", "gear_ratio_scale=0.8,1.2", "--per-design", "--allow-unsteady",
        "--out", str(out), "--json",
    )  # fmt: skip
    assert code == 0, err
    doc = json.loads(stdout)
    df = pd.read_csv(out / "designs.csv")
    assert list(df["gear_ratio_scale"]) == [0.8, 1.2]
    assert set(df["best_d0_m"]) <= {0.04, 0.06, 0.08} and df["error"].isna().all()
    assert doc["robot"]["hash"] == builtin_robot().hash and (out / "designs.png").is_file()
    ev = pd.read_csv(out / "evaluations.csv")
    assert sorted(set(ev["gear_ratio_scale"])) == [0.8, 1.2]  # one resumable file for both
    user_error(["optimize", "--per-design", "--out", str(tmp_path / "p")], "--robot-param")
