"""Physical plausibility is checked where data enters, where models are evaluated and loaded
(locopower.plausibility): 1e30 W or m/s never becomes a result (issue 11)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from locopower.plausibility import MAX_POWER_W, MAX_SPEED_MPS
from locopower.xrl.model import published_model
from locopower.xrl.synthetic import synthetic_summary


def test_power_refuses_an_implausible_speed_even_extrapolated(user_error):
    # before: 1.957e32 W with exit 0
    user_error(
        ["power", "--speed-mps", "1e30", "--turn-radius-m", "inf", "--extrapolate"],
        "speed_mps=1e+30 m/s",
        "not physically plausible",
        f"{MAX_SPEED_MPS:g} m/s",
    )


def test_power_at_a_plausible_extrapolated_speed_still_answers(run_cli):
    code, out, _ = run_cli(
        "power", "--speed-mps", "0.3", "--turn-radius-m", "inf", "--extrapolate", "--json"
    )
    assert code == 0 and json.loads(out)[0]["power_total_w"] > 0


def test_fit_refuses_implausible_powers(user_error, tmp_path):
    df = synthetic_summary(seed=0)
    df.loc[3, "power_inner_w"] = 1e30
    path = tmp_path / "s.csv"
    df.to_csv(path, index=False)
    user_error(["fit", "--summary", path], "power_inner_w=1e+30 W", "row 3", "plausible")


@pytest.mark.parametrize("junk", [b"\xff\xfe\x00junk" * 200, b"", b"\x00" * 4096])
def test_fit_refuses_binary_or_empty_files(user_error, tmp_path, junk):
    # before: UnicodeDecodeError traceback for binary junk
    path = tmp_path / "junk.csv"
    path.write_bytes(junk)
    user_error(["fit", "--summary", path], "junk.csv")


def test_model_file_with_implausible_power_is_refused_by_plan_and_power(user_error, tmp_path):
    d = published_model().to_dict()
    d["power"]["inner"]["b"]["C"] = 1e30
    path = tmp_path / "m.json"
    path.write_text(json.dumps(d))
    user_error(["plan", "E", "--model", path], "not physically plausible", "W")
    user_error(
        ["power", "--model", path, "--speed-mps", "0.1", "--turn-radius-m", "inf"],
        f"{MAX_POWER_W:g} W",
    )


@pytest.mark.parametrize(
    ("cells", "needle"),
    [("1e30,1", "speed_m_s=1e+30"), ("1,1e30", "specific_resistance"), ("1,1e-30", "1e-05")],
)
def test_chart_add_refuses_implausible_rows(user_error, tmp_path, cells, needle):
    # before: 1e30 m/s was drawn and crushed the chart into a corner
    path = tmp_path / "add.csv"
    path.write_text(f"name,speed_m_s,specific_resistance,power_basis\nx,{cells},electrical\n")
    user_error(["chart", "--add", path, "--out", tmp_path / "c"], needle, "plausible")


def test_usage_errors_are_one_line(user_error):
    user_error(["chart", "--add", "no-such-file.csv"], "--add", "locopower chart --help")
    user_error(["power"], "Missing option '--speed-mps'")
    user_error(["no-such-command"], "No such command")


# -- relative plausibility (issue 27): unit slips the absolute bounds cannot see ---------------


def test_literature_cost_of_transport_range_is_the_tables():
    from locopower.literature.dataset import load_literature
    from locopower.plausibility import LITERATURE_COST_OF_TRANSPORT

    eps = load_literature()["specific_resistance"].dropna()
    assert LITERATURE_COST_OF_TRANSPORT == (eps.min(), eps.max())


def test_stride_per_cycle_against_the_leg():
    from locopower.errors import DataError
    from locopower.plausibility import relative_checks
    from locopower.xrl.skid_steer import XRL_LEG_LENGTH_M

    f = np.array([0.5, 0.8, 1.1])
    # the XRL: v = 0.16 f, 1.2 leg lengths per cycle
    assert relative_checks(speed_mps=0.16 * f, f_hz=f, leg_length_m=XRL_LEG_LENGTH_M) == []
    # 6 leg lengths per cycle: warned, with the numbers
    (w,) = relative_checks(speed_mps=0.795 * f, f_hz=f, leg_length_m=XRL_LEG_LENGTH_M)
    assert "v/f = 0.795 m" in w and "6 leg lengths" in w
    # the newcomer's cm/s column: 121 leg lengths, refused
    with pytest.raises(DataError, match=r"v/f = 16 m .* 121 leg lengths .*v/f would be 0.16"):
        relative_checks(speed_mps=16.0 * f, f_hz=f, leg_length_m=XRL_LEG_LENGTH_M)


def test_power_per_kg_and_cost_of_transport():
    from locopower.errors import DataError
    from locopower.plausibility import relative_checks

    # the Roller-Walker's hardware run: 452 W, 37.6 kg, 2.27 m/s -> 12 W/kg, eps 0.54
    assert relative_checks(speed_mps=[2.27], power_w=[452.0], mass_kg=37.6) == []
    # its mass typed in grams: 0.012 W/kg and eps 5.4e-4 are warned about
    found = relative_checks(speed_mps=[2.27], power_w=[452.0], mass_kg=37600, refuse=False)
    assert len(found) == 2 and "0.012 W/kg" in found[0] and "5.4e-04" not in found[1]
    assert "P/(m g v) = 0.00054" in found[1]
    # refused where fit calls it: eps 5.4e-4 is more than 10x below the literature's least
    with pytest.raises(DataError, match="cost of transport"):
        relative_checks(speed_mps=[2.27], power_w=[452.0], mass_kg=37600)


def test_fit_refuses_a_speed_column_in_cm_per_s(user_error, tmp_path):
    df = synthetic_summary(seed=0)
    df["speed_mps"] *= 100  # logged in cm/s under the m/s name
    path = tmp_path / "cms.csv"
    df.to_csv(path, index=False)
    user_error(["fit", "--summary", path], "stride per gait cycle", "leg lengths", "cm/s")


def test_fit_and_measure_print_which_column_became_which_quantity(run_cli, tmp_path):
    df = synthetic_summary(seed=0).rename(columns={"speed_mps": "v", "f_hz": "frequency"})
    path = tmp_path / "aliased.csv"
    df.to_csv(path, index=False)
    code, out, err = run_cli("fit", "--summary", path)
    assert code == 0, err
    assert "speed_mps [m/s] <- 'v'" in err and "f_hz [Hz] <- 'frequency'" in err
    code, out, err = run_cli("fit", "--summary", path, "--json")
    assert json.loads(out)["columns"]["speed_mps"] == "v"
    code, out, err = run_cli("measure", "--demo")
    assert code == 0 and "voltage_v [V] <- 'voltage_v'" in err


def test_calibrate_measurement_ceilings_are_the_plausibility_limits():
    from locopower.studies.calibration import MEASUREMENT_RANGES

    assert MEASUREMENT_RANGES["speed_mps"][1] == MAX_SPEED_MPS
    assert MEASUREMENT_RANGES["power_total_w"][1] == MEASUREMENT_RANGES["power_basal_w"][1]
    assert MEASUREMENT_RANGES["power_total_w"][1] == MAX_POWER_W


def test_fit_mass_applies_to_the_empirical_fit_through_the_checks(run_cli):
    # --mass-kg is no longer physics-only: the power-per-kg and cost-of-transport checks use it
    from importlib import resources

    summary = resources.files("locopower") / "data" / "xrl_synthetic_summary.csv"
    code, _, err = run_cli("fit", "--summary", summary, "--mass-kg", "8000")
    assert code == 2 and ("power per kilogram" in err or "cost of transport" in err), err
