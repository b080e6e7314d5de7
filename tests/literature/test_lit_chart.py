"""Chart data (every row, its placement), the limiting line, and the drawn figure."""

from __future__ import annotations

import csv

import numpy as np
import pandas as pd
import pytest

from locopower.literature import (
    GVK_A_S_PER_M,
    OWN_GROUP,
    chart_data,
    limiting_line,
    literature_csv_path,
    plot_chart,
)

OWN = [
    {"name": "skating optimum", "speed_m_s": 0.3, "specific_resistance": 0.05,
     "power_basis": "mechanical (wheel contacts)"},
    {"name": "crawl gait", "speed_m_s": 0.05, "specific_resistance": 3.0,
     "power_basis": "electrical actuators"},
]  # fmt: skip


def _raw():
    with literature_csv_path().open(newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def test_limiting_line_matches_hand_computation():
    # 10 m/s = 10 / 0.44704 mph = 22.369 mph; 1.75e-4 per mph * 22.369 mph = 3.9146e-3
    mph = 10.0 / 0.44704
    assert limiting_line(10.0) == pytest.approx(1.75e-4 * mph, rel=1e-12)
    assert limiting_line(10.0) == pytest.approx(3.9146e-3, rel=1e-4)
    assert GVK_A_S_PER_M == pytest.approx(3.9e-4, rel=0.01)  # the spec's rounded value
    with pytest.raises(ValueError):
        limiting_line(0.0)


def test_chart_data_places_every_literature_row():
    raw = _raw()
    with_speed = {i for i, r in enumerate(raw) if r["speed_m_s"] and r["specific_resistance"]}
    no_speed = {i for i, r in enumerate(raw) if not r["speed_m_s"] and r["specific_resistance"]}
    no_eps = {i for i, r in enumerate(raw) if not r["specific_resistance"]}
    d = chart_data()
    assert len(d) == len(raw)
    assert list(d["name"]) == [r["name"] for r in raw]
    assert set(np.flatnonzero(d["placement"] == "point")) == with_speed
    assert set(np.flatnonzero(d["placement"] == "edge")) == no_speed
    assert set(np.flatnonzero(d["placement"] == "omitted")) == no_eps
    assert list(d["has_speed"]) == [bool(r["speed_m_s"]) for r in raw]
    assert len(no_speed) == 7 and len(no_eps) == 3  # as the table stands
    pts = d[d["placement"] == "point"]
    assert np.allclose(pts["limit_specific_resistance"], GVK_A_S_PER_M * pts["speed_m_s"])

    omit = chart_data(no_speed="omit")
    assert set(np.flatnonzero(omit["placement"] == "omitted")) == no_speed | no_eps
    assert set(np.flatnonzero(omit["placement"] == "point")) == with_speed


def test_own_and_user_rows_keep_their_power_basis(tmp_path):
    p = tmp_path / "mine.csv"
    p.write_text(
        "name,speed_m_s,specific_resistance,power_basis,status\n"
        "MyBot,0.8,0.6,electrical total (battery),measured\nMyBot idle,,0.9,mechanical,\n"
    )
    d = chart_data(own=OWN, user=p)
    own = d[d["group"] == OWN_GROUP]
    assert list(own["name"]) == ["skating optimum", "crawl gait"]
    assert list(own["basis_category"]) == ["mechanical", "electrical actuators"]
    assert set(own["status"]) == {"simulated"}
    user = d[d["group"] == "user"]
    assert list(user["power_basis"]) == ["electrical total (battery)", "mechanical"]
    assert list(user["placement"]) == ["point", "edge"]
    assert list(user["status"]) == ["measured", "stated"]
    # the own points can also come as a DataFrame carrying their own group label
    d2 = chart_data(own=pd.DataFrame(OWN).assign(group=OWN_GROUP), literature=False)
    assert len(d2) == 2 and set(d2["group"]) == {OWN_GROUP}


def test_plot_chart_draws_each_point_and_names_the_others():
    d = chart_data(own=OWN)
    ax = plot_chart(d)
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    markers = [ln for ln in ax.lines if ln.get_marker() not in ("None", None, "")]
    assert len(markers) == int((d["placement"] == "point").sum())
    xy = sorted((float(ln.get_xdata()[0]), float(ln.get_ydata()[0])) for ln in markers)
    pts = d[d["placement"] == "point"]
    assert xy == sorted(zip(pts["speed_m_s"], pts["specific_resistance"], strict=True))
    texts = [t.get_text() for t in ax.texts]
    note = next(t for t in texts if t.startswith("Marks on the right spine"))
    for name in d.loc[d["placement"] != "point", "name"]:
        assert name.split(" (")[0] in note
    # every distinct point name is labelled exactly once (iSprawl's two speeds share a label)
    labels = [t for t in texts if not t.startswith(("Marks", "Left"))]
    point_names = set(pts["name"])
    for name in point_names:
        assert sum(t.removesuffix(" (bound)") == name for t in labels) == 1
    ax.figure.canvas.draw()
    import matplotlib.pyplot as plt

    plt.close(ax.figure)


def test_plot_chart_rejects_foreign_frames():
    with pytest.raises(ValueError, match="chart_data"):
        plot_chart(pd.DataFrame({"x": [1]}))
