"""Planning scenarios: YAML files describing world, robot, start, goal, cost, planner, battery.

Built-in scenarios (``locopower/planning/scenarios/*.yaml``) are addressable by name
(:func:`builtin_scenarios`, :func:`load_scenario`). Schema (units SI, angles rad; numbers may be
expressions such as ``"pi/32"``; value lists may be ``{linspace: [a, b, n]}``)::

    name: E                       # optional, default: file stem
    description: one line         # optional
    world:                        # optional; empty = free space (any dimension)
      bounds: [x_min, x_max, y_min, y_max]
      body_radius_m: 0.3
      circles: [[x, y, r], ...]
      polygons: [[[x, y], [x, y], [x, y], ...], ...]
      occupancy: {image: map.png, metres_per_pixel: 0.05, origin_m: [0, 0], threshold: 0.5}
    robot:
      model: xrl | unicycle | ackermann | double-integrator | legwheel
      # xrl:        model_file (from `locopower fit`, relative to this file), straight
      #             (limit | gentlest-arc), extrapolate, check_spacing_m
      # unicycle / double-integrator: check_spacing_m
      # ackermann:  wheelbase_m, speed_limits_mps, max_steer_rad, max_lateral_accel_mps2,
      #             check_spacing_m
      # legwheel:   see planning/models/legwheel.py (mode_table, switch_duration_s, ...)
    terrain: {default: vinyl, regions: [...], image: {...}}   # legwheel: surfaces, see
                                  # planning/scenarios/terrain.py
    start: [x, y, yaw, ...]       # one value per state dimension
    goal: {center: [...], radius: 0.5, tolerance: [...]}   # radius and/or per-dim tolerance
    cost: energy | distance | time     # energy needs the xrl model
    tie_break: time | energy | distance | none   # optional, see planning.energy
    samples:
      # xrl:   frequencies_hz, turn_gains, straight (true), both_directions (true),
      #        step_length_m (default 1.0) or duration_s
      # other: grid: [[values of control 1], [values of control 2], ...]
      #        or controls: [[u1, u2], ...]; duration_s or step_length_m
    planner: {resolution: [...], max_expansions, max_generations, max_time_s,
              cost_quantum: {distance: 0.25, time: 0.5}}   # per cost: edge costs' common step
              # heuristic: straight (default, proven) | field (distance field, estimate)
    power_limits: {max_side_power_w, max_left_power_w, max_right_power_w, max_total_power_w}
    battery: {capacity_wh, usable_fraction, charge_fraction, efficiency}
    stations: [{name, xy_m: [x, y], charge_power_w}, ...]     # needs battery
    recharge: {minimise: energy | time}

Validation is strict: a missing key, a wrong type, an out-of-range value, an unknown model or an
obstacle covering the start or goal raises :class:`~locopower.errors.ConfigError` naming the
key, the value and the fix.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from locopower.errors import ConfigError, yaml_error_line
from locopower.planning.core.interfaces import GoalRegion
from locopower.planning.energy.battery import Battery
from locopower.planning.energy.objectives import COST_NAMES, PowerLimits
from locopower.planning.energy.recharge import Station
from locopower.planning.models import get_robot, robot_names
from locopower.planning.scenarios.schema import Node
from locopower.planning.scenarios.sections import (
    PlannerSettings,
    build_goal,
    build_model,
    build_planner,
    build_sampler,
    build_stations,
    build_world,
    check_free,
)
from locopower.xrl.model import XrlModel

TIE_BREAKS: tuple[str, ...] = ("time", "energy", "distance", "none")


@dataclass(frozen=True, eq=False)
class Scenario:
    """A validated planning scenario (see the module docstring for the file format).

    Attributes
    ----------
    name, description, source
        Identity and where it was read from.
    model_name
        A registered robot name (:func:`locopower.planning.models.robot_names`): built in
        ``"xrl"``, ``"unicycle"``, ``"ackermann"``, ``"double-integrator"``.
    model
        The system model object.
    robot
        The XRL kinematic/power model (``None`` for other models).
    world
        ``PlanarWorld`` or ``FreeSpace``.
    start
        Start state (n,).
    goal
        Goal region.
    cost, tie_break
        Default cost and tie-break rule (``None``: the objective's default).
    sampler
        Control sampler (``samples(state) -> (controls (b, m), durations (b,))``).
    planner
        Planner settings.
    power_limits, battery, stations, recharge_minimise
        Optional XRL energy settings.
    raw
        The mapping as read from the file.
    """

    name: str
    description: str
    source: str
    model_name: str
    model: Any
    robot: XrlModel | None
    world: Any
    start: np.ndarray
    goal: GoalRegion
    cost: str
    tie_break: str | None
    sampler: Any
    planner: PlannerSettings
    power_limits: PowerLimits | None = None
    battery: Battery | None = None
    stations: tuple[Station, ...] = ()
    recharge_minimise: str = "energy"
    excluded_controls: int = 0
    raw: dict = field(default_factory=dict)

    @property
    def is_xrl(self) -> bool:
        """Whether the robot is the XRL hexapod (a fitted model file and ``straight`` apply)."""
        return self.model_name == "xrl"

    @property
    def has_power_model(self) -> bool:
        """Whether the registered robot has a power model (energy cost, battery, recharging)."""
        return get_robot(self.model_name).power_model

    def with_robot(self, robot: XrlModel | None = None, *, straight: str | None = None) -> Scenario:
        """The same scenario with another XRL model (e.g. a fitted one from ``locopower fit``)
        and/or another straight-motion mode (``"limit"`` or ``"gentlest-arc"``)."""
        if not self.is_xrl:
            raise ConfigError(
                f"scenario {self.name!r} uses robot model {self.model_name!r}; a fitted XRL "
                "model file or straight mode only applies to robot model 'xrl'."
            )
        raw = dict(self.raw)
        if straight is not None:
            raw["robot"] = {**raw["robot"], "straight": straight}
        return _build(raw, self.source, self._base_dir(), robot_override=robot)

    def _base_dir(self) -> Path:
        p = Path(self.source)
        return p.parent if p.is_file() else Path(".")


# --- loading -----------------------------------------------------------------------------------
def _scenario_dir():
    return resources.files("locopower.planning.scenarios")


def builtin_scenario_info() -> list[dict[str, str]]:
    """Built-in scenarios: ``name``, ``description`` (one line), ``model``, ``cost``, ``file``."""
    out = []
    for entry in sorted(_scenario_dir().iterdir(), key=lambda e: e.name):
        if entry.name.endswith((".yaml", ".yml")):
            data = yaml.safe_load(entry.read_text()) or {}
            lines = str(data.get("description", "")).strip().splitlines()
            robot = data.get("robot") or {}
            model = str(robot.get("model", "")) if isinstance(robot, dict) else ""
            out.append(
                {
                    "name": str(data.get("name", entry.name.rsplit(".", 1)[0])),
                    "description": lines[0] if lines else "",
                    "model": model,
                    "cost": str(data.get("cost", "energy" if model == "xrl" else "distance")),
                    "stations": len(data.get("stations") or []),
                    "file": str(entry),
                }
            )
    return out


def builtin_scenarios() -> dict[str, str]:
    """Built-in scenario names -> one-line descriptions."""
    return {d["name"]: d["description"] for d in builtin_scenario_info()}


def _builtin_path(name: str):
    """The built-in scenario file named ``name`` (its file stem, else its ``name:`` key; only
    files whose stem does not match are parsed)."""
    entries = [e for e in _scenario_dir().iterdir() if e.name.endswith((".yaml", ".yml"))]
    for entry in entries:
        if entry.name.rsplit(".", 1)[0] == name:
            return entry
    for entry in entries:
        data = yaml.safe_load(entry.read_text()) or {}
        if str(data.get("name", "")) == name:
            return entry
    return None


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Read a built-in scenario by name or a scenario YAML file by path, and validate it."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.is_file():
        if not p.is_file():
            raise ConfigError(
                f"scenario file {str(p)!r} does not exist; give a path to a YAML file or one of "
                f"the built-in names: {', '.join(builtin_scenarios())}."
            )
        from locopower.fileio import read_text

        text = read_text(
            p, "scenario file", fix="give a YAML scenario file (see `locopower scenarios`)",
            error=ConfigError,
        )  # fmt: skip
        source, base = str(p), p.parent
    else:
        entry = _builtin_path(str(name_or_path))
        if entry is None:
            raise ConfigError(
                f"{str(name_or_path)!r} is neither a scenario file nor a built-in scenario; "
                f"built-in names: {', '.join(builtin_scenarios())} (`locopower scenarios`)."
            )
        text, source, base = entry.read_text(), str(entry), Path(str(entry)).parent
    return scenario_from_yaml(text, source=source, base_dir=base)


def scenario_from_yaml(text: str, *, source: str = "<text>", base_dir: Path | None = None):
    """Parse and validate scenario YAML ``text`` (relative paths resolve against ``base_dir``)."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"scenario {source}: not valid YAML: {yaml_error_line(exc)}") from None
    if data is None:
        raise ConfigError(f"scenario {source}: the file is empty; see `locopower plan --help`.")
    return _build(data, source, base_dir or Path("."))


def scenario_from_dict(data: dict, *, source: str = "<dict>", base_dir: Path | None = None):
    """Validate a scenario given as a mapping (same schema as the YAML file)."""
    return _build(data, source, base_dir or Path("."))


# --- building ----------------------------------------------------------------------------------
def _build(
    data: Any, source: str, base_dir: Path, robot_override: XrlModel | None = None
) -> Scenario:
    root = Node(data, "", source)
    name = root.string("name", Path(source).stem)
    description = root.string("description", "")
    rnode = root.node("robot")
    model_name = rnode.string("model", choices=robot_names())
    spec = get_robot(model_name)
    model, robot = build_model(rnode, model_name, base_dir, robot_override)
    rnode.finish()
    n = spec.n_states

    world = build_world(root.node("world", {}), base_dir, model_name)
    if root.has("terrain"):
        if not spec.terrain:
            raise root.error(
                f"'terrain' (surfaces) needs a robot with locomotion modes; robot model "
                f"{model_name!r} has none",
                "remove the section or use robot model legwheel",
            )
        from locopower.planning.scenarios.terrain import build_terrain

        tmap = build_terrain(root.node("terrain"), base_dir, model.surface_names, world)
        model = model.with_terrain(tmap)
    start = np.asarray(root.numbers("start", length=n))
    goal = build_goal(root.node("goal"), n, model)
    has_energy = spec.power_model or spec.energy_cost
    cost = root.string("cost", "energy" if has_energy else "distance", choices=COST_NAMES)
    if cost == "energy" and not has_energy:
        raise root.error(
            f"'cost'='energy' needs a power model, but robot model is {model_name!r}",
            "use cost distance or time, or robot model xrl",
        )
    tie_break = root.string("tie_break", None, choices=TIE_BREAKS)
    if tie_break == "energy" and not has_energy:
        raise root.error("'tie_break'='energy' needs robot model xrl", "use time or distance")

    limits = None
    if root.has("power_limits"):
        if not spec.power_model:
            raise root.error("'power_limits' needs robot model xrl", "remove the section")
        pl = root.node("power_limits")
        limits = PowerLimits(
            **{
                k: pl.number(k, None, low=0, low_open=True, unit="W")
                for k in (
                    "max_side_power_w",
                    "max_left_power_w",
                    "max_right_power_w",
                    "max_total_power_w",
                )
            }
        )
        pl.finish()
    sampler, excluded = build_sampler(root.node("samples", {}), model_name, model, limits)
    planner = build_planner(root.node("planner"), n, model_name)

    battery = None
    if root.has("battery"):
        b = root.node("battery")
        battery = Battery(
            capacity_wh=b.number("capacity_wh", low=0, low_open=True, high=1e6, unit="Wh"),
            usable_fraction=b.number("usable_fraction", 1.0, low=0, high=1, low_open=True),
            charge_fraction=b.number("charge_fraction", 1.0, low=0, high=1),
            efficiency=b.number("efficiency", 1.0, low=0, high=1, low_open=True),
        )
        b.finish()
        if not has_energy:
            raise root.error("'battery' needs robot model xrl (energy)", "remove the section")
    stations = build_stations(root, world, battery)
    if stations and not spec.power_model:
        raise root.error(
            f"'stations' (planning with recharging) need robot model xrl; robot model "
            f"{model_name!r} has no recharging planner yet",
            "remove the stations (the battery check still applies)",
        )
    minimise = "energy"
    if root.has("recharge"):
        rc = root.node("recharge")
        minimise = rc.string("minimise", "energy", choices=("energy", "time"))
        rc.finish()
    root.finish()

    check_free(world, start, "start", source, model)
    why = model.why_invalid(start) if model.why_invalid is not None else ""
    if why:  # e.g. a mode the floor under the start forbids
        raise root.error(f"'start'={start.tolist()}: {why}", "change the start state")
    if goal.radius is not None or goal.box_tolerance is not None:
        check_free(world, np.asarray(goal.center), "goal.center", source, model)
    return Scenario(
        name=name,
        description=description,
        source=source,
        model_name=model_name,
        model=model,
        robot=robot,
        world=world,
        start=start,
        goal=goal,
        cost=cost,
        tie_break=tie_break,
        sampler=sampler,
        planner=planner,
        power_limits=limits,
        battery=battery,
        stations=stations,
        recharge_minimise=minimise,
        excluded_controls=excluded,
        raw=data,
    )
