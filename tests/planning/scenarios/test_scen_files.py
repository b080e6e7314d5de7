"""`plan` with unreadable or malformed scenario files: one error line naming file and place."""

from __future__ import annotations

import pytest


def test_binary_scenario_file(user_error, tmp_path):
    f = tmp_path / "map.png"
    f.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00binary")
    user_error(["plan", f, "--json"], "is binary", "map.png")


@pytest.mark.parametrize(
    ("text", "where"),
    [
        ("world: [unclosed\n  - : :\n", "line 2, column 5"),
        ("name: x\n  bad: indent\n", "line 2, column 6"),
        ('a: "unterminated\n', "line 2, column 1"),
    ],
)
def test_malformed_yaml_is_one_line_with_position(user_error, tmp_path, text, where):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    user_error(["plan", f], "bad.yaml", "not valid YAML", where)
