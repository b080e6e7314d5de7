"""The loop from the command line: plan --out (schedule CSV and ROS 2 bag), synth-logs --kind
executed, check-plan (CSV and bag, --json, --out, --refit), and hostile inputs."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest


@pytest.fixture(scope="module")
def cli_plan(fitted_model, tmp_path_factory):
    """`plan E --model M --out D --format rosbag2` (CSV and command bag)."""
    from locopower.cli.main import main

    d = tmp_path_factory.mktemp("cliplan") / "plan"
    code = main(
        [
            "plan",
            "E",
            "--model",
            str(fitted_model),
            "--out",
            str(d),
            "--format",
            "rosbag2",
            "--json",
        ]
    )
    assert code == 0
    return d


def test_plan_out_writes_schedule_and_bag(cli_plan):
    for f in ("schedule.csv", "schedule_path.csv", "schedule.json", "schedule_bag"):
        assert (cli_plan / f).exists()
    e = pd.read_csv(cli_plan / "schedule.csv")
    path = pd.read_csv(cli_plan / "path.csv")
    # the schedule's cumulative energy is the path table's, vertex by vertex
    np.testing.assert_allclose(e["energy_to_end_j"], path["energy_to_here_j"].iloc[1:], rtol=1e-9)
    meta = json.loads((cli_plan / "schedule.json").read_text())
    assert meta["format"] == "locopower.command-schedule"
    assert meta["model"]["validation_error_pct"]["power"]["total"] > 0


def test_command_bag_round_trip_equals_the_csv(cli_plan):
    from locopower.planning.execution import read_schedule
    from locopower.rosbag.command_bag import read_command_bag

    csv = read_schedule(cli_plan)
    edges, path, meta = read_command_bag(cli_plan / "schedule_bag")
    cols = [
        "start_time_s",
        "duration_s",
        "f_hz",
        "turn_gain",
        "turn_dir",
        "x_m",
        "y_m",
        "end_x_m",
        "end_y_m",
        "speed_mps",
        "yaw_rate_rps",
        "power_w",
        "energy_j",
        "energy_to_end_j",
        "distance_m",
    ]
    for c in cols:  # bag times are whole ns, CSV values 12 digits
        np.testing.assert_allclose(edges[c], csv.edges[c], rtol=1e-9, atol=1e-8, err_msg=c)
    straight = ~np.isfinite(csv.edges["turn_radius_m"])
    np.testing.assert_array_equal(~np.isfinite(edges["turn_radius_m"]), straight)
    np.testing.assert_allclose(
        edges["turn_radius_m"][~straight], csv.edges["turn_radius_m"][~straight], rtol=1e-9
    )
    np.testing.assert_allclose(path[["x_m", "y_m"]], csv.path[["x_m", "y_m"]], atol=1e-9)
    assert meta["control_names"] == ["f_hz", "turn_gain", "turn_dir"]
    assert meta["bag_topics"]["cmd_vel"] == "/cmd_vel"


def test_plan_bag_run_bag_check_plan_round_trip(cli_plan, tmp_path, run_cli):
    """plan -> command bag -> synthetic run as a ROS 2 bag -> check-plan, equal to the CSVs."""
    code, out, err = run_cli(
        "synth-logs",
        "--kind",
        "executed",
        "--plan",
        cli_plan,
        "--turn-power-factor",
        "1.1",
        "--format",
        "rosbag2",
        "--out",
        tmp_path / "bag",
        "--json",
    )
    assert code == 0, err
    code, out, err = run_cli(
        "synth-logs",
        "--kind",
        "executed",
        "--plan",
        cli_plan,
        "--turn-power-factor",
        "1.1",
        "--out",
        tmp_path / "csv",
        "--json",
    )
    assert code == 0, err
    code, out, err = run_cli(
        "check-plan",
        cli_plan,
        "--plan-source",
        "bag",
        "--bag",
        tmp_path / "bag" / "executed_run",
        "--json",
    )
    assert code == 0, err
    via_bag = json.loads(out)
    code, out, err = run_cli(
        "check-plan", cli_plan, tmp_path / "csv" / "executed_run.csv", "--json"
    )
    assert code == 0, err
    via_csv = json.loads(out)
    assert via_bag["run_synthetic"] is True
    for k in (
        "predicted_energy_j",
        "measured_energy_j",
        "measured_duration_s",
        "cross_track_rms_m",
    ):
        assert via_bag[k] == pytest.approx(via_csv[k], rel=1e-6), k
    res_bag = [e["residual_pct"] for e in via_bag["edges"]]
    res_csv = [e["residual_pct"] for e in via_csv["edges"]]
    np.testing.assert_allclose(res_bag, res_csv, atol=1e-4)
    # the turning edges carry the difference
    turning = np.array([e["turn_dir"] != 0 for e in via_csv["edges"]])
    assert np.mean(np.array(res_csv)[turning]) == pytest.approx(10.0, abs=1.0)
    assert abs(np.mean(np.array(res_csv)[~turning])) < 1.0


def test_check_plan_out_and_refit(cli_plan, tmp_path, run_cli):
    code, _, err = run_cli(
        "synth-logs",
        "--kind",
        "executed",
        "--plan",
        cli_plan,
        "--power-factor",
        "1.1",
        "--stop-after-s",
        "200",
        "--out",
        tmp_path,
    )
    assert code == 0, err
    code, out, err = run_cli(
        "check-plan", cli_plan, tmp_path / "executed_run.csv", "--refit", "--out", tmp_path / "chk"
    )
    assert code == 0, err
    assert "OUTSIDE" in out and "truncated run" in out and "re-plan" in out
    for f in (
        "check.png",
        "check_edges.csv",
        "check_groups.csv",
        "check.json",
        "model_corrected.json",
        "replan.csv",
    ):
        assert (tmp_path / "chk" / f).is_file(), f
    doc = json.loads((tmp_path / "chk" / "check.json").read_text())
    rf = doc["refit"]
    assert rf["correction"]["s_base"] == pytest.approx(1.1, abs=0.03)
    assert rf["from_start"] is False
    # the corrected model prices the old rest 1.1 x the old model (a uniform factor)
    assert rf["old_rest"]["energy_corrected_j"] == pytest.approx(
        1.1 * rf["old_rest"]["energy_j"], rel=0.03
    )
    assert rf["new"]["status"] == "found"
    # re-planned from where the robot stopped: no dearer than finishing the old plan (+2 %
    # for the part of the interrupted edge the old rest counts twice)
    assert rf["new"]["energy_j"] <= 1.02 * rf["old_rest"]["energy_corrected_j"]
    from locopower.xrl.model import XrlModel

    m = XrlModel.load(tmp_path / "chk" / "model_corrected.json")
    assert m.meta["correction"]["s_base"] == pytest.approx(rf["correction"]["s_base"])


def _bad(run_cli, *args):
    code, out, err = run_cli(*args)
    assert code == 2, (out, err)
    assert err.startswith("Error:") and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    return err


def test_hostile_inputs(cli_plan, tmp_path, run_cli):
    """Each bad input: one Error line, exit status 2."""
    junk = tmp_path / "junk.csv"
    junk.write_bytes(b"\x00\x01\x02binary")
    nan = tmp_path / "nan.csv"
    nan.write_text("time_s,power_w\n" + "".join(f"{i},nan\n" for i in range(30)))
    plan = str(cli_plan)
    cases = [
        (("plan", "E", "--format", "rosbag2"), "--out"),
        (("plan", "E", "--out", tmp_path / "p1", "--command-topic", "cmd_vel=/x"), "rosbag2"),
        (
            (
                "plan",
                "E",
                "--out",
                tmp_path / "p2",
                "--format",
                "rosbag2",
                "--command-topic",
                "bogus=/x",
            ),
            "unknown command topic key",
        ),
        (
            (
                "plan",
                "E",
                "--out",
                tmp_path / "p3",
                "--format",
                "rosbag2",
                "--command-topic",
                "cmd_vel=/plan/edge",
            ),
            "both",
        ),
        (
            (
                "plan",
                "E",
                "--out",
                tmp_path / "p4",
                "--format",
                "rosbag2",
                "--command-topic",
                "cmd_vel",
            ),
            "KEY=TOPIC",
        ),
        (("plan", "E", "--compare", "--out", tmp_path / "p5", "--format", "rosbag2"), "single"),
        (("check-plan", tmp_path / "nope", junk), "does not exist"),
        (("check-plan", tmp_path, junk), "lacks"),
        (("check-plan", plan, junk), "binary"),
        (("check-plan", plan, nan), "NaN"),
        (("check-plan", plan, tmp_path / "missing.csv"), "does not exist"),
        (("check-plan", plan), "missing RUN"),
        (("check-plan", plan, junk, "--bag", junk), "not both"),
        (("check-plan", plan, junk, "--topic", "battery=/b"), "--bag"),
        (("check-plan", plan, "--bag", junk), "not a ROS bag"),
        (("check-plan", plan, junk, "--tolerance-pct", "nan"), "--tolerance-pct='nan'"),
        (("check-plan", plan, junk, "--max-cross-track-m", "-1"), "max_cross_track_m"),
        (
            ("check-plan", plan, "--plan-source", "bag", "--bag", cli_plan / "schedule_bag"),
            "battery",
        ),
        (("synth-logs", "--kind", "executed", "--out", tmp_path / "s1"), "--plan"),
        (
            (
                "synth-logs",
                "--kind",
                "executed",
                "--plan",
                tmp_path / "nope",
                "--out",
                tmp_path / "s2",
            ),
            "does not exist",
        ),
        (
            (
                "synth-logs",
                "--kind",
                "executed",
                "--plan",
                plan,
                "--power-factor",
                "inf",
                "--out",
                tmp_path / "s3",
            ),
            "--power-factor='inf' is infinite",
        ),
        (
            (
                "synth-logs",
                "--kind",
                "executed",
                "--plan",
                plan,
                "--power-factor",
                "-1",
                "--out",
                tmp_path / "s4",
            ),
            "power_factor",
        ),
        (
            (
                "synth-logs",
                "--kind",
                "executed",
                "--plan",
                plan,
                "--stop-after-s",
                "0",
                "--out",
                tmp_path / "s5",
            ),
            "stop_after_s",
        ),
        (
            (
                "synth-logs",
                "--kind",
                "executed",
                "--plan",
                plan,
                "--repeats",
                "3",
                "--out",
                tmp_path / "s6",
            ),
            "--repeats",
        ),
        (("synth-logs", "--out", tmp_path / "s7", "--power-factor", "1.1"), "--kind executed"),
        (("synth-logs", "--out", tmp_path / "s8", "--plan", plan), "--kind executed"),
    ]
    for args, match in cases:
        err = _bad(run_cli, *args)
        assert match in err, (args, err)


def test_renamed_command_topics_round_trip(fitted_model, cli_plan, tmp_path, run_cli):
    from locopower.planning.execution import read_schedule
    from locopower.rosbag.bagfile import topic_table
    from locopower.rosbag.command_bag import read_command_bag

    d = tmp_path / "renamed"
    code, _, err = run_cli(
        "plan",
        "E",
        "--model",
        fitted_model,
        "--out",
        d,
        "--format",
        "rosbag2",
        "--command-topic",
        "meta=/xrl/plan_meta",
        "--command-topic",
        "cmd_vel=/xrl/cmd_vel",
        "--command-topic",
        "f_hz=/xrl/gait/f",
    )
    assert code == 0, err
    topics = set(topic_table(d / "schedule_bag")["topic"])
    assert {"/xrl/plan_meta", "/xrl/cmd_vel", "/xrl/gait/f"} <= topics
    assert not {"/plan/meta", "/cmd_vel", "/cmd/f_hz"} & topics
    edges, _, meta = read_command_bag(d / "schedule_bag")
    np.testing.assert_allclose(edges["f_hz"], read_schedule(cli_plan).edges["f_hz"])
    assert meta["bag_topics"]["f_hz"] == "/xrl/gait/f"


def test_refit_with_training_logs(fitted_model, cli_plan, tmp_path, run_cli):
    """check-plan --refit --logs: the model refitted on a run by a robot 1.1 x hungrier and
    the logs the model was fitted on. The run alone determines 3 of the 6 coefficients; the
    refitted model prices the old plan within 1 % of the robot's true energy (its edges are
    fitted to the 0.5 % noise level, the remainder is the pull of the logs at weight 0.2), the
    old model 10 % below it; the re-plan is priced by both."""
    code, _, err = run_cli(
        "synth-logs", "--kind", "executed", "--plan", cli_plan, "--power-factor", "1.1",
        "--out", tmp_path,
    )  # fmt: skip
    assert code == 0, err
    truth = json.loads((tmp_path / "executed_truth.json").read_text())
    e_true = float(np.sum(truth["true_energy_j"]))
    logs = fitted_model.parent / "xrl_synthetic_summary.csv"
    code, out, err = run_cli(
        "check-plan", cli_plan, tmp_path / "executed_run.csv", "--refit", "--logs", logs,
        "--logs-weight", "0.2", "--out", tmp_path / "chk",
    )  # fmt: skip
    assert code == 0, err
    assert "determines 3 of the 6 coefficients" in out and "a_inner.A" in out
    rf = json.loads((tmp_path / "chk" / "check.json").read_text())["refit"]
    assert rf["method"] == "joint"
    j = rf["correction"]
    assert j["run_rank"] == 3 and j["coefficients_fitted"] == 6 and j["logs_weight"] == 0.2
    assert rf["old_rest"]["energy_corrected_j"] == pytest.approx(e_true, rel=0.01)
    assert rf["old_rest"]["energy_j"] == pytest.approx(e_true / 1.1, rel=0.01)
    new = rf["new"]
    assert new["energy_old_model_j"] is not None and new["energy_j"] > new["energy_old_model_j"]
    from locopower.xrl.model import XrlModel

    m = XrlModel.load(tmp_path / "chk" / "model_corrected.json")
    assert m.meta["refit"]["logs_weight"] == 0.2 and m.meta["refit"]["logs_trials"] == 49
    # two copies of the logs: the same trials twice, the same coefficients (weights double
    # on both sides of the least squares only for the logs: close, not equal)
    code, _, err = run_cli(
        "check-plan", cli_plan, tmp_path / "executed_run.csv", "--refit", "--logs", logs,
        "--logs", logs, "--logs-weight", "0.1", "--json",
    )  # fmt: skip
    assert code == 0, err


def test_refit_logs_hostile(fitted_model, cli_plan, tmp_path, run_cli):
    """Bad --logs / --logs-weight: one Error line, exit status 2."""
    code, _, err = run_cli(
        "synth-logs", "--kind", "executed", "--plan", cli_plan, "--out", tmp_path
    )
    assert code == 0, err
    run = tmp_path / "executed_run.csv"
    logs = fitted_model.parent / "xrl_synthetic_summary.csv"
    junk = tmp_path / "junk.csv"
    junk.write_bytes(b"\x00\x01\x02binary")
    nopower = tmp_path / "nopower.csv"
    pd.read_csv(logs, comment="#").drop(columns=["power_inner_w", "power_outer_w"]).to_csv(
        nopower, index=False
    )
    nanlogs = tmp_path / "nanlogs.csv"
    t = pd.read_csv(logs, comment="#")
    t.loc[3, "power_inner_w"] = np.nan
    t.to_csv(nanlogs, index=False)
    few = tmp_path / "few.csv"
    t.iloc[:4].assign(power_inner_w=1.0).to_csv(few, index=False)
    plan = str(cli_plan)
    cases = [
        (("check-plan", plan, run, "--logs", logs), "--refit"),
        (("check-plan", plan, run, "--logs-weight", "0.5"), "--refit"),
        (("check-plan", plan, run, "--refit", "--logs-weight", "0.5"), "--logs"),
        (("check-plan", plan, run, "--refit", "--logs", logs, "--logs-weight", "0"), "(0, 1]"),
        (
            ("check-plan", plan, run, "--refit", "--logs", logs, "--logs-weight", "nan"),
            "finite number",
        ),
        (("check-plan", plan, run, "--refit", "--logs", logs, "--logs-weight", "2"), "(0, 1]"),
        (
            ("check-plan", plan, run, "--refit", "--logs", logs, "--logs-weight", "x"),
            "not a number",
        ),
        (("check-plan", plan, run, "--refit", "--logs", junk), "binary"),
        (("check-plan", plan, run, "--refit", "--logs", tmp_path / "none.csv"), "does not exist"),
        (("check-plan", plan, run, "--refit", "--logs", nopower), "power"),
        (("check-plan", plan, run, "--refit", "--logs", nanlogs), "not finite"),
        (("check-plan", plan, run, "--refit", "--logs", few), "coefficients"),
    ]
    for args, match in cases:
        err = _bad(run_cli, *args)
        assert match in err, (args, err)


def test_hostile_schedule_power_columns(cli_plan, tmp_path, run_cli):
    """A schedule whose energies are NaN or do not match power x duration (an edited file),
    and a non-finite --stop-after-s: refused with one Error line (both were accepted, and a
    NaN plan energy was reported as 0 J predicted)."""
    import shutil

    runs = tmp_path / "run"
    code, _, err = run_cli("synth-logs", "--kind", "executed", "--plan", cli_plan, "--out", runs)
    assert code == 0, err
    run = runs / "executed_run.csv"
    cases = []
    for name, edit, match in (
        ("nan", lambda e: e.assign(energy_j=np.nan), "finite power and energy"),
        ("half", lambda e: e.assign(power_w=np.where(e.index == 2, np.nan, e.power_w)), "row 2"),
        ("edited", lambda e: e.assign(energy_j=e.energy_j * 1.1), "edited"),
    ):
        d = tmp_path / name
        shutil.copytree(cli_plan, d)
        edit(pd.read_csv(d / "schedule.csv")).to_csv(d / "schedule.csv", index=False)
        cases.append((("check-plan", d, run), match))
        cases.append((("synth-logs", "--kind", "executed", "--plan", d, "--out", d / "s"), match))
    for v in ("inf", "nan"):
        cases.append(
            (
                ("synth-logs", "--kind", "executed", "--plan", cli_plan, "--stop-after-s", v,
                 "--out", tmp_path / f"s{v}"),
                "--stop-after-s",
            )
        )  # fmt: skip
    cases.append((("check-plan", run, run), "is a file, not a folder"))
    for args, match in cases:
        err = _bad(run_cli, *args)
        assert match in err, (args, err)
