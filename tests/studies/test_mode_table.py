"""The mode table (studies/mode_table.py): search, rows, files, the shipped table, the CLI.

Fast tests use one coarse point per surface, no refinement and one crawl speed (a handful of
short MuJoCo runs); the search itself is tested on closed-form objectives. The full table is
rebuilt only under ``-m slow``.
"""

from __future__ import annotations

import concurrent.futures as cf
import itertools
import json
import math
import threading

import numpy as np
import pandas as pd
import pytest

from locopower.energetics import STANDARD_GRAVITY_MPS2
from locopower.errors import ConfigError
from locopower.sim import gait_table
from locopower.sim.params import SimParams
from locopower.sim.robot import builtin_robot
from locopower.sim.surfaces import SURFACES, Surface, get_surface
from locopower.studies import mode_table as mode_table_module
from locopower.studies.mode_table import ModeTableConfig, build_mode_table
from locopower.studies.mode_table_result import (
    COLUMNS,
    read_mode_table,
    shipped_mode_table,
    skate_row,
)
from locopower.studies.mode_table_search import GAIT_NAMES, SkateSearch

BOUNDS = {
    "d0_m": (0.0, 0.08),
    "theta0_rad": (0.0, 0.4),
    "omega_radps": (0.5, 4 * math.pi),
    "phi_rad": (-math.pi, math.pi),
}


# -- surfaces and configuration ----------------------------------------------------------------


def test_builtin_surfaces_hold_the_spec_vinyl_and_rougher_floors():
    v = get_surface("vinyl")
    assert (v.rolling_resistance, v.lateral_friction) == (0.0264, 0.417)
    assert get_surface("low_carpet").rolling_resistance > 2 * v.rolling_resistance
    rough = get_surface("rough")
    # the quasi-static propulsion condition |theta| > atan(mu_t / mu_n) cannot be met within
    # the 0.4 rad steering range: rough ground must come out unskateable
    assert math.atan(rough.rolling_resistance / rough.lateral_friction) > BOUNDS["theta0_rad"][1]
    assert set(SURFACES) >= {"vinyl", "low_carpet", "rough"}


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"name": "x", "rolling_resistance": -0.1, "lateral_friction": 0.4}, "rolling_resistance"),
        ({"name": "x", "rolling_resistance": 0.1, "lateral_friction": 0.0}, "lateral_friction"),
        ({"name": "", "rolling_resistance": 0.1, "lateral_friction": 0.4}, "name"),
    ],
)
def test_bad_surface_is_refused(kwargs, needle):
    with pytest.raises(ConfigError, match=needle):
        Surface(**kwargs)


def test_unknown_surface_names_the_choices():
    with pytest.raises(ConfigError, match="low_carpet"):
        get_surface("grass")


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"surfaces": ()}, "surfaces"),
        ({"surfaces": ("vinyl", "vinyl")}, "repeats"),
        ({"walk_speeds_mps": (0.5,)}, "validity range"),
        ({"max_skate_evals": 2}, "max_skate_evals"),
        ({"basal_power_w": -1.0}, "basal_power_w"),
        ({"refine_steps": {"speed": 1.0}}, "unknown"),
        ({"negative_power": "burn"}, "negative_power"),
    ],
)
def test_bad_config_is_refused(kwargs, needle):
    with pytest.raises(ConfigError, match=needle):
        ModeTableConfig(**kwargs)


# -- the search on closed-form objectives ------------------------------------------------------

CENTRE = {"d0_m": 0.071, "theta0_rad": 0.183, "omega_radps": 5.3, "phi_rad": 1.41}
SCALE = {"d0_m": 0.01, "theta0_rad": 0.05, "omega_radps": 1.5, "phi_rad": 0.4}


def bowl_j_per_m(p):
    """A separable convex energy per metre [J/m] with its minimum at CENTRE."""
    return 150.0 + sum(((p[k] - CENTRE[k]) / SCALE[k]) ** 2 for k in GAIT_NAMES)


