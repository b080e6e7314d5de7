"""Terrain sections, surface images and the mode table reader: lookups and clear errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from locopower.errors import ConfigError, DataError
from locopower.planning.core.terrain import SurfaceMap
from locopower.planning.core.world import Polygon
from locopower.planning.models.mode_table import ModeTable
from locopower.planning.scenarios.loading import load_scenario, scenario_from_dict


def test_shipped_table_follows_the_contract():
    t = ModeTable.load()
    assert {"vinyl", "low_carpet", "rough"} <= set(t.surface_names)
    assert t.basal_power_w > 0 and t.mass_kg > 0
    for s in t.surface_names:  # one skate row per surface, several walk rows
        assert sum(r.surface == s and r.mode == "skate" for r in t.rows) == 1
        assert sum(r.surface == s and r.mode == "walk" for r in t.rows) >= 2
    assert t.operating_point("rough", "skate") is None  # ground that cannot be skated
    assert t.reason("rough", "skate")
    for r in t.rows:  # cost_of_transport = power_w / (m g v)
        if r.feasible:
            assert r.cost_of_transport == pytest.approx(
                r.power_w / (t.mass_kg * t.g_mps2 * r.speed_mps), rel=1e-3
            )


def test_walk_operating_point_choices(table_csv):
    t = ModeTable.load(table_csv)
    # smooth: 0.05 m/s at 30 W (1600 J/m with 50 W basal) or 0.10 m/s at 40 W (900 J/m)
    assert t.operating_point("smooth", "walk").speed_mps == 0.10
    assert t.operating_point("smooth", "walk", "slowest").speed_mps == 0.05
    op = t.operating_point("gravel", "walk", "fastest")  # the faster row is infeasible
    assert (op.speed_mps, op.total_power_w, op.energy_per_metre_j) == (0.08, 100.0, 1250.0)
    assert t.provisional and t.note == "test fixture"


def test_table_errors_are_clear(tmp_path, table_csv):
    with pytest.raises(ConfigError, match="does not exist"):
        ModeTable.load(tmp_path / "nope.csv")
    lone = tmp_path / "lone.csv"
    lone.write_text(table_csv.read_text())
    with pytest.raises(ConfigError, match=r"no sidecar lone\.json"):
        ModeTable.load(lone)
    bad = tmp_path / "bad.csv"
    bad.write_text(table_csv.read_text().replace("smooth,skate,true,0.25", "smooth,skate,true,x"))
    bad.with_suffix(".json").write_text(table_csv.with_suffix(".json").read_text())
    with pytest.raises(DataError, match="speed_mps='x' is not a number"):
        ModeTable.load(bad)
    noskate = tmp_path / "noskate.csv"
    lines = [ln for ln in table_csv.read_text().splitlines() if not ln.startswith("carpet,skate")]
    noskate.write_text("\n".join(lines) + "\n")
    noskate.with_suffix(".json").write_text(json.dumps({"mass_kg": 40, "basal_power_w": 50}))
    with pytest.raises(DataError, match="'carpet' has no 'skate' row"):
        ModeTable.load(noskate)


def test_surface_map_order_default_image_polygons():
    names = ("a", "b", "c")
    tri = Polygon(((0.0, 0.0), (2.0, 0.0), (0.0, 2.0)))
    box = Polygon(((0.5, 0.5), (3.0, 0.5), (3.0, 1.0), (0.5, 1.0)))
    m = SurfaceMap(names, "a", regions=(("b", tri), ("c", box)))
    pts = np.array([[0.2, 0.2], [1.9, 1.9], [0.6, 0.7], [2.5, 0.7], [5.0, 5.0]])
    assert m.surfaces_at(pts) == ["b", "a", "c", "c", "a"]  # the later polygon on top
    with pytest.raises(ConfigError, match="unknown; the surfaces are a, b, c"):
        SurfaceMap(names, "z")


def _image_scenario(make_corridor, tmp_path, legend, suffix=".png", origin=(0.0, -1.0)):
    from PIL import Image

    px = np.full((4, 18), 255, dtype=np.uint8)  # 0.5 m pixels over x 0..9, y -1..1
    px[:, 8:10] = 0  # black columns: x 4..5 m
    path = tmp_path / f"floor{suffix}"
    Image.fromarray(px, mode="L").save(path)
    data = make_corridor(start_mode=1)
    data["terrain"] = {
        "default": "smooth",
        "image": {"file": path.name, "metres_per_pixel": 0.5, "origin_m": list(origin),
                  "legend": legend},
    }  # fmt: skip
    return scenario_from_dict(data, base_dir=tmp_path)


@pytest.mark.parametrize("suffix", [".png", ".pgm"])
def test_surface_image_with_a_legend(make_corridor, tmp_path, suffix):
    scen = _image_scenario(make_corridor, tmp_path, {"#ffffff": "smooth", 0: "gravel"}, suffix)
    got = scen.model.terrain.surfaces_at(np.array([[3.9, 0.0], [4.1, 0.0], [5.1, 0.0]]))
    assert got == ["smooth", "gravel", "smooth"]
    with pytest.raises(ConfigError, match=r"colour #000000, which is not in the legend"):
        _image_scenario(make_corridor, tmp_path, {"#ffffff": "smooth"}, suffix)
    with pytest.raises(ConfigError, match="entirely outside the world bounds"):
        _image_scenario(make_corridor, tmp_path, {"#ffffff": "smooth", 0: "gravel"}, suffix,
                        origin=(50.0, 0.0))  # fmt: skip
    with pytest.raises(ConfigError, match="'ice' is not a surface"):
        _image_scenario(make_corridor, tmp_path, {"#ffffff": "ice"}, suffix)


def test_scenario_terrain_errors(make_corridor, tmp_path):
    def err(data, match):
        with pytest.raises(ConfigError, match=match):
            scenario_from_dict(data)

    d = make_corridor(regions=[{"surface": "ice", "rect": [1, 2, -1, 1]}])
    err(d, r"'ice' is not a surface of the robot's mode table.*smooth, carpet, gravel")
    d = make_corridor(regions=[{"surface": "carpet", "rect": [1, 20, -1, 1]}])
    err(d, r"vertex \(20, -1\) outside the world bounds")
    d = make_corridor(regions=[{"surface": "carpet", "rect": [2, 1, -1, 1]}])
    err(d, "min < max")
    d = make_corridor(regions=[{"surface": "carpet"}])
    err(d, "exactly one of 'polygon' or 'rect'")
    d = make_corridor()
    d["terrain"]["defualt"] = "smooth"
    err(d, "did you mean 'default'")
    d = make_corridor(regions=[{"surface": "gravel", "rect": [0, 1, -1, 1]}], start_mode=1)
    err(d, r"cannot skate on 'gravel'.*no steady state")
    d = make_corridor(battery={"capacity_wh": 1.0})
    d["stations"] = [{"name": "S", "xy_m": [2.0, 0.0]}]
    err(d, "'stations' .* need robot model xrl")
    d = make_corridor()
    d["robot"]["modes"] = ["fly"]
    err(d, "'robot.modes'")
    d = make_corridor()
    d["robot"] = {"model": "unicycle"}
    d["start"] = [0.5, 0.0, 0.0]
    d["samples"] = {"grid": [[0.5], [0.0]], "duration_s": 1.0}
    d["planner"]["resolution"] = [0.2, 0.2, 0.4]
    d["cost"] = "distance"
    err(d, "'terrain' .* needs a robot with locomotion modes")


def test_scenario_f_loads_with_the_shipped_table():
    scen = load_scenario("F")
    assert scen.model_name == "legwheel" and scen.battery is not None
    names = {n for n, _ in scen.model.terrain.regions}
    assert {"low_carpet", "rough"} <= names and scen.model.terrain.default == "vinyl"


def _drawn_one_by_one(m: SurfaceMap, pts: np.ndarray) -> np.ndarray:
    """Oracle: the default, then each region painted in order with its own polygon test."""
    out = np.full(len(pts), m.names.index(m.default))
    for name, poly in m.regions:
        out[poly.contains_or_near(pts, 0.0)] = m.names.index(name)
    return out


def test_surface_lookup_equals_painting_the_regions_in_order():
    """Overlapping boxes, a triangle over them and an L shape (non-convex), random points:
    the vectorised lookup gives the region drawn last, as painting them one by one does."""
    names = ("a", "b", "c", "d")
    regions = (
        ("b", Polygon(((0, 0), (4, 0), (4, 4), (0, 4)))),
        ("c", Polygon(((2, 2), (6, 2), (6, 6), (2, 6)))),
        ("d", Polygon(((1, 1), (5, 1), (3, 5)))),
        ("b", Polygon(((4, 4), (7, 4), (7, 5), (5, 5), (5, 7), (4, 7)))),
    )
    m = SurfaceMap(names, "a", regions=regions)
    pts = np.random.default_rng(5).uniform(-1, 8, size=(5000, 2))
    expected = _drawn_one_by_one(m, pts)
    assert len(set(expected.tolist())) == 4  # every surface shows up somewhere
    np.testing.assert_array_equal(m.surface_index(pts), expected)
    for k in (0, 1, 7):  # small batches, as the leg-wheel propagation asks
        np.testing.assert_array_equal(m.surface_index(pts[:k]), expected[:k])


def test_surface_lookup_of_boxes_only_equals_painting_them_in_order():
    """Rect regions only (the one-pass test of all boxes): overlapping boxes, one inside
    another and one drawn twice, random points and points on their corners and edges: the
    box drawn last wins, as painting them one by one with the closed box test does; NaN
    positions get the default."""
    names = ("a", "b", "c", "d")
    rects = [("b", (0, 4, 0, 4)), ("c", (2, 6, 2, 6)), ("d", (1, 2, 1, 5)), ("b", (3, 3.5, 0, 7))]
    regions = tuple(
        (n, Polygon(((x0, y0), (x1, y0), (x1, y1), (x0, y1)))) for n, (x0, x1, y0, y1) in rects
    )
    m = SurfaceMap(names, "a", regions=regions)
    assert m._boxes is not None
    rng = np.random.default_rng(11)
    corners = np.array(
        [(x, y) for _, (x0, x1, y0, y1) in rects for x in (x0, x1) for y in (y0, y1)]
    )
    pts = np.vstack([rng.uniform(-1, 8, size=(4000, 2)), corners, [[np.nan, 1.0]]])

    def closed_boxes(p):
        out = np.full(len(p), 0)
        for n, (x0, x1, y0, y1) in rects:
            inside = (p[:, 0] >= x0) & (p[:, 0] <= x1) & (p[:, 1] >= y0) & (p[:, 1] <= y1)
            out[inside] = names.index(n)
        return out

    expected = closed_boxes(pts)
    assert len(set(expected.tolist())) == 4 and expected[-1] == 0
    np.testing.assert_array_equal(m.surface_index(pts), expected)
    np.testing.assert_array_equal(m.surface_index(pts[:4000]), _drawn_one_by_one(m, pts[:4000]))
    for k in (0, 1, 7):
        np.testing.assert_array_equal(m.surface_index(pts[:k]), expected[:k])
    extra = np.array([[np.inf, 1.0], [1.0, -np.inf], [np.nan, np.nan], [1.0, np.nan]])
    for x, y in np.vstack([pts[::50], corners, extra]):  # the one-point look-up: the same
        assert m.surface_at(float(x), float(y)) == int(m.surface_index(np.array([[x, y]]))[0])
    mixed = SurfaceMap(names, "a", regions=(*regions, ("d", Polygon(((1, 1), (5, 1), (3, 5))))))
    assert mixed._boxes is None  # (a triangle: region by region)
    assert [mixed.surface_at(float(x), float(y)) for x, y in pts[:300]] == _drawn_one_by_one(
        mixed, pts[:300]
    ).tolist()
