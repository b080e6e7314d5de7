"""Log readers: aliases, exact missing-column messages, straight trials, raw-log power."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from locopower.errors import DataError
from locopower.xrl.logs import load_summary, read_table, summarise_raw
from locopower.xrl.synthetic import ExperimentDesign, NoiseSpec, synthetic_raw, write_table


def _summary(**over):
    d = {
        "f_hz": [0.5, 0.7, 0.9],
        "turn_gain": [0.0, 0.2, 0.4],
        "speed_mps": [0.08, 0.11, 0.14],
        "turn_radius_m": [np.inf, 5.0, 2.1],
        "power_inner_w": [2.0, 5.0, 9.0],
        "power_outer_w": [2.5, 6.0, 10.0],
    }
    d.update(over)
    return pd.DataFrame(d)


def test_aliases_case_and_straight_spellings(tmp_path):
    p = tmp_path / "s.csv"
    p.write_text(
        "Frequency_Hz,t_g,V_mps,rho,P_i,P_o,tau_i,tau_o,direction\n"
        "0.5,0,0.08,,2,2.5,1,1,left\n"
        "0.6,0,0.096,inf,2,2.5,1,1,LEFT\n"
        "0.7,0.2,0.11,straight,2,2.5,1,1,right\n"
        "0.8,0.4,0.13,2.2,2,2.5,1,1,\n"
    )
    s = load_summary(p)
    assert list(s.columns[:5]) == ["trial", "f_hz", "turn_gain", "speed_mps", "turn_radius_m"]
    assert np.isinf(s["turn_radius_m"][:3]).all() and s["turn_radius_m"][3] == 2.2
    assert list(s["turn_direction"]) == ["left", "left", "right", "left"]
    assert s["torque_inner_nm"].tolist() == [1, 1, 1, 1]


def test_missing_column_message_is_exact():
    df = _summary().drop(columns="speed_mps")
    with pytest.raises(DataError) as e:
        load_summary(df)
    msg = str(e.value)
    assert msg.startswith("summary table is missing column 'speed_mps' (accepted names: speed_mps")
    assert "found columns: f_hz, turn_gain, turn_radius_m, power_inner_w, power_outer_w" in msg
    with pytest.raises(
        DataError, match="has column 'power_inner_w' but is missing column 'power_outer_w'"
    ):
        load_summary(_summary().drop(columns="power_outer_w"))


@pytest.mark.parametrize(
    ("col", "value", "match"),
    [
        ("f_hz", [0.0, 0.7, 0.9], "f_hz=0 in row 0"),
        ("turn_gain", [-0.1, 0.2, 0.4], "turn_gain=-0.1 in row 0"),
        ("speed_mps", [0.08, "fast", 0.1], "'speed_mps' row 1 holds 'fast'"),
        ("turn_radius_m", [1.0, -2.0, 3.0], "turn_radius_m=-2 m in row 1 must be > 0"),
        ("turn_radius_m", [1.0, "left", 3.0], "turn_radius_m row 1 holds 'left'"),
        ("power_inner_w", [1.0, np.nan, 3.0], "power_inner_w is missing or not finite in row 1"),
    ],
)
def test_bad_summary_values(col, value, match):
    with pytest.raises(DataError, match=match):
        load_summary(_summary(**{col: value}))


def test_bad_files(tmp_path):
    with pytest.raises(DataError, match="does not exist"):
        load_summary(tmp_path / "nope.csv")
    (tmp_path / "x.xlsx").write_text("")
    with pytest.raises(DataError, match=r"unknown type '.xlsx'"):
        load_summary(tmp_path / "x.xlsx")
    (tmp_path / "x.parquet").write_text("not parquet")
    with pytest.raises(DataError, match="not a readable Parquet"):
        load_summary(tmp_path / "x.parquet")


def test_synthetic_label_survives_csv_and_parquet(tmp_path):
    df = _summary()
    df.attrs = {"synthetic": True, "label": "SYNTHETIC test"}
    for name in ("a.csv", "a.parquet"):
        back = read_table(write_table(df, tmp_path / name))
        assert back.attrs["synthetic"] is True and back.attrs["label"] == "SYNTHETIC test"
        assert np.isinf(load_summary(tmp_path / name)["turn_radius_m"][0])


# --- raw logs -------------------------------------------------------------------------------------
def _direct_side_values(trials, samples, r_ohm):
    """Independent oracle: explicit loops over legs and samples, whole cycles only."""
    out = {}
    for _, tr in trials.iterrows():
        s = samples[samples["trial"] == tr["trial"]]
        cycle = 1.0 / tr["f_hz"]
        starts, ends = [], []
        for leg in range(1, 7):
            t = np.sort(s[s["leg"] == leg]["time_s"].to_numpy())
            starts.append(t[0])
            ends.append(t[-1] + np.median(np.diff(t)))
        t0 = max(starts)
        n = int((min(ends) - t0) / cycle + 1e-9)
        t1 = t0 + n * cycle
        inner = (1, 2, 3) if tr.get("turn_direction", "left") == "left" else (4, 5, 6)
        acc = {"pi": 0.0, "po": 0.0, "ti": 0.0, "to": 0.0}
        for leg in range(1, 7):
            d = s[s["leg"] == leg].sort_values("time_s")
            rows = [r for r in d.itertuples() if t0 <= r.time_s < t1]
            e = tq = 0.0
            for k, r in enumerate(rows):
                nxt = rows[k + 1].time_s if k + 1 < len(rows) else t1
                h = nxt - r.time_s
                e += (abs(r.torque_nm * r.angular_velocity_radps) + r.current_a**2 * r_ohm) * h
                tq += r.torque_nm * h
            side = "i" if leg in inner else "o"
            acc["p" + side] += e / (t1 - t0)
            acc["t" + side] += tq / (t1 - t0)
        out[tr["trial"]] = acc
    return out


def test_raw_power_equals_direct_computation():
    design = ExperimentDesign((0.5, 0.9), (0.0, 0.4), turn_directions=("left", "right"), repeats=2)
    trials, samples = synthetic_raw(design=design, seed=3, sample_rate_hz=60, cycles=3)
    # 2.6 cycles logged, jittered times, shuffled rows: only the 2 whole cycles may count
    f = samples["trial"].map(trials.set_index("trial")["f_hz"])
    samples = samples[samples["time_s"] < 2.6 / f]
    rng = np.random.default_rng(0)
    samples = samples.assign(time_s=samples["time_s"] + rng.uniform(0, 2e-3, len(samples)))
    samples = samples.sample(frac=1.0, random_state=1)
    got = summarise_raw(trials, samples, 0.3)
    want = _direct_side_values(trials, samples, 0.3)
    for _, row in got.iterrows():
        w = want[row["trial"]]
        assert row["power_inner_w"] == pytest.approx(w["pi"], rel=1e-12)
        assert row["power_outer_w"] == pytest.approx(w["po"], rel=1e-12)
        assert row["torque_inner_nm"] == pytest.approx(w["ti"], rel=1e-12)
        assert row["torque_outer_nm"] == pytest.approx(w["to"], rel=1e-12)
        assert row["n_cycles"] == 2


def test_raw_constant_signals_give_closed_form():
    """tau = 2 N m, w = 3 rad/s, I = 4 A on every leg: P_side = 3 (6 + 16 R), tau_side = 6."""
    t = np.arange(0, 2.0, 0.01)
    samples = pd.concat(
        [
            pd.DataFrame(
                {"Trial_ID": "a", "t": t, "leg_id": leg, "tau": 2.0, "omega": -3.0, "i_a": 4.0}
            )
            for leg in range(1, 7)
        ]
    )
    trials = pd.DataFrame({"run": ["a"], "f": [1.0], "tg": [0.1], "v": [0.16], "rho": [8.0]})
    s = summarise_raw(trials, samples, 0.5)
    assert s["power_inner_w"][0] == pytest.approx(3 * (6 + 16 * 0.5), rel=1e-12)
    assert s["torque_outer_nm"][0] == pytest.approx(6.0, rel=1e-12)


def _raw_pair():
    return synthetic_raw(
        design=ExperimentDesign((0.5, 0.7), (0.0, 0.2)),
        seed=0,
        sample_rate_hz=40,
        cycles=1,
        noise=NoiseSpec.none(),
    )


@pytest.mark.parametrize(
    ("mutate", "match"),
    [
        (lambda t, s: (t, s[s["leg"] != 4]), "trial '0' has no samples for leg 4"),
        (lambda t, s: (t, s[s["trial"] != 1]), "no samples for trial '1' listed"),
        (lambda t, s: (t[t["trial"] != 1], s), "samples for trial '1', which the trials"),
        (lambda t, s: (t, s.assign(leg=s["leg"].replace(6, 7))), "leg=7 in row"),
        (lambda t, s: (t, s[s["time_s"] < 1.0]), "less than one gait cycle"),
        (lambda t, s: (t, pd.concat([s, s.iloc[:1]])), "strictly increasing time_s"),
        (
            lambda t, s: (t, s.drop(columns="current_a")),
            "samples table is missing column 'current_a'",
        ),
        (lambda t, s: (t.drop(columns="trial"), s), "trials table is missing column 'trial'"),
        (lambda t, s: (t, s.assign(torque_nm=np.nan)), "torque_nm is missing or not finite"),
        (lambda t, s: (pd.concat([t, t.iloc[:1]]), s), "trial '0' appears more than once"),
        (lambda t, s: (t, s[(s["time_s"] < 0.5) | (s["time_s"] > 0.8)]), "has a gap in time_s"),
    ],
)
def test_bad_raw_inputs(mutate, match):
    trials, samples = mutate(*_raw_pair())
    with pytest.raises(DataError, match=match):
        summarise_raw(trials, samples, 0.3)


def test_bad_resistance():
    with pytest.raises(DataError, match="resistance_ohm=-1"):
        summarise_raw(*_raw_pair(), -1.0)