def fake_run(p, basal_w):
    """A run whose (P + basal) / v is ``bowl_j_per_m``: speed 1.5 m/s."""
    v = 1.5
    return {
        "status": "ok",
        "metrics": {"speed_mps": v, "power_e_w": bowl_j_per_m(p) * v - basal_w,
                    "steady_state": True},
        "error": "",
    }  # fmt: skip


def drive(search, run):
    for p in search.coarse():
        search.record(p, run(p), "coarse grid")
    while batch := search.next_batch():
        for p in batch:
            search.record(p, run(p), "compass")
        search.after_batch()
    return search


def test_compass_search_ends_no_worse_than_every_neighbour_brute_force():
    cfg = ModeTableConfig(refine_halvings=2, max_skate_evals=400)
    s = drive(SkateSearch("vinyl", cfg, BOUNDS), lambda p: fake_run(p, cfg.basal_power_w))
    assert s.done and s.converged, s.message
    best = s.best["point"]
    # the objective includes the basal power: it is the bowl itself
    assert s.best["objective_j_per_m"] == pytest.approx(bowl_j_per_m(best), rel=1e-12)
    # brute force on the final lattice, +-2 steps per parameter (5^4 points): for a separable
    # convex objective a coordinate-wise local minimum of the lattice is its minimum
    offsets = itertools.product(range(-2, 3), repeat=len(GAIT_NAMES))
    values = []
    for off in offsets:
        p = {k: best[k] + o * s.steps[k] for k, o in zip(GAIT_NAMES, off, strict=True)}
        if all(BOUNDS[k][0] <= p[k] <= BOUNDS[k][1] for k in GAIT_NAMES):
            values.append(bowl_j_per_m(p))
    assert len(values) == 5**4
    assert bowl_j_per_m(best) <= min(values) + 1e-12
    # and it is within one final step of the true minimum along each parameter
    for k in GAIT_NAMES:
        assert abs(best[k] - CENTRE[k]) <= s.steps[k] / 2 + 1e-12, k


def test_search_respects_the_bounds_and_the_budget():
    cfg = ModeTableConfig(coarse_d0_m=(0.08,), refine_halvings=5, max_skate_evals=15)
    far = dict(CENTRE, d0_m=0.2)  # the minimum lies beyond the 0.08 m workspace

    def run(p):
        assert all(BOUNDS[k][0] - 1e-12 <= p[k] <= BOUNDS[k][1] + 1e-12 for k in GAIT_NAMES)
        v = 1.0
        e = 150 + sum(((p[k] - far[k]) / SCALE[k]) ** 2 for k in GAIT_NAMES)
        m = {"speed_mps": v, "power_e_w": e - 82.0, "steady_state": True}
        return {"status": "ok", "error": "", "metrics": m}

    s = drive(SkateSearch("vinyl", cfg, BOUNDS), run)
    assert len(s.seen) <= 15
    assert not s.converged and "max_skate_evals=15" in s.message
    assert s.best["point"]["d0_m"] == pytest.approx(0.08)


def test_no_propulsion_anywhere_is_an_infeasible_row_with_the_reason():
    cfg = ModeTableConfig(coarse_d0_m=(0.08,), max_skate_evals=9)

    def run(p):
        m = {"speed_mps": 0.0004, "power_e_w": 300.0, "steady_state": False}
        return {"status": "ok", "error": "", "metrics": m}

    s = drive(SkateSearch("rough", cfg, BOUNDS), run)
    row = skate_row("rough", s, mass_kg=37.6, cfg=cfg)
    assert row["feasible"] is False and math.isnan(row["speed_mps"])
    assert row["reason"].startswith(
        "no steady state in any of the 9 gaits tried: 9 had no propulsion (speed < 0.01 m/s)"
    )


