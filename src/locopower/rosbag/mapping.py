"""Which topics and fields of a ROS bag hold which quantity (a small YAML file or options).

A mapping file looks like this (every key optional; defaults in :data:`DEFAULT_TOPICS`)::

    topics:                        # KEY: TOPIC or TOPIC:FIELD
      joints: /joint_states        # sensor_msgs/JointState: effort [N m], velocity [rad/s]
      motor_current: /motor_current:effort   # JointState (FIELD per joint) or
                                             # std_msgs/Float64MultiArray (data[leg - 1]) [A]
      odometry: /odom              # nav_msgs/Odometry (twist) or geometry_msgs/PoseStamped
      trial_marker: /trial         # std_msgs/String: a trial id starts a trial, '' ends it
      gait_frequency: /gait/frequency_hz   # std_msgs/Float64 [Hz]
      turn_gain: /gait/turn_gain           # std_msgs/Float64 [-]
      battery: /battery            # sensor_msgs/BatteryState (voltage [V], current [A])
      voltage: /power/voltage      # or two scalar topics (std_msgs/Float64 or any FIELD)
      current: /power/current
    legs:                          # joint name -> leg 1-6 (or 'ignore')
      lf_hip: 1
    time: header                   # header: message header.stamp; log: bag record time
    discharge_current: negative    # BatteryState current sign while discharging (ROS: negative)

The same keys are given on the command line as ``--topic KEY=TOPIC[:FIELD]`` and
``--leg JOINT=LEG``; those override the file.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from locopower.errors import ConfigError
from locopower.xrl.clock import LEGS

FIT_KEYS = ("joints", "motor_current", "odometry", "trial_marker", "gait_frequency", "turn_gain")
MEASURE_KEYS = ("battery", "voltage", "current", "odometry")
TOPIC_KEYS = tuple(dict.fromkeys((*FIT_KEYS, *MEASURE_KEYS)))

#: Topic names tried when a key is not mapped (then a topic of the right type, if only one).
DEFAULT_TOPICS: dict[str, str] = {
    "joints": "/joint_states",
    "motor_current": "/motor_current",
    "odometry": "/odom",
    "trial_marker": "/trial",
    "gait_frequency": "/gait/frequency_hz",
    "turn_gain": "/gait/turn_gain",
    "battery": "/battery",
}
#: Keys read as one value per message, so a ``:FIELD`` names it; the others read whole messages
#: of their type (JointState, Odometry/PoseStamped, String, BatteryState) and take no field.
FIELD_KEYS = ("motor_current", "gait_frequency", "turn_gain", "voltage", "current")
TIME_SOURCES = ("header", "log")
FILE_KEYS = ("topics", "legs", "time", "discharge_current")


@dataclass(frozen=True)
class TopicRef:
    """A topic and, optionally, the dotted field path of the value in its messages."""

    topic: str
    field: str | None = None

    def __post_init__(self) -> None:
        if not self.topic.startswith("/") and not re.fullmatch(r"[A-Za-z~][\w/~]*", self.topic):
            raise ConfigError(f"topic {self.topic!r} is not a ROS topic name (e.g. /odom).")
        path_re = r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)*"
        if self.field is not None and not re.fullmatch(path_re, self.field):
            raise ConfigError(
                f"field {self.field!r} of topic {self.topic} is not a dotted field path "
                "(e.g. twist.twist.linear.x)."
            )

    @classmethod
    def parse(cls, text: str, key: str) -> TopicRef | None:
        """``"/topic"`` or ``"/topic:field"``; ``"none"`` means "do not use this key"."""
        text = str(text).strip()
        if text.lower() in ("none", "null", "-", ""):
            return None
        topic, sep, fld = text.partition(":")
        if sep and not fld:
            raise ConfigError(f"topic {key}={text!r}: the field after ':' is empty.")
        return cls(topic, fld or None)

    def __str__(self) -> str:
        return self.topic + (f":{self.field}" if self.field else "")


@dataclass(frozen=True)
class BagMapping:
    """Topics, joint-to-leg map and time source used to read a bag.

    Attributes
    ----------
    topics
        Key (see :data:`TOPIC_KEYS`) -> topic; a key mapped to ``None`` is not used.
    legs
        Joint name -> leg 1-6, or ``None`` for a joint to ignore. Joints not listed get the leg
        of the single digit 1-6 in their name (``leg3_hip`` -> 3).
    time
        ``"header"`` (``header.stamp`` where a message has one) or ``"log"`` (record time).
    discharge_current
        Sign of ``BatteryState.current`` while discharging: ``"negative"`` (the ROS message
        definition) or ``"positive"``.
    """

    topics: Mapping[str, TopicRef | None] = field(default_factory=dict)
    legs: Mapping[str, int | None] = field(default_factory=dict)
    time: str = "header"
    discharge_current: str = "negative"

    def __post_init__(self) -> None:
        for key in self.topics:
            if key not in TOPIC_KEYS:
                raise ConfigError(
                    f"unknown topic key {key!r}; expected one of {', '.join(TOPIC_KEYS)}."
                )
        for key, ref in self.topics.items():
            if ref is not None and ref.field is not None and key not in FIELD_KEYS:
                hint = (
                    f"; for one field of it map voltage={ref.topic}:voltage and current="
                    f"{ref.topic}:current"
                    if key == "battery"
                    else ""
                )
                raise ConfigError(
                    f"topic {key}={ref}: the field {ref.field!r} does not apply to {key}, which "
                    f"reads whole messages of its type (a FIELD applies to "
                    f"{', '.join(FIELD_KEYS)}); map {key}={ref.topic}{hint}."
                )
        for name, leg in self.legs.items():
            if leg is not None and leg not in LEGS:
                raise ConfigError(f"joint {name!r} is mapped to leg {leg!r}; legs are 1-6.")
        if self.time not in TIME_SOURCES:
            raise ConfigError(f"time={self.time!r}; expected 'header' or 'log'.")
        if self.discharge_current not in ("negative", "positive"):
            raise ConfigError(
                f"discharge_current={self.discharge_current!r}; expected 'negative' (ROS "
                "sensor_msgs/BatteryState) or 'positive'."
            )

    def explicit(self, key: str) -> bool:
        """True when the user mapped ``key`` (to a topic or to none)."""
        return key in self.topics

    def leg_of(self, joint: str) -> int | None:
        """Leg 1-6 of a joint, ``None`` to ignore it; raises if neither the map nor the name
        says which leg it is."""
        if joint in self.legs:
            return self.legs[joint]
        runs = re.findall(r"\d+", joint)
        if len(runs) == 1 and int(runs[0]) in LEGS:
            return int(runs[0])
        raise ConfigError(
            f"joint {joint!r} has no leg: its name holds no single digit 1-6 and the mapping "
            f"does not list it; map it with --leg {joint}=LEG (LEG 1-6, or 'ignore') or a "
            "'legs:' entry in the --topics file."
        )


def _parse_leg(name: str, value: Any) -> int | None:
    if value is None or str(value).strip().lower() in ("ignore", "none", "null", "-"):
        return None
    try:
        leg = int(str(value).strip())
    except ValueError:
        raise ConfigError(f"joint {name!r}: leg {value!r} is not 1-6 or 'ignore'.") from None
    return leg


def load_mapping(
    path: str | Path | None = None,
    topic_options: Iterable[str] = (),
    leg_options: Iterable[str] = (),
) -> BagMapping:
    """Build a :class:`BagMapping` from a YAML file and ``KEY=VALUE`` command-line options.

    Parameters
    ----------
    path
        YAML mapping file (module docstring), or ``None``.
    topic_options
        ``KEY=TOPIC[:FIELD]`` strings (``--topic``), applied after the file.
    leg_options
        ``JOINT=LEG`` strings (``--leg``), applied after the file.
    """
    topics: dict[str, TopicRef | None] = {}
    legs: dict[str, int | None] = {}
    extra: dict[str, str] = {}
    if path is not None:
        from locopower.fileio import read_yaml

        p = Path(path)
        doc = read_yaml(p, "topic mapping file", error=ConfigError) or {}
        if not isinstance(doc, dict):
            raise ConfigError(f"topic mapping file {str(p)!r} must hold a mapping (key: value).")
        if unknown := [k for k in doc if k not in FILE_KEYS]:
            raise ConfigError(
                f"topic mapping file {str(p)!r}: unknown key {unknown[0]!r}; expected "
                f"{', '.join(FILE_KEYS)}."
            )
        for section in ("topics", "legs"):
            if not isinstance(doc.get(section) or {}, dict):
                raise ConfigError(f"topic mapping file {str(p)!r}: {section!r} must be a mapping.")
        for key, value in (doc.get("topics") or {}).items():
            topics[str(key)] = TopicRef.parse(value, str(key)) if value is not None else None
        for name, value in (doc.get("legs") or {}).items():
            legs[str(name)] = _parse_leg(str(name), value)
        extra = {k: str(doc[k]) for k in ("time", "discharge_current") if k in doc}
    for opt in topic_options:
        key, sep, value = opt.partition("=")
        if not sep:
            raise ConfigError(f"--topic {opt!r}: expected KEY=TOPIC[:FIELD], e.g. odometry=/odom.")
        topics[key.strip()] = TopicRef.parse(value, key.strip())
    for opt in leg_options:
        name, sep, value = opt.partition("=")
        if not sep:
            raise ConfigError(f"--leg {opt!r}: expected JOINT=LEG, e.g. lf_hip=1.")
        legs[name.strip()] = _parse_leg(name.strip(), value)
    return BagMapping(topics=topics, legs=legs, **extra)
