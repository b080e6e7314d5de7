"""Per-leg joint samples (torque, angular velocity, motor current) from a fit bag.

Part of :mod:`locopower.rosbag.fit_logs`: torque ``effort`` [N m] and angular velocity
``velocity`` [rad/s] from a ``sensor_msgs/JointState`` topic (joints mapped to legs 1-6), the
motor current [A] from a second topic (a JointState field or a ``Float64MultiArray`` of 6),
held from its latest message (sample-and-hold).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from locopower.errors import ConfigError
from locopower.rosbag.bagfile import BagError, Request, TopicData, resolve_topic
from locopower.rosbag.mapping import BagMapping

JOINT_STATE = "sensor_msgs/msg/JointState"
ARRAY_TYPES = ("std_msgs/msg/Float64MultiArray", "std_msgs/msg/Float32MultiArray")
JOINT_FIELDS = ("effort", "velocity", "position")


def joint_samples(reader: Any, path: Path, mapping: BagMapping, plan: Any):
    """Plan the joint and current topics on ``plan`` (a read plan of
    :mod:`locopower.rosbag.fit_logs`: ``plan.add(topic, Request)``); the returned step maps the
    read topics to a long table ``t_ns, leg, torque_nm, angular_velocity_radps, current_a``."""
    jref = resolve_topic(reader, mapping, "joints", (JOINT_STATE,))
    cref = resolve_topic(reader, mapping, "motor_current", (JOINT_STATE, *ARRAY_TYPES))
    if cref is None:
        raise ConfigError("motor_current cannot be 'none': the power model needs the current.")
    ctype = reader.topics[cref.topic].msgtype
    fld = cref.field or "effort"
    if cref.topic == jref.topic:  # its effort is the torque: never read it as current
        what = {"effort": "torque [N m]", "velocity": "angular velocity [rad/s]"}.get(fld, fld)
        raise ConfigError(
            f"motor_current={cref} is the joints topic itself: its {fld} field is the joints' "
            f"{what}, not a motor current [A]; map motor_current to the topic of the currents "
            "(a JointState with currents in effort, or a Float64MultiArray of 6 currents)."
        )
    if ctype == JOINT_STATE:
        if fld not in JOINT_FIELDS:
            raise ConfigError(
                f"motor_current field {fld!r} of JointState topic {cref.topic}: expected "
                "effort, velocity or position."
            )
    elif ctype not in ARRAY_TYPES:
        raise BagError(
            f"topic {cref.topic!r} (motor_current) has type {ctype}; expected "
            f"{JOINT_STATE} or {' / '.join(ARRAY_TYPES)}."
        )
    plan.add(jref.topic, Request(_joint_item, mapping.time))
    if ctype == JOINT_STATE:
        plan.add(cref.topic, Request(_joint_item, mapping.time))
    else:
        plan.add(cref.topic, Request(_array_item, "log"))

    def step(data: dict[str, TopicData]) -> pd.DataFrame:
        cur = data[cref.topic]
        _check_mapped_joints(mapping, data[jref.topic], cur if ctype == JOINT_STATE else None)
        per_leg = _per_leg(data[jref.topic], mapping, ("effort", "velocity"))
        if ctype == JOINT_STATE:
            current = {leg: (t, v[:, 0]) for leg, (t, v) in _per_leg(cur, mapping, (fld,)).items()}
        else:
            sizes = {len(x) for x in cur.items}
            if sizes != {6}:
                raise BagError(
                    f"topic {cref.topic!r} ({ctype}) must hold 6 currents per message (legs 1-6 "
                    f"in order); found {sorted(sizes)} values."
                )
            arr = np.vstack(cur.items)
            current = {leg: (cur.time_ns, arr[:, leg - 1]) for leg in range(1, 7)}
        return _with_current(per_leg, current, cref.topic)

    return step


def _check_mapped_joints(mapping: BagMapping, *topics: TopicData | None) -> None:
    """Refuse a joint of the mapping (``--leg``, ``legs:``) that no JointState message of the
    bag names (a typo would otherwise be ignored), listing the joints there."""
    seen = {n for data in topics if data is not None for item in data.items for n in item[0]}
    if unknown := sorted(set(mapping.legs) - seen):
        raise ConfigError(
            f"the leg mapping names joint(s) {', '.join(map(repr, unknown))}, which no JointState "
            f"message of the bag has; the joints there: {', '.join(sorted(seen)) or 'none'}. "
            "Fix the name (--leg JOINT=LEG or the 'legs:' entry of the --topics file)."
        )


def _joint_item(m: Any) -> tuple[Any, ...]:
    return (tuple(m.name), np.array(m.effort), np.array(m.velocity), np.array(m.position))


def _array_item(m: Any) -> np.ndarray:
    return np.array(m.data, dtype=float)


def _with_current(per_leg, current, topic: str) -> pd.DataFrame:
    """Join each leg's samples with its current, held from the latest current message;
    samples before the first current message are dropped."""
    frames = []
    for leg, (t, vals) in sorted(per_leg.items()):
        if leg not in current:
            raise BagError(f"motor current topic {topic} has no joint of leg {leg}.")
        tc, ic = current[leg]
        idx = np.searchsorted(tc, t, side="right") - 1
        ok = idx >= 0
        frames.append(
            pd.DataFrame(
                {
                    "t_ns": t[ok],
                    "leg": leg,
                    "torque_nm": vals[ok, 0],
                    "angular_velocity_radps": vals[ok, 1],
                    "current_a": ic[idx[ok]],
                }
            )
        )
    return pd.concat(frames, ignore_index=True)


def _per_leg(
    data: TopicData, mapping: BagMapping, fields: tuple[str, ...]
) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Split JointState items ``(names, *arrays)`` into leg -> (time_ns (n,), values (n, k))."""
    groups: dict[tuple[str, ...], list[int]] = {}
    for i, item in enumerate(data.items):
        groups.setdefault(item[0], []).append(i)
    parts: dict[int, list[tuple[np.ndarray, np.ndarray]]] = {}
    for names, idx in groups.items():
        legs = [mapping.leg_of(n) for n in names]
        used = [leg for leg in legs if leg is not None]
        if len(used) != len(set(used)):
            dup = next(leg for leg in used if used.count(leg) > 1)
            both = [n for n, leg in zip(names, legs, strict=True) if leg == dup]
            raise BagError(
                f"topic {data.topic!r}: joints {', '.join(both)} are both mapped to leg {dup}; "
                "map one joint per leg (--leg JOINT=LEG, or JOINT=ignore)."
            )
        arrays = []
        for fld in fields:
            k = 1 + JOINT_FIELDS.index(fld)
            sizes = {len(data.items[i][k]) for i in idx}
            if sizes != {len(names)}:
                raise BagError(
                    f"topic {data.topic!r}: {fld} holds {sorted(sizes)} value(s) for "
                    f"{len(names)} joint names; the publisher must fill {fld} for every joint."
                )
            arrays.append(np.vstack([data.items[i][k] for i in idx]).astype(float))
        t = data.time_ns[idx]
        for j, leg in enumerate(legs):
            if leg is not None:
                parts.setdefault(leg, []).append((t, np.column_stack([a[:, j] for a in arrays])))
    out = {}
    for leg, chunks in parts.items():
        t = np.concatenate([c[0] for c in chunks])
        v = np.concatenate([c[1] for c in chunks])
        order = np.argsort(t, kind="stable")
        out[leg] = (t[order], v[order])
    return out