def test_when_every_gait_fails_the_reason_says_so_without_zero_counts():
    # the report once printed "no propulsion in 0 of 18 gaits" when all 18 had tipped over
    from locopower.studies.mode_table_result import skate_reason

    rows = [{"status": "error", "error": "tipped over at t = 1.2 s", "metrics": {}}] * 18
    reason = skate_reason(rows, 0.01)
    assert reason.startswith("no steady state in any of the 18 gaits tried: 18 failed")
    assert "tipped over" in reason and " 0 " not in reason


# -- a tiny build on MuJoCo --------------------------------------------------------------------


@pytest.fixture(scope="module")
def tiny():
    """vinyl and rough, one coarse gait, no refinement, one crawl speed, serial."""
    cfg = ModeTableConfig(
        surfaces=("vinyl", "rough"),
        coarse_d0_m=(0.08,),
        coarse_theta0_rad=(0.15,),
        coarse_omega_radps=(2 * math.pi,),
        refine_steps={},
        max_skate_evals=1,
        walk_speeds_mps=(0.12,),
    )
    return build_mode_table(cfg, workers=1)


def test_tiny_table_has_the_contract_schema(tiny):
    df = tiny.to_dataframe()
    assert tuple(df.columns) == COLUMNS
    assert list(zip(df["surface"], df["mode"], strict=True)) == [
        ("vinyl", "skate"), ("vinyl", "walk"), ("rough", "skate"), ("rough", "walk")]  # fmt: skip
    meta = tiny.meta
    for k in ("schema_version", "locopower_version", "created_utc", "provisional", "mass_kg",
              "basal_power_w", "g_mps2", "surfaces", "sim_params", "settings"):  # fmt: skip
        assert k in meta, k
    assert meta["basal_power_w"] == 82.0 and meta["provisional"] is False
    rough = get_surface("rough")
    assert meta["surfaces"]["rough"]["rolling_resistance"] == rough.rolling_resistance


#: The test's own constants (not the table's meta, from which the rows were computed): the
#: spec's total mass (roller-walker.md section 1) and standard gravity.
MASS_SPEC_KG = 37.6
G_STANDARD_MPS2 = 9.80665


def test_cost_of_transport_identity(tiny):
    """cost_of_transport = P / (m g v) with the spec's mass and standard gravity written here;
    the meta must state the same values."""
    meta = tiny.meta
    df = tiny.to_dataframe()
    ok = df[df["feasible"]]
    assert len(ok) >= 3
    cot = ok["power_w"] / (MASS_SPEC_KG * G_STANDARD_MPS2 * ok["speed_mps"])
    assert ok["cost_of_transport"].to_numpy() == pytest.approx(cot.to_numpy(), rel=1e-9)
    assert meta["g_mps2"] == STANDARD_GRAVITY_MPS2 == G_STANDARD_MPS2
    assert meta["mass_kg"] == pytest.approx(MASS_SPEC_KG, rel=1e-12)


def test_skate_and_walk_rows_equal_a_direct_simulation(tiny):
    """The rows equal a direct simulation of the same point (same machine, same process,
    deterministic: to 1e-9, summation order being the only freedom), and the skate row's cost
    of transport equals a second method: the direct run's electrical energy over its
    averaging window (trapezoidal integral of the sampled power) divided by m g times the
    distance the body covered, with the test's own mass and g. Tolerance 0.2 %: the
    trapezoid against the code's sample mean over the same whole gait periods (measured
    ~0.01 %); adding the basal power (82 W), or any other power level, is off by > 10 %."""
    from locopower.sim.api import default_duration_s, run_crawl_point
    from locopower.sim.skating import simulate_skating

    row = tiny.row("vinyl", "skate")
    assert row["feasible"]
    gait = [row[k] for k in GAIT_NAMES]
    res = simulate_skating(
        *gait, duration_s=default_duration_s(row["omega_radps"]),
        mu_t=get_surface("vinyl").rolling_resistance,
    )  # fmt: skip
    direct = res.metrics
    assert row["speed_mps"] == pytest.approx(direct["speed_mps"], rel=1e-9)
    assert row["power_w"] == pytest.approx(direct["power_e_w"], rel=1e-9)
    t, win = res.t_s, res.window
    inside = (t >= win.start_s) & (t <= win.end_s)
    energy_j = np.trapezoid(res.series["power_e_w"][inside], t[inside])
    x0, x1 = np.interp([t[inside][0], t[inside][-1]], t, res.series["x_m"])
    cot = energy_j / (MASS_SPEC_KG * G_STANDARD_MPS2 * (x1 - x0))
    assert row["cost_of_transport"] == pytest.approx(cot, rel=2e-3)
    walk = tiny.row("vinyl", "walk")
    crawl = run_crawl_point({"speed_mps": 0.12}, surface="vinyl")
    assert walk["power_w"] == pytest.approx(crawl["power_e_w"], rel=1e-9)
    assert walk["crawl_period_s"] == pytest.approx(crawl["period_s"], rel=1e-12)
    assert walk["cost_of_transport"] == pytest.approx(
        crawl["power_e_w"] / (MASS_SPEC_KG * G_STANDARD_MPS2 * walk["speed_mps"]), rel=1e-9
    )


