"""The single-run contract used by studies, and the ``locopower simulate`` command."""

from __future__ import annotations

import json
import math
import pickle

import pandas as pd
import pytest

from locopower.cli.main import main
from locopower.errors import ConfigError, LocopowerError, OutOfValidityRangeError
from locopower.sim import METRIC_KEYS, SKATING_BOUNDS, SKATING_DEFAULTS, run_skating_point
from locopower.sim.api import ROBOT_KEYS, resolve_skating_point
from locopower.sim.robot import builtin_robot


def test_contract_constants():
    assert SKATING_DEFAULTS == {
        "d0_m": 0.05,
        "theta0_rad": 0.15,
        "omega_radps": math.pi,
        "phi_rad": math.pi / 2,
    }
    assert set(SKATING_BOUNDS) == set(SKATING_DEFAULTS)
    assert METRIC_KEYS == (
        "speed_mps",
        "power_wh_w",
        "power_j_w",
        "power_e_w",
        "eps_wh",
        "eps_j",
        "eps_e",
        "steady_state",
    )
    for k, (lo, hi) in SKATING_BOUNDS.items():
        assert lo <= SKATING_DEFAULTS[k] <= hi


def test_run_point_is_picklable_deterministic_and_complete():
    f = pickle.loads(pickle.dumps(run_skating_point))
    a = f({"theta0_rad": 0.2}, duration_s=6.0, seed=3)
    b = run_skating_point({"theta0_rad": 0.2}, duration_s=6.0, seed=3)
    for k in METRIC_KEYS:
        assert k in a
        assert a[k] == b[k] or (math.isnan(a[k]) and math.isnan(b[k]))
    assert a["theta0_rad"] == 0.2 and a["d0_m"] == 0.05  # missing keys take the defaults
    assert a["duration_s"] == 6.0 and a["seed"] == 3 and a["wall_time_s"] > 0
    text = {k: a.pop(k) for k in ROBOT_KEYS}  # the robot's identity: its name and hash
    assert text == {"robot_name": "roller-walker", "robot_hash": builtin_robot().hash}
    assert all(isinstance(v, bool | int | float) for v in a.values())
    assert a["speed_mps"] > 0


def test_out_of_bounds_and_unknown_parameters_raise():
    with pytest.raises(OutOfValidityRangeError, match=r"d0_m=0.1 .*\[0, 0.08\]"):
        run_skating_point({"d0_m": 0.1})
    with pytest.raises(OutOfValidityRangeError, match="theta0_rad"):
        run_skating_point({"theta0_rad": -0.1})
    with pytest.raises(ConfigError, match="unknown"):
        run_skating_point({"speed": 1.0})
    with pytest.raises(LocopowerError):
        run_skating_point({"omega_radps": float("nan")})
    # extrapolate lifts the validity range but not the physics checks
    assert resolve_skating_point({"d0_m": 0.09}, extrapolate=True)["d0_m"] == 0.09
    with pytest.raises(ConfigError):
        resolve_skating_point({"omega_radps": -1.0}, extrapolate=True)


def test_cli_json_and_files(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["simulate", "--theta0-rad", "0.2", "--duration-s", "6", "--json", "--out", str(out)])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(METRIC_KEYS) <= set(doc["metrics"])
    assert doc["params"]["theta0_rad"] == 0.2
    df = pd.read_csv(out / "timeseries.csv")
    assert {"t_s", "vx_mps"} <= set(df.columns)
    assert len(pd.read_parquet(out / "timeseries.parquet")) == len(df)
    assert (out / "velocity.png").stat().st_size > 1000
    assert json.loads((out / "metrics.json").read_text())["metrics"]["speed_mps"] == pytest.approx(
        doc["metrics"]["speed_mps"]
    )


def test_cli_human_output_and_negative_power_option(capsys):
    rc = main(["simulate", "--duration-s", "5", "--negative-power", "clip"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "eps_wh" in text and "clip" in text


def test_cli_bad_value_exits_2(capsys):
    assert main(["simulate", "--d0-m", "0.2"]) == 2
    err = capsys.readouterr().err
    assert "d0_m=0.2" in err and "Traceback" not in err


def test_cli_physics_options_and_params_file(tmp_path, capsys):
    import json

    f = tmp_path / "p.json"
    f.write_text(json.dumps({"params": {"lateral_law": "fds", "fds_k_mps_per_n": 0.002}}))
    rc = main(["simulate", "--duration-s", "4", "--params", str(f), "--gear-model", "constant",
               "--json"])  # fmt: skip
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["sim_params"]["lateral_law"] == "fds"
    assert doc["sim_params"]["fds_k_mps_per_n"] == 0.002
    assert doc["sim_params"]["gear_model"] == "constant"
    for key in ("power_slip_w", "slip_speed_mean_mps", "friction_limit_share", "speed_over_v_qs",
                "eps_wh_identity", "power_e_hip_w", "i2r_share_hip"):  # fmt: skip
        assert key in doc["extras"]
    assert main(["simulate", "--params", str(tmp_path / "none.json")]) == 2
    assert main(["simulate", "--cornering-stiffness-per-rad", "-1"]) == 2
    assert "Error:" in capsys.readouterr().err


def test_sweep_rows_depend_on_the_simulation_parameters():
    from locopower.sim.params import SimParams
    from locopower.studies.presets import point_function
    from locopower.studies.sweep import settings_hash

    a = settings_hash(point_function("skating"), duration_s=None, seed=0)
    b = settings_hash(
        point_function("skating", params=SimParams(lateral_law="rigid")), duration_s=None, seed=0
    )
    assert a != b
