"""Statically stable crawl gait of the Roller-Walker with its wheels locked and used as soles.

Gait (spec study 5): duty factor ``beta = 0.75``, step (stroke) length ``S = 0.18 m``, step
height ``0.05 m``, the standard crawl sequence hind-left, front-left, hind-right, front-right,
legs lifting a quarter period apart. The body moves at the commanded speed ``v``; the period is
``T = S / (beta v)`` (speeds 0.01-0.12 m/s give T = 24-2 s). Each foot stays still on the floor
during stance and swings on a cycloid (zero speed at lift-off and touch-down), height
``H (1 - cos 2 pi u) / 2``.

Static stability: the margin is the signed distance from the centre of mass's ground projection
to the nearest edge of the support polygon (convex hull of the stance feet), positive inside.
With ``beta = 0.75`` exactly one leg swings at any time, and at the two lift-off instants where
the swing passes diagonally (front-left to hind-right, front-right to hind-left) the successive
support triangles share only a diagonal: the margin there cannot exceed zero (the classical
result that 3/4 is the smallest duty factor of a statically stable quadruped crawl). The body
therefore sways (sideways at the gait frequency, fore-aft at twice it, :data:`DEFAULT_SWAY`) to
stay as far inside the triangles as possible between
those instants; ``MARGIN_TOLERANCE_M`` sets how far outside the polygon the measured centre of
mass may pass before the gait counts as having lost its margin. A gait that falls (body drops or
tilts) or loses its margin is reported as such and its metrics are not averaged (NaN).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from locopower.errors import ConfigError
from locopower.sim.kinematics import leg_ik
from locopower.sim.robot import LEG_SIDE, LEGS, Robot

#: Standard crawl sequence (order of lift-off), each leg a quarter period after the previous.
CRAWL_SEQUENCE: tuple[str, ...] = ("HL", "FL", "HR", "FR")
#: How far outside the support polygon [m] the measured centre of mass may pass (the feet are
#: spheres of the wheel radius: their contact patches are not points).
MARGIN_TOLERANCE_M = 0.01
#: Default body sway ``(A_y [m], psi_y [rad], A_x [m], psi_x [rad])``, from a grid search over
#: amplitudes and phases on the default geometry: the largest mean planned margin (5 cm, twice
#: the unswayed 2.7 cm) among the sways whose smallest margin is zero or positive.
DEFAULT_SWAY: tuple[float, float, float, float] = (0.05, math.pi, 0.02, 0.0)
#: Speeds the crawl model is validated for [m/s] (spec study 5).
CRAWL_SPEED_BOUNDS_MPS: tuple[float, float] = (0.01, 0.12)


def support_margin_m(points_xy: NDArray[np.float64], com_xy: NDArray[np.float64]) -> float:
    """Signed distance [m] from ``com_xy`` to the boundary of the convex hull of ``points_xy``.

    Positive inside the support polygon, negative outside. With fewer than three distinct
    support points the polygon has no interior: the result is minus the distance to the
    segment or point.

    Parameters
    ----------
    points_xy
        Ground positions of the supporting feet [m], shape (k, 2).
    com_xy
        Ground projection of the centre of mass [m], shape (2,).
    """
    pts = _unique_rows(np.asarray(points_xy, dtype=float).reshape(-1, 2))
    c = np.asarray(com_xy, dtype=float)
    if pts.shape[0] == 0:
        return -math.inf
    hull = _convex_hull(pts)
    if hull.shape[0] < 3:
        if hull.shape[0] == 1:
            return -float(np.linalg.norm(c - hull[0]))
        return -_segment_distance(c, hull[0], hull[1])
    a = hull
    b = np.roll(hull, -1, axis=0)
    e = b - a
    inward = np.stack([-e[:, 1], e[:, 0]], axis=1) / np.linalg.norm(e, axis=1, keepdims=True)
    signed = np.einsum("ij,ij->i", c - a, inward)
    if np.all(signed >= 0):
        return float(signed.min())
    return -min(_segment_distance(c, p, q) for p, q in zip(a, b, strict=True))


def support_margins_m(
    points_xy: NDArray[np.float64], stance: NDArray[np.bool_], com_xy: NDArray[np.float64]
) -> NDArray[np.float64]:
    """:func:`support_margin_m` of many instants at once (the crawl's per-sample analysis).

    Each instant's support polygon is the convex hull of its stance points. Without forming
    the hull: a pair of stance points ``(i, j)`` is on a hull edge's line when no other stance
    point lies strictly to its right (the edge seen counter-clockwise); the polygon has an
    interior when some such edge has a point strictly to its left. Inside, the margin is the
    smallest signed distance to those edge lines; outside (or for a polygon without interior)
    it is minus the distance to the nearest stance point or segment between two of them (the
    hull's boundary is the nearest of those; segments inside the hull are farther).

    Parameters
    ----------
    points_xy
        Ground positions of every foot [m], shape (n, k, 2).
    stance
        Which feet support at each instant, shape (n, k).
    com_xy
        Ground projection of the centre of mass [m], shape (n, 2).

    Returns
    -------
    numpy.ndarray
        Signed margins [m], shape (n,): ``-inf`` where no foot supports.
    """
    pts = np.asarray(points_xy, dtype=float)
    on = np.asarray(stance, dtype=bool)
    c = np.asarray(com_xy, dtype=float)
    n, k = on.shape
    if pts.shape != (n, k, 2) or c.shape != (n, 2):
        raise ValueError(
            f"shapes {pts.shape}, {on.shape}, {c.shape}: need (n, k, 2), (n, k), (n, 2)"
        )
    tol = 1e-15
    i_idx, j_idx = (a.ravel() for a in np.meshgrid(np.arange(k), np.arange(k), indexing="ij"))
    off = i_idx != j_idx
    i_idx, j_idx = i_idx[off], j_idx[off]  # ordered pairs, (p,) each
    a = pts[:, i_idx]  # (n, p, 2)
    e = pts[:, j_idx] - a
    length = np.hypot(e[..., 0], e[..., 1])
    pair_on = on[:, i_idx] & on[:, j_idx]
    # cross(e, q - a) for every other point q: (n, p, k), > 0 left of the edge
    rel = pts[:, None, :, :] - a[:, :, None, :]
    cross = e[..., None, 0] * rel[..., 1] - e[..., None, 1] * rel[..., 0]
    others = on[:, None, :] & (np.arange(k)[None, None, :] != i_idx[None, :, None])
    others &= np.arange(k)[None, None, :] != j_idx[None, :, None]
    right = np.any(others & (cross < -tol), axis=2)
    left = np.any(others & (cross > tol), axis=2)
    edge = pair_on & (length > 0) & ~right
    interior = np.any(edge & left, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        # signed distance of the CoM to each edge line, positive on the inner (left) side
        rc = c[:, None, :] - a
        signed = (e[..., 0] * rc[..., 1] - e[..., 1] * rc[..., 0]) / length
    signed = np.where(edge, signed, np.inf)
    inside_min = signed.min(axis=1)
    inside = interior & (inside_min >= 0)
    # distance to each stance point and to each segment between two of them
    d_pt = np.where(on, np.hypot(*(pts - c[:, None, :]).transpose(2, 0, 1)), np.inf)
    dd = np.einsum("npd,npd->np", e, e)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.clip(np.einsum("npd,npd->np", rc, e) / dd, 0.0, 1.0)
    t = np.where(dd > 0, t, 0.0)
    d_seg = np.hypot(*(rc - t[..., None] * e).transpose(2, 0, 1))
    d_seg = np.where(pair_on, d_seg, np.inf)
    outside = -np.minimum(d_pt.min(axis=1, initial=np.inf), d_seg.min(axis=1, initial=np.inf))
    return np.where(inside, inside_min, outside)


def _unique_rows(pts: NDArray[np.float64]) -> NDArray[np.float64]:
    """``np.unique(pts, axis=0)`` for a few points (rows sorted by x, then y; exact duplicates
    dropped), without its axis machinery (it was ~half of a crawl run's analysis time)."""
    if pts.shape[0] <= 1:
        return pts
    pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))]
    keep = np.ones(pts.shape[0], dtype=bool)
    keep[1:] = np.any(pts[1:] != pts[:-1], axis=1)
    return pts[keep]


