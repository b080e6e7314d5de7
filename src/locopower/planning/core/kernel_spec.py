"""What worlds and objectives declare to the compiled backend (OMPL style: objects say what
they provide; the backend reads nothing private and dispatches on no class).

- A world provides :class:`CompiledWorldProvider`: ``compiled_world()`` returns a
  :class:`CompiledWorld` (bounds, inflated circles, polygons, an occupancy image: the very
  arrays its own collision check uses) or ``None`` (it cannot be described so; e.g. a subclass
  that changes the collision rule).
- An objective provides :class:`CompiledObjectiveProvider`: ``compiled_costs_why(model)``
  says why its edge and tie-break costs cannot be tabulated per control ('' when they can: they
  depend on the control, the duration and the edge's initial speed only, never on the pose),
  and ``compiled_heuristic(goal, position_dims, weight)`` returns its heuristic as a
  :class:`CompiledHeuristic`, or a reason string.
- A model's robot declares its edge generator in the registry
  (:attr:`~locopower.planning.models.registry.RobotSpec.kernel`) and feeds it through its own
  public methods (``Unicycle.body_frame_offsets``, ``XrlSystemModel.arc_terms``,
  ``AckermannCar.edge_shapes``, ``DoubleIntegrator.speed_limit_mps``).

Anything that does not provide these is planned by the Python backend, whose ``backend_note``
names what is missing. This module imports nothing heavy and no numba.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "CompiledHeuristic",
    "CompiledObjectiveProvider",
    "CompiledWorld",
    "CompiledWorldProvider",
]


@dataclass(frozen=True, eq=False)
class CompiledWorld:
    """A planar world as the kernel checks it (the arrays of the world's own check).

    Parameters
    ----------
    bounds_m
        ``(x_min, x_max, y_min, y_max)`` [m] or ``None``.
    body_radius_m
        Body radius [m].
    circles
        ``(nc, 3)``: centre ``x, y`` [m] and the squared inflated radius ``(r + body)^2`` [m^2].
    discs
        ``(nc + np, 3)``: circles and the polygons' bounding circles ``x, y, r + body`` [m]
        (the reach filter).
    polygons
        Vertices ``(k_i, 2)`` [m] of each polygon.
    polygon_bounds
        ``(np, 3)``: bounding circle ``x, y`` and squared radius with a margin (a pre-filter).
    clear_tol
        Round-off allowance of the reach filter (scaled by ``1 + |x| + |y|``).
    blocked
        ``(H, W)`` pixels blocked for the body (row 0 at the top), or ``None``.
    grid_origin_m, metres_per_pixel
        The image's lower-left corner [m] and its resolution.
    index
        The grid buckets of ``discs`` (:class:`~locopower.planning.core.spatial.DiscGrid`) the
        reach filter queries; ``None``: built from ``discs``.
    """

    bounds_m: tuple[float, float, float, float] | None
    body_radius_m: float
    circles: NDArray[np.float64]
    discs: NDArray[np.float64]
    polygons: tuple[NDArray[np.float64], ...]
    polygon_bounds: NDArray[np.float64]
    clear_tol: float
    blocked: NDArray[np.bool_] | None = None
    grid_origin_m: tuple[float, float] = (0.0, 0.0)
    metres_per_pixel: float = 1.0
    index: Any = None


@dataclass(frozen=True)
class CompiledHeuristic:
    """An objective's heuristic in a form the kernel evaluates, operation for operation as the
    objective's own scalar heuristic.

    ``kind``: ``"scaled-gap"`` (``params = (scale,)``: scale x the goal gap),
    ``"speed-aware-time"`` (``params = (max_speed_mps, max_accel_mps2)``, the speed read from
    state ``speed_dim``), or ``"bang-bang-box"`` (``params = (x_lo, x_hi, v_lo, v_hi,
    max_accel_mps2)``: minimum time of a double integrator into the goal box), or ``"field"``
    (``params = (rate, x0, y0, 1 / h, nx, ny)``, ``table (ny, nx)`` the distance field's bound
    [m]: rate x max(ball gap, table at the state's cell), 0 outside the table;
    :mod:`locopower.planning.core.field_objective`).
    """

    kind: str
    params: tuple[float, ...]
    speed_dim: int | None = None
    table: Any = None


@runtime_checkable
class CompiledWorldProvider(Protocol):
    """A world the compiled backend can check (see the module docstring)."""

    def compiled_world(self) -> CompiledWorld | None: ...


@runtime_checkable
class CompiledObjectiveProvider(Protocol):
    """An objective whose costs and heuristic the compiled backend can tabulate."""

    def compiled_costs_why(self, model) -> str: ...

    def compiled_heuristic(
        self, goal, position_dims: tuple[int, ...], ball: bool
    ) -> CompiledHeuristic | str: ...


def overridden(obj: object, base: type, names: tuple[str, ...]) -> str:
    """The first of ``names`` that ``type(obj)`` overrides from ``base`` ('' if none): a subclass
    that changes a cost or a check is not described by the base class's declaration."""
    cls = type(obj)
    for name in names:
        if getattr(cls, name) is not getattr(base, name):
            return name
    return ""
