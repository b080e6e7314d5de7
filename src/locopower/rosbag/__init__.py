"""ROS bags as robot logs, read with the pure-Python ``rosbags`` library (no ROS install).

- :mod:`~locopower.rosbag.mapping`: which topic holds which quantity (YAML file or options).
- :mod:`~locopower.rosbag.bagfile`: open a bag, list its topics, read a topic, with clear errors.
- :mod:`~locopower.rosbag.fit_logs`: trials and samples tables for ``locopower fit``.
- :mod:`~locopower.rosbag.measure_log`: the measurement log for ``locopower measure``.
- :mod:`~locopower.rosbag.writer`: write logs into ROS 1 / ROS 2 (SQLite, MCAP) bags.

The readers return the same pandas tables as the CSV/Parquet readers, so fitting and
measurement code and their checks are shared. ``rosbags`` is imported only when a bag is opened.
"""

from locopower.rosbag.bagfile import BagError, check_bag_path, open_bag, topic_table
from locopower.rosbag.fit_logs import read_fit_bags
from locopower.rosbag.mapping import BagMapping, TopicRef, load_mapping
from locopower.rosbag.measure_log import read_measure_bag

__all__ = [
    "BagError",
    "BagMapping",
    "TopicRef",
    "check_bag_path",
    "load_mapping",
    "open_bag",
    "read_fit_bags",
    "read_measure_bag",
    "topic_table",
]
