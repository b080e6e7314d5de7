"""``plan --heuristic``: the scenario's planner.heuristic overridden from the command line (the
field cuts the expansions behind two walls against the straight line, the same plan cost
within the grid's merging noise), and a bad value refused in one line."""

from __future__ import annotations

import json

import pytest
import yaml

WALLS = {"polygons": [[[6, 0], [6.4, 0], [6.4, 14], [6, 14]],
                      [[12, 6], [12.4, 6], [12.4, 20], [12, 20]]],
         "circles": [[3, 8, 1.0], [16, 4, 1.2], [9, 17, 0.8]]}  # fmt: skip


@pytest.fixture
def walls(tmp_path):
    path = tmp_path / "walls.yaml"
    path.write_text(yaml.safe_dump({
        "name": "walls",
        "world": {"bounds": [0, 20, 0, 20], "body_radius_m": 0.3, **WALLS},
        "robot": {"model": "xrl", "straight": "limit", "check_spacing_m": 0.15},
        "start": [1.0, 1.0, 0.0],
        "goal": {"center": [19.0, 19.0], "radius": 1.0},
        "cost": "energy",
        "samples": {"frequencies_hz": [0.5, 1.1], "turn_gains": [0.0, 0.2, 0.6],
                    "straight": True, "step_length_m": 1.0},
        "planner": {"resolution": [0.5, 0.5, "pi/8"], "max_expansions": 200000},
    }))  # fmt: skip
    return path


def test_heuristic_option_overrides_the_scenario(run_cli, walls):
    docs = {}
    for h in ("straight", "field"):
        code, out, _ = run_cli("plan", walls, "--heuristic", h, "--json")
        assert code == 0
        docs[h] = json.loads(out)
    s, f = docs["straight"], docs["field"]
    assert s["status"] == f["status"] == "found"
    assert f["expansions"] < 0.8 * s["expansions"]  # the field sees the walls
    # grid merging: neither search is exact; within 3 % of each other here
    assert f["energy_j"] == pytest.approx(s["energy_j"], rel=0.03)
    # the reported bound (the visibility graph, or past its work budget a weaker one the
    # method names) holds for both plans
    for d in (s, f):
        assert 0 < d["bound"]["bound"] <= d["energy_j"]
        how = d["bound"]["method"]
        assert "visibility-graph" in how or "work budget of" in how


def test_bad_heuristic_is_one_error_line(user_error, walls):
    user_error(["plan", walls, "--heuristic", "fast"], "--heuristic", "fast", "straight")


def test_field_heuristic_with_an_objective_without_a_model(run_cli):
    """Scenario A's distance objective (no ``model`` attribute): the field heuristic takes the
    position dimensions from the model it is built for (it raised AttributeError)."""
    code, out, err = run_cli("plan", "A", "--heuristic", "field", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["status"] == "found"
    assert doc["distance_m"] >= doc["bound"]["bound"]  # the bound holds for the field's plan