def test_rough_ground_cannot_be_skated_and_says_why(tiny):
    row = tiny.row("rough", "skate")
    assert row["feasible"] is False
    assert row["reason"].startswith("no steady state")
    assert all(math.isnan(row[k]) for k in ("speed_mps", "power_w", "cost_of_transport"))
    assert tiny.row("rough", "walk")["feasible"]  # walking still works there


def test_files_round_trip(tiny, tmp_path):
    paths = tiny.write(tmp_path, parquet=True)
    assert [p.name for p in paths] == ["mode_table.csv", "mode_table.json", "mode_table.parquet"]
    text = (tmp_path / "mode_table.csv").read_text().splitlines()
    assert text[0] == ",".join(COLUMNS)
    assert {ln.split(",")[2] for ln in text[1:]} == {"true", "false"}
    back = read_mode_table(tmp_path / "mode_table.csv")
    pd.testing.assert_frame_equal(back.to_dataframe(), tiny.to_dataframe())
    pq = read_mode_table(tmp_path / "mode_table.parquet")
    pd.testing.assert_frame_equal(pq.to_dataframe(), tiny.to_dataframe())
    assert json.loads((tmp_path / "mode_table.json").read_text())["schema_version"] == 1


def test_plot_draws_every_feasible_point(tiny):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ax = tiny.plot()
    n_points = sum(len(ln.get_xdata()) for ln in ax.get_lines())
    assert n_points == 2 * int(tiny.to_dataframe()["feasible"].sum())  # with and without basal
    assert "rough" in ax.get_title()
    plt.close(ax.figure)


def test_missing_table_file_is_a_clear_error(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        read_mode_table(tmp_path / "mode_table.csv")


# -- the shipped table -------------------------------------------------------------------------


def test_shipped_table_follows_the_contract():
    t = shipped_mode_table()
    df = t.to_dataframe()
    assert tuple(df.columns) == COLUMNS
    assert set(df["surface"]) >= {"vinyl", "low_carpet", "rough"}
    skate = df[df["mode"] == "skate"]
    assert skate["surface"].is_unique and set(skate["surface"]) == set(df["surface"])
    assert df[(df["mode"] == "walk")].groupby("surface").size().min() >= 3
    by = skate.set_index("surface")
    assert by.loc["vinyl", "feasible"] and by.loc["low_carpet", "feasible"]
    assert not by.loc["rough", "feasible"] and by.loc["rough", "reason"]
    ok = df[df["feasible"]]
    cot = ok["power_w"] / (t.meta["mass_kg"] * t.meta["g_mps2"] * ok["speed_mps"])
    assert ok["cost_of_transport"].to_numpy() == pytest.approx(cot.to_numpy(), rel=1e-9)
    assert (df[~df["feasible"]]["reason"] != "").all()
    assert (df[df["feasible"]]["reason"] == "").all()
    # higher rolling resistance costs energy: carpet skating is dearer per metre than vinyl
    e = (by["power_w"] + t.basal_power_w) / by["speed_mps"]
    assert e["low_carpet"] > e["vinyl"]
    # built at the current calibrated defaults (a recalibration must regenerate the table)
    from locopower.sim.robot import builtin_robot

    current = SimParams().for_robot(builtin_robot()).to_dict()  # the robot file's drive values
    assert {k: current.get(k) for k in t.meta["sim_params"]} == t.meta["sim_params"]


# -- the CLI -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--surfaces", "vinyl,grass"], "grass"),
        (["--surfaces", ","], "--surfaces"),
        (["--walk-speeds-mps", "0.5"], "0.01, 0.12"),
        (["--walk-speeds-mps", "fast"], "--walk-speeds-mps"),
        (["--max-skate-evals", "3"], "--max-skate-evals"),
        (["--basal-power-w", "nan"], "--basal-power-w"),
        (["--workers", "0"], "--workers"),
        (["--timestep-s", "1"], "timestep_s"),
    ],
)
def test_cli_bad_input_is_one_error_line(run_cli, tmp_path, args, needle):
    code, out, err = run_cli("mode-table", "--out", tmp_path / "o", *args)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2 and out == "" and len(lines) == 1, (code, out, err)
    assert lines[0].startswith("Error:") and needle in lines[0], lines[0]
    assert not (tmp_path / "o").exists()  # refused before any output or simulation