def _convex_hull(pts: NDArray[np.float64]) -> NDArray[np.float64]:
    """Counter-clockwise convex hull (Andrew's monotone chain), collinear points dropped."""
    pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))]
    if pts.shape[0] <= 2:
        return pts

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 1e-15:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 1e-15:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def _segment_distance(c, p, q) -> float:
    d = q - p
    t = np.clip(np.dot(c - p, d) / max(np.dot(d, d), 1e-300), 0.0, 1.0)
    return float(np.linalg.norm(c - (p + t * d)))


@dataclass(frozen=True)
class CrawlGait:
    """Foot and body trajectories of the crawl.

    Parameters
    ----------
    speed_mps
        Commanded body speed [m/s], > 0.
    duty_factor
        Stance fraction of each leg's cycle, in [0.75, 1).
    step_length_m
        Stroke: distance a stance foot moves relative to the body [m].
    step_height_m
        Swing height of the foot [m].
    lateral_reach_m
        Neutral sideways distance from the hip yaw axis to the foot [m].
    sway_m
        Body sway ``(A_y, psi_y, A_x, psi_x)``: ``y = A_y sin(2 pi p + psi_y)``,
        ``x = A_x sin(4 pi p + psi_x)`` with ``p`` the gait phase; ``None`` takes
        :data:`DEFAULT_SWAY`.
    """

    speed_mps: float
    duty_factor: float = 0.75
    step_length_m: float = 0.18
    step_height_m: float = 0.05
    lateral_reach_m: float = 0.30
    sway_m: tuple[float, float, float, float] | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.speed_mps) and self.speed_mps > 0):
            raise ConfigError(f"speed_mps={self.speed_mps!r} must be a finite speed > 0 m/s.")
        if not (0.75 <= self.duty_factor < 1):
            raise ConfigError(
                f"duty_factor={self.duty_factor!r} must lie in [0.75, 1): below 3/4 a "
                "quadruped crawl has two legs in the air and cannot be statically stable."
            )
        for name in ("step_length_m", "step_height_m", "lateral_reach_m"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ConfigError(f"{name}={v!r} must be a finite length > 0 m.")

    @property
    def period_s(self) -> float:
        """Gait period ``S / (beta v)`` [s]."""
        return self.step_length_m / (self.duty_factor * self.speed_mps)

    def sway(self, cfg: Robot) -> tuple[float, float, float, float]:
        """The sway coefficients ``(A_y, psi_y, A_x, psi_x)`` (given, or :data:`DEFAULT_SWAY`)."""
        return DEFAULT_SWAY if self.sway_m is None else self.sway_m

    def plan(
        self, t_s: NDArray[np.float64], cfg: Robot
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_], NDArray[np.float64]]:
        """Planned feet, stance flags and body centre in the world frame.

        Returns
        -------
        feet
            Wheel-centre positions [m], shape (n, 4, 3), legs in :data:`LEGS` order.
        stance
            True where a foot supports, shape (n, 4).
        body
            Body-centre ground position [m], shape (n, 2): ``(v t, 0)`` plus the sway.
        """
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        beta, stroke = self.duty_factor, self.step_length_m
        phase = t / self.period_s
        ay, py, ax, px = self.sway(cfg)
        body = np.stack(
            [
                self.speed_mps * t + ax * np.sin(4 * np.pi * phase + px),
                ay * np.sin(2 * np.pi * phase + py),
            ],
            axis=1,
        )
        feet = np.empty((t.size, 4, 3))
        stance = np.empty((t.size, 4), dtype=bool)
        stride = stroke / beta  # world distance a foot travels per cycle
        for i, leg in enumerate(LEGS):
            x_hip, y_hip = cfg.hip_xy_m(leg)
            y_foot = y_hip + LEG_SIDE[leg] * self.lateral_reach_m
            offset = CRAWL_SEQUENCE.index(leg) / 4.0
            cyc = phase - offset  # cycles since this leg's first lift-off
            k = np.floor(cyc)
            p = cyc - k  # phase within the cycle: swing in [0, 1 - beta)
            swing = p < 1.0 - beta
            u = np.clip(p / (1.0 - beta), 0.0, 1.0)
            # world x at this cycle's lift-off, the rear of the stroke: the hip has then
            # travelled v (k + offset) T = (k + offset) * stride
            x0 = x_hip - stroke / 2 + (k + offset) * stride
            cycloid = u - np.sin(2 * np.pi * u) / (2 * np.pi)
            x_swing = x0 + stride * cycloid
            x_stance = x0 + stride
            feet[:, i, 0] = np.where(swing, x_swing, x_stance)
            feet[:, i, 1] = y_foot
            lift = np.where(swing, self.step_height_m * 0.5 * (1 - np.cos(2 * np.pi * u)), 0.0)
            feet[:, i, 2] = cfg.wheel_radius_m + lift
            stance[:, i] = ~swing
        return feet, stance, body

    def joint_targets(
        self, t_s: NDArray[np.float64], cfg: Robot
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Joint targets and rates (shape (n, 12)) from the analytic IK of the planned feet."""
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        h = 1e-4
        out = [self._ik(tt, cfg) for tt in (t, t + h, t - h)]
        return out[0], (out[1] - out[2]) / (2 * h)

    def _ik(self, t: NDArray[np.float64], cfg: Robot) -> NDArray[np.float64]:
        feet, _, body = self.plan(t, cfg)
        q = np.empty((t.size, 12))
        for i, leg in enumerate(LEGS):
            side = LEG_SIDE[leg]
            hip_x, hip_y = cfg.hip_xy_m(leg)
            x_hip = hip_x + body[:, 0]
            y_hip = hip_y + body[:, 1]
            dx = feet[:, i, 0] - x_hip
            outward = side * (feet[:, i, 1] - y_hip)
            angles = leg_ik(
                np.hypot(dx, outward),
                cfg.ride_height_m - feet[:, i, 2],
                np.arctan2(dx, outward),
                side=side,
                coxa_m=cfg.coxa_length_m,
                thigh_m=cfg.thigh_length_m,
                shank_m=cfg.shank_length_m,
            )
            q[:, 3 * i : 3 * i + 3] = np.stack(angles, axis=1)
        return q

    def planned_margins(self, t_s: NDArray[np.float64], cfg: Robot) -> NDArray:
        """Planned static stability margin [m] at times ``t_s`` (body centre as the CoM)."""
        feet, stance, body = self.plan(t_s, cfg)
        return support_margins_m(feet[:, :, :2], stance, body)
