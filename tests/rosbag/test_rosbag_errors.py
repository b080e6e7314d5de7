"""Bad bags get one clear error naming the problem and the fix (library and CLI)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from locopower.cli.main import main
from locopower.errors import ConfigError, LocopowerError
from locopower.rosbag import (
    BagError,
    BagMapping,
    load_mapping,
    read_fit_bags,
    read_measure_bag,
    topic_table,
)
from locopower.rosbag.writer import START_NS, BagWriter

CURRENT = ["motor_current=/motor_current:effort"]


def _small_bag(path, storage="mcap", names=None, stamps=None, n=40, gait=True):
    """JointState + current + odometry at 100 Hz; ``names`` replaces the joint names and
    ``stamps`` the header stamps [ns] (record times stay increasing)."""
    with BagWriter(path, storage) as bag:
        if gait:
            bag.float64("/gait/frequency_hz", START_NS, 0.5)
            bag.float64("/gait/turn_gain", START_NS, 0.1)
        for i in range(n):
            t = START_NS + i * 10_000_000
            hdr = stamps[i] if stamps is not None else t
            msg = bag.t("sensor_msgs/msg/JointState")(
                header=bag.header(hdr),
                name=names or [f"leg{k}_joint" for k in range(1, 7)],
                position=np.zeros(0),
                velocity=np.ones(6),
                effort=np.ones(6),
            )
            bag.write("/joint_states", "sensor_msgs/msg/JointState", t, msg)
            bag.joint_state("/motor_current", t, np.ones(6))
            bag.odometry("/odom", t, (0.001 * i, 0.0, 0.0), 0.1, 0.0)
    return path


def _fit(path, topics=(), table=None):
    return read_fit_bags([path], load_mapping(topic_options=[*CURRENT, *topics]), table)


def test_missing_topic_lists_the_topics_there(tmp_path):
    p = _small_bag(tmp_path / "b")
    with pytest.raises(BagError) as e:
        _fit(p, ["odometry=/nope"])
    msg = str(e.value)
    assert "'/nope'" in msg and "/odom (nav_msgs/msg/Odometry)" in msg and "--topic" in msg


def test_wrong_message_type(tmp_path):
    p = _small_bag(tmp_path / "b")
    with pytest.raises(BagError, match=r"has type sensor_msgs/msg/JointState; expected nav_msgs"):
        _fit(p, ["odometry=/joint_states"])


def test_no_gait_source_names_both_fixes(tmp_path):
    p = _small_bag(tmp_path / "b", gait=False)
    with pytest.raises(BagError, match=r"no f_hz per trial.*--trials"):
        _fit(p)


def test_empty_bag(tmp_path):
    p = tmp_path / "empty"
    with BagWriter(p, "sqlite3") as bag:
        bag.writer.add_connection("/joint_states", "sensor_msgs/msg/JointState", typestore=bag.ts)
    with pytest.raises(BagError, match=r"holds no messages \(topics: /joint_states\)"):
        topic_table(p)


@pytest.mark.parametrize("storage", ["rosbag1", "mcap"])
def test_truncated_bag(storage, tmp_path):
    src = _small_bag(tmp_path / ("b.bag" if storage == "rosbag1" else "b"), storage)
    f = src if storage == "rosbag1" else next(src.glob("*.mcap"))
    data = f.read_bytes()
    f.write_bytes(data[: len(data) // 2])
    with pytest.raises(BagError, match=r"truncated or was not closed.*reindex"):
        topic_table(src)


def test_truncated_sqlite(tmp_path):
    src = _small_bag(tmp_path / "b", "sqlite3")
    f = next(src.glob("*.db3"))
    data = f.read_bytes()
    f.write_bytes(data[: len(data) // 2])
    with pytest.raises(BagError, match=r"cannot read ROS bag"):
        topic_table(src)


def test_ros2_folder_without_metadata(tmp_path):
    src = _small_bag(tmp_path / "b", "mcap")
    (src / "metadata.yaml").unlink()
    with pytest.raises(BagError, match=r"no metadata.yaml.*pass that file instead"):
        topic_table(src)
    # the .mcap inside is complete and reads on its own
    assert "/odom" in set(topic_table(next(src.glob("*.mcap")))["topic"])


def test_not_a_bag(tmp_path):
    p = tmp_path / "run.csv"
    p.write_text("a,b\n")
    with pytest.raises(BagError, match=r"is not a ROS bag.*\.bag \(ROS 1\)"):
        topic_table(p)
    with pytest.raises(BagError, match="does not exist"):
        topic_table(tmp_path / "nothing.bag")


def test_time_going_backwards(tmp_path):
    stamps = [START_NS + i * 10_000_000 for i in range(40)]
    stamps[20] = stamps[18]  # header stamp steps back by 20 ms
    p = _small_bag(tmp_path / "b", stamps=stamps)
    with pytest.raises(BagError, match=r"'/joint_states': header.stamp goes backwards at message"):
        _fit(p)
    # with the record time the same bag reads
    mapping = BagMapping(topics=load_mapping(topic_options=CURRENT).topics, time="log")
    _tr, sm = read_fit_bags([p], mapping)
    assert len(sm) == 40 * 6


def test_joint_with_no_leg(tmp_path):
    names = ["leg1_joint", "leg2_joint", "leg3_joint", "leg4_joint", "leg5_joint", "head_pan"]
    p = _small_bag(tmp_path / "b", names=names, gait=False)
    table = {"trial": ["b"], "f_hz": [0.5], "turn_gain": [0.0]}

    with pytest.raises(ConfigError, match=r"joint 'head_pan' has no leg.*--leg head_pan=LEG"):
        _fit(p, table=pd.DataFrame(table))
    # mapped to leg 6 it reads
    _tr, sm = read_fit_bags(
        [p], load_mapping(topic_options=CURRENT, leg_options=["head_pan=6"]), pd.DataFrame(table)
    )
    assert sorted(sm["leg"].unique()) == [1, 2, 3, 4, 5, 6]


def test_two_joints_one_leg(tmp_path):
    names = [f"leg{k}_joint" for k in range(1, 6)] + ["leg5_knee"]
    p = _small_bag(tmp_path / "b", names=names)
    with pytest.raises(BagError, match=r"leg5_joint, leg5_knee are both mapped to leg 5"):
        _fit(p, table=None)


def test_gait_value_changing_within_a_trial(tmp_path):
    p = tmp_path / "g"
    with BagWriter(p, "mcap") as bag:
        bag.string("/trial", START_NS, "a")
        bag.float64("/gait/frequency_hz", START_NS, 0.5)
        bag.float64("/gait/frequency_hz", START_NS + 100_000_000, 0.7)
        bag.float64("/gait/turn_gain", START_NS, 0.1)
        for i in range(40):
            t = START_NS + i * 10_000_000
            bag.joint_state("/joint_states", t, np.ones(6), velocity=np.ones(6))
            bag.joint_state("/motor_current", t, np.ones(6))
            bag.odometry("/odom", t, (0.001 * i, 0.0, 0.0), 0.1, 0.0)
    with pytest.raises(BagError, match=r"f_hz on /gait/frequency_hz changes during trial 'a'"):
        _fit(p)


def test_measure_without_battery_names_topics(tmp_path):
    p = _small_bag(tmp_path / "b")
    with pytest.raises(
        BagError, match=r"no battery data.*the bag holds: .*/joint_states \(sensor_msgs"
    ):
        read_measure_bag(p, load_mapping())


def test_cli_errors_are_one_line_exit_2(tmp_path, capsys):
    p = _small_bag(tmp_path / "b")
    assert main(["fit", "--bag", str(p), "--resistance-ohm", "0.3",
                 "--topic", "odometry=/nope"]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert err.startswith("Error: ") and "Traceback" not in err and "/odom" in err
    assert main(["measure", "--bag", str(p), "--mass-kg", "30"]) == 2
    assert "no battery data" in capsys.readouterr().err
    assert main(["fit", "--summary", "x.csv", "--topic", "odometry=/odom"]) == 2
    assert "--topic applies to ROS bags only" in capsys.readouterr().err


def test_mapping_file_errors(tmp_path):
    f = tmp_path / "m.yaml"
    f.write_text("topics:\n  jionts: /joint_states\n")
    with pytest.raises(ConfigError, match=r"unknown topic key 'jionts'"):
        load_mapping(f)
    f.write_text("topic:\n  joints: /joint_states\n")
    with pytest.raises(ConfigError, match=r"unknown key 'topic'"):
        load_mapping(f)
    f.write_text("legs:\n  lf: 7\n")
    with pytest.raises(ConfigError, match=r"mapped to leg 7; legs are 1-6"):
        load_mapping(f)
    with pytest.raises(LocopowerError, match=r"expected KEY=TOPIC"):
        load_mapping(topic_options=["/odom"])


def test_bare_db3_and_array_current(tmp_path):
    """A bare .db3 file reads like its folder; a Float64MultiArray current topic gives leg k
    the value data[k - 1], held to the joint sample times."""
    p = tmp_path / "b"
    with BagWriter(p, "sqlite3") as bag:
        bag.float64("/gait/frequency_hz", START_NS, 0.5)
        bag.float64("/gait/turn_gain", START_NS, 0.1)
        arr = bag.t("std_msgs/msg/Float64MultiArray")
        layout = bag.t("std_msgs/msg/MultiArrayLayout")(dim=[], data_offset=0)
        for i in range(40):
            t = START_NS + i * 10_000_000
            bag.joint_state("/joint_states", t, np.ones(6), velocity=np.ones(6))
            if i % 2 == 0:  # current at half the joint rate
                data = np.arange(1, 7, dtype=np.float64) + i
                bag.write(
                    "/amps", "std_msgs/msg/Float64MultiArray", t, arr(layout=layout, data=data)
                )
            bag.odometry("/odom", t, (0.001 * i, 0.0, 0.0), 0.1, 0.0)
    db3 = next(p.glob("*.db3"))
    assert list(topic_table(db3)["count"]) == list(topic_table(p)["count"])
    _tr, sm = read_fit_bags([db3], load_mapping(topic_options=["motor_current=/amps"]))
    leg3 = sm[sm["leg"] == 3].sort_values("time_s")
    i = np.round(leg3["time_s"].to_numpy() / 0.01).astype(int)
    assert leg3["current_a"].to_numpy() == pytest.approx(3 + (i - i % 2))
