"""Corrupt or hand-edited model files give one error line naming the file, never a traceback."""

from __future__ import annotations

import copy
import json

import pytest

from locopower.xrl.model import published_model


def _edit(d, path, value):
    node = d
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value


@pytest.mark.parametrize(
    ("path", "value", "needle"),
    [
        (("power", "inner", "a", "A"), "abc", "power.inner.a.A='abc' is not a number"),
        (("power", "speed_range_mps"), [0.1], "malformed model"),
        (("power", "speed_range_mps"), "fast", "power.speed_range_mps='fast' is not a number"),
        (("kinematics", "speed_per_hz"), "x", "kinematics.speed_per_hz='x' is not a number"),
        (("power", "inner"), [1, 2], "malformed model"),
        (("torque",), {"inner": 5}, "ExpCurve needs keys A, B, C"),
        (("format_version",), "two", "format_version='two' is not a number"),
    ],
)
def test_corrupt_model_file(user_error, tmp_path, path, value, needle):
    d = copy.deepcopy(published_model().to_dict())
    _edit(d, path, value)
    f = tmp_path / "model.json"
    f.write_text(json.dumps(d))
    user_error(
        ["power", "--model", f, "--speed-mps", "0.1", "--turn-radius-m", "2", "--json"],
        "model.json",
        needle,
    )


def test_json_that_is_not_an_object(user_error, tmp_path):
    f = tmp_path / "list.json"
    f.write_text("[1, 2, 3]")
    user_error(
        ["power", "--model", f, "--speed-mps", "0.1", "--turn-radius-m", "2"],
        "holds a JSON list, not an object",
    )


def test_binary_model_file_in_plan(user_error, tmp_path):
    f = tmp_path / "map.png"
    f.write_bytes(b"\x89PNG\r\n\x1a\n\x00binary")
    user_error(["plan", "E", "--model", f, "--json"], "map.png", "is binary")


def test_valid_model_file_still_loads(run_cli, tmp_path):
    f = tmp_path / "model.json"
    published_model().save(f)
    code, out, _ = run_cli(
        "power", "--model", f, "--speed-mps", "0.1", "--turn-radius-m", "2", "--json"
    )
    assert code == 0
    assert json.loads(out)[0]["power_total_w"] > 0
