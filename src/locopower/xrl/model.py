"""The complete XRL robot model (kinematics, power, optional torque) and its JSON file format.

A model file is what ``locopower fit --out model.json`` writes and what ``locopower power`` and the
planner load. Format (``"format": "locopower.xrl-model"``, ``"format_version": 1``)::

    {"format": ..., "format_version": 1, "name": str, "synthetic": bool, "source": str,
     "kinematics": {...}, "power": {...}, "torque": {...} | null,
     "validation_error_pct": {...}, "meta": {...}}
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from locopower.errors import ConfigError, LocopowerError
from locopower.jsonio import to_json
from locopower.xrl.curves import ExpCurve
from locopower.xrl.kinematics import PUBLISHED_KINEMATICS, KinematicModel
from locopower.xrl.power_model import STRAIGHT_MODES, PowerModel, SidePowerModel, StraightMode
from locopower.xrl.skid_steer import KIND as PHYSICS_KIND
from locopower.xrl.skid_steer import PhysicsPowerModel
from locopower.xrl.torque import TorqueModel

FORMAT = "locopower.xrl-model"
FORMAT_VERSION = 1


@dataclass(frozen=True)
class XrlModel:
    """A skid-steered hexapod's kinematic and power models (and torque model when fitted).

    Parameters
    ----------
    kinematics
        Speed and turn radius from gait frequency and turn gain.
    power
        Per-side power model: the empirical :class:`PowerModel` or the skid-steer
        :class:`~locopower.xrl.skid_steer.PhysicsPowerModel` (``"kind"`` in the file).
    name
        Human-readable label.
    synthetic
        True when fitted from synthetic logs (always reported).
    source
        Where the numbers come from.
    torque
        Serialised torque model (see :mod:`locopower.xrl.torque`), or ``None``.
    validation_error_pct
        Held-out average relative errors per model and side, when fitted.
    meta
        Free-form provenance (seed, split, data file, version).
    """

    kinematics: KinematicModel
    power: PowerModel | PhysicsPowerModel
    name: str = "XRL"
    synthetic: bool = False
    source: str = ""
    torque: dict[str, Any] | None = None
    validation_error_pct: dict[str, Any] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)

    def with_straight(self, straight: StraightMode) -> XrlModel:
        return replace(self, power=self.power.with_straight(straight))

    @property
    def torque_model(self) -> TorqueModel | None:
        """The torque model as a :class:`~locopower.xrl.torque.TorqueModel` (``None`` if absent)."""
        if self.torque is None:
            return None
        straight = self.power.straight if self.power.straight in STRAIGHT_MODES else "limit"
        return TorqueModel.from_dict(self.torque).with_straight(straight)

    @property
    def is_physics(self) -> bool:
        """Whether the power model is the skid-steer physics model."""
        return isinstance(self.power, PhysicsPowerModel)

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "name": self.name,
            "synthetic": self.synthetic,
            "source": self.source,
            "kinematics": self.kinematics.to_dict(),
            "power": self.power.to_dict(),
            "torque": self.torque,
            "validation_error_pct": self.validation_error_pct,
            "meta": self.meta,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> XrlModel:
        """Build a model from its JSON mapping; any malformed part raises :class:`ConfigError`."""
        if not isinstance(d, dict):
            raise ConfigError(
                f"not a locopower XRL model (a JSON {type(d).__name__}, expected an object); "
                "create one with `locopower fit ... --out model.json`."
            )
        try:
            return cls._from_checked_dict(d)
        except LocopowerError:
            raise
        except (TypeError, ValueError, AttributeError, IndexError) as exc:
            raise ConfigError(
                f"malformed model ({type(exc).__name__}: {exc}); every coefficient must be a "
                "number and every range a [min, max] pair. Regenerate it with `locopower fit "
                "... --out model.json`."
            ) from None

    @classmethod
    def _from_checked_dict(cls, d: dict[str, Any]) -> XrlModel:
        if d.get("format") != FORMAT:
            raise ConfigError(
                f"not a locopower XRL model (format={d.get('format')!r}, expected {FORMAT!r}); "
                "create one with `locopower fit ... --out model.json`."
            )
        from locopower.numbers import check_number

        version = check_number(d.get("format_version", 0), "format_version", low=0, integer=True)
        for key in ("kinematics", "power", "torque"):
            _check_numbers(d.get(key), key, words_ok=key == "torque")
        if version > FORMAT_VERSION:
            raise ConfigError(
                f"model format_version={d['format_version']} is newer than this locopower "
                f"supports ({FORMAT_VERSION}); upgrade locopower."
            )
        if d.get("torque") is not None:
            TorqueModel.from_dict(d["torque"])  # validate now, not when first plotted
        try:
            model = cls(
                kinematics=KinematicModel.from_dict(d["kinematics"]),
                power=power_from_dict(d["power"]),
                name=str(d.get("name", "fitted")),
                synthetic=bool(d.get("synthetic", False)),
                source=str(d.get("source", "")),
                torque=d.get("torque"),
                validation_error_pct=dict(d.get("validation_error_pct") or {}),
                meta=dict(d.get("meta") or {}),
            )
        except KeyError as exc:
            raise ConfigError(f"model file is missing key {exc.args[0]!r}.") from None
        model.check_plausible()
        return model

    def check_plausible(self) -> None:
        """Refuse a model whose predictions over its own tested box describe no robot (a file
        edited by hand, or fitted from junk): side powers above
        :data:`locopower.plausibility.MAX_POWER_W` or speeds above ``MAX_SPEED_MPS``.

        Raises
        ------
        DataError
        """
        import numpy as np

        from locopower.plausibility import MAX_SPEED_MPS, check_plausible

        kin, pw = self.kinematics, self.power
        check_plausible("speed_mps", pw.speed_range_mps, MAX_SPEED_MPS, "m/s", where="model")
        # the stride per gait cycle is speed_per_hz [m]: a speed logged in cm/s shows here
        from locopower.numbers import check_number
        from locopower.plausibility import relative_checks
        from locopower.xrl.skid_steer import XRL_LEG_LENGTH_M

        leg = self.meta.get("leg_length_m", XRL_LEG_LENGTH_M)
        leg = check_number(leg, "meta.leg_length_m", low=0.005, high=10, unit="m")
        relative_checks(
            speed_mps=[kin.speed_per_hz], f_hz=[1.0], leg_length_m=leg, where="model",
            speed_column="kinematics.speed_per_hz",
        )  # fmt: skip
        f = np.linspace(*kin.frequency_range_hz, 9)
        check_plausible(
            "speed_mps", kin.speed_mps(f, extrapolate=True), MAX_SPEED_MPS, "m/s", where="model"
        )
        v = np.linspace(*pw.speed_range_mps, 9)[:, None]
        rho = np.append(np.geomspace(*pw.radius_range_m, 17), np.inf)[None, :]
        pw.side_powers_w(v, rho, extrapolate=True, allow_negative=True)  # raises if implausible

    def save(self, path: str | Path) -> Path:
        """Write the model as JSON; returns the path."""
        p = Path(path)
        try:
            p.write_text(to_json(self.to_dict()) + "\n")
        except OSError as exc:
            raise ConfigError(
                f"cannot write model file {str(p)!r} ({exc.strerror or exc}); pass a path in an "
                "existing, writable folder (CLI: --out)."
            ) from None
        return p

    @classmethod
    def load(cls, path: str | Path) -> XrlModel:
        """Read a model file written by :meth:`save` (or ``locopower fit``)."""
        from locopower.fileio import read_json

        p = Path(path)
        d = read_json(
            p, "model file", fix="pass the JSON written by `locopower fit --out model.json`",
            error=ConfigError,
        )  # fmt: skip
        try:
            return cls.from_dict(d)
        except LocopowerError as exc:
            raise type(exc)(f"model file {str(p)!r}: {exc}") from None


#: Keys of a model file whose values are words (or free-form), not numbers.
_WORD_KEYS = frozenset({"straight", "kind", "form", "uncertainty", "name", "source"})


def _check_numbers(node: Any, path: str, *, words_ok: bool = False) -> None:
    """Refuse, naming its key path, any value of a model's numeric parts that is not a finite
    number: ``true``/``false``, text such as ``"heavy"``, ``nan``, ``inf`` or a 400-digit
    integer (:func:`locopower.numbers.check_number`); ``None`` means "not given"."""
    from locopower.numbers import check_number

    if isinstance(node, dict):
        for k, v in node.items():
            if k not in _WORD_KEYS:
                _check_numbers(v, f"{path}.{k}", words_ok=words_ok)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            _check_numbers(v, f"{path}[{i}]", words_ok=words_ok)
    elif node is not None:
        if words_ok and isinstance(node, str):
            try:
                float(node)
            except ValueError:
                return
        fix = "Regenerate the file with `locopower fit ... --out model.json`."
        check_number(node, path, fix=fix)


def power_from_dict(d: dict[str, Any]) -> PowerModel | PhysicsPowerModel:
    """A power model from its JSON mapping: ``"kind": "physics-skid-steer"`` is the physics
    model, anything else (no ``kind``, as files before it had) the empirical one."""
    if not isinstance(d, dict):
        raise ConfigError(f"power model must be a JSON object, got {type(d).__name__}.")
    if d.get("kind") == PHYSICS_KIND:
        return PhysicsPowerModel.from_dict(d)
    if d.get("kind") not in (None, "empirical"):
        raise ConfigError(
            f"power model kind={d.get('kind')!r} is unknown; expected 'empirical' or "
            f"{PHYSICS_KIND!r}."
        )
    return PowerModel.from_dict(d)


def published_model(straight: StraightMode = "limit") -> XrlModel:
    """The published XRL model (xrl-hexapod.md sections 4 and 7), valid over the tested gaits.

    Speeds 0.08-0.176 m/s (f 0.5-1.1 Hz) and radii 1.198-14.68 m (t_g 0.6-0), plus straight
    motion modelled as ``straight``.
    """
    kin = PUBLISHED_KINEMATICS
    power = PowerModel(
        inner=SidePowerModel(a=ExpCurve(240.6, 1.26, 88.82), b=ExpCurve(-1.40, 0.07, -4.35)),
        outer=SidePowerModel(a=ExpCurve.constant(106.9), b=ExpCurve(9.21, 0.34, -6.12)),
        speed_range_mps=kin.speed_range_mps,
        radius_range_m=kin.radius_range_m,
        straight=straight,
    )
    return XrlModel(
        kinematics=kin,
        power=power,
        name="XRL (published)",
        synthetic=False,
        source="xrl-hexapod.md sections 4 and 7 (published parameters)",
    )