# -- slow: the full table ----------------------------------------------------------------------


@pytest.mark.slow
def test_shipped_table_matches_a_rebuild_at_current_defaults():
    """Rebuild with the shipped settings. Tolerance 5 %: another CPU (or a faster integration
    loop) changes MuJoCo's last bits, and a flat optimum may then pick a neighbouring gait; the
    least energy per metre and the crawl powers move far less than the gait does."""
    shipped = shipped_mode_table()
    s = shipped.meta["settings"]
    cfg = ModeTableConfig(**{k: s[k] for k in ModeTableConfig.__dataclass_fields__})
    fresh = build_mode_table(cfg)
    a = fresh.to_dataframe()
    b = shipped.to_dataframe()
    assert list(a["surface"] + a["mode"]) == list(b["surface"] + b["mode"])
    assert list(a["feasible"]) == list(b["feasible"])
    basal = shipped.basal_power_w
    ok = b["feasible"].to_numpy()
    ea = ((a["power_w"] + basal) / a["speed_mps"])[ok].to_numpy()
    eb = ((b["power_w"] + basal) / b["speed_mps"])[ok].to_numpy()
    assert ea == pytest.approx(eb, rel=0.05)


@pytest.mark.slow
def test_shipped_vinyl_gait_beats_its_neighbours_resimulated():
    """Brute-force oracle on MuJoCo: every +-1 final-step neighbour of the shipped vinyl gait,
    simulated afresh, costs at least as much per metre (0.5 % allowance for CPU differences)."""
    from locopower.sim.api import run_skating_point

    t = shipped_mode_table()
    s = t.meta["settings"]
    row = t.row("vinyl", "skate")
    best = {k: row[k] for k in GAIT_NAMES}
    e_best = (row["power_w"] + t.basal_power_w) / row["speed_mps"]
    info = s["skate_search"]["vinyl"]
    if not info["converged"]:
        pytest.skip(f"the shipped vinyl search stopped on its budget: {info['message']}")
    halvings = s["refine_halvings"]
    for k, step in s["refine_steps"].items():
        step = step / 2**halvings
        for sign in (1, -1):
            p = dict(best, **{k: best[k] + sign * step})
            if not BOUNDS[k][0] <= p[k] <= BOUNDS[k][1] or step == 0:
                continue
            r = run_skating_point(p, surface="vinyl")
            if r["steady_state"] and r["speed_mps"] >= 0.01:
                e = (r["power_e_w"] + t.basal_power_w) / r["speed_mps"]
                assert e >= e_best * 0.995, (k, sign, e, e_best)


@pytest.mark.slow
def test_cli_quick_json(run_cli, tmp_path):
    code, out, err = run_cli(
        "mode-table", "--quick", "--surfaces", "vinyl", "--out", tmp_path, "--json"
    )
    assert code == 0, err
    doc = json.loads(out)
    assert doc["rows"][0]["mode"] == "skate" and doc["rows"][0]["feasible"]
    assert (tmp_path / "mode_table.csv").is_file() and (tmp_path / "mode_table.png").is_file()


# -- the searches advance surface by surface -------------------------------------------------
# Each surface's next compass batch is submitted when its own batch is back, never waiting for
# the other surfaces; the rows are those of the lockstep search driven by hand (``drive``), the
# oracle.

PIPE_CFG = ModeTableConfig(surfaces=("vinyl", "low_carpet"), refine_halvings=2, max_skate_evals=60,
                      walk_speeds_mps=(0.06,))  # fmt: skip
PIPE_BOUNDS = gait_table.bounds("skating", builtin_robot())
PIPE_N_COARSE = len(SkateSearch("vinyl", PIPE_CFG, PIPE_BOUNDS).coarse())


class _Fakes:
    """Skating runs whose energy per metre is a bowl (tilted on low_carpet); low_carpet's runs
    wait until vinyl's second compass batch runs (vinyl past its coarse grid and first batch
    of at most 8), and note whether that happened within 5 s."""

    def __init__(self) -> None:
        self.vinyl_runs = 0
        self.lock = threading.Lock()
        self.vinyl_second_batch = threading.Event()
        self.waits: list[bool] = []

    def skate_function(self, surface, **_):
        tilt = {"vinyl": 0.0, "low_carpet": 40.0}[surface]

        def fn(p):
            if surface == "vinyl":
                with self.lock:
                    self.vinyl_runs += 1
                    if self.vinyl_runs > PIPE_N_COARSE + 8:
                        self.vinyl_second_batch.set()
            else:
                self.waits.append(self.vinyl_second_batch.wait(timeout=5.0))
            e = bowl_j_per_m(p) + tilt * p["theta0_rad"]
            return {"speed_mps": 1.5, "power_e_w": e * 1.5 - 82.0, "steady_state": True}

        return fn

    @staticmethod
    def walk_function(surface, **_):
        return lambda p: {"speed_mps": p["speed_mps"], "power_e_w": 100.0,
                          "steady_state": True, "period_s": 0.24 / p["speed_mps"]}  # fmt: skip


def test_each_surface_advances_alone_and_gives_the_lockstep_rows(monkeypatch):
    fakes = _Fakes()
    monkeypatch.setattr(mode_table_module, "skate_function", fakes.skate_function)
    monkeypatch.setattr(mode_table_module, "walk_function", fakes.walk_function)
    with cf.ThreadPoolExecutor(max_workers=PIPE_N_COARSE + 12) as ex:
        table = build_mode_table(PIPE_CFG, executor=ex)
    # low_carpet's coarse runs were still waiting when vinyl's second batch ran
    assert len(fakes.waits) > PIPE_N_COARSE and all(fakes.waits)
    info = table.meta["settings"]["skate_search"]
    for s in PIPE_CFG.surfaces:
        fn = fakes.skate_function(s)
        oracle = drive(
            SkateSearch(s, PIPE_CFG, PIPE_BOUNDS),
            lambda p, fn=fn: {"status": "ok", "error": "", "metrics": fn(p)},
        )
        got = [h for h in table.history if h["surface"] == s and h["mode"] == "skate"]
        assert [tuple(h[k] for k in GAIT_NAMES) for h in got] == [
            tuple(r["point"][k] for k in GAIT_NAMES) for r in oracle.seen.values()
        ]
        assert info[s]["energy_per_metre_j"] == pytest.approx(
            oracle.best["objective_j_per_m"], rel=1e-12
        )
        assert info[s]["converged"] == oracle.converged and info[s]["runs"] == len(oracle.seen)
    assert oracle.iteration >= 2  # several compass batches: the test exercises the pipeline
