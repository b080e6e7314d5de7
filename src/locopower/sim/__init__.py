"""MuJoCo simulation of the Roller-Walker leg-wheel quadruped (spec: roller-walker.md).

Single runs: :func:`locopower.sim.api.run_skating_point` (plain dict of metrics, picklable, for
studies) or :func:`locopower.sim.skating.simulate_skating` (full :class:`SimResult` with time
series). Submodules: ``model`` (geometry, MJCF loading), ``trajectory`` (skating d(t), theta(t)),
``kinematics`` (leg IK), ``contact`` (rolling resistance, wheel loads), ``motor`` (DC motor
model), ``metrics`` (powers, epsilons, steady state), ``skating`` (one run).

Importing this package does not import MuJoCo; the submodules do.
"""

from locopower.sim.api import (
    METRIC_KEYS,
    SKATING_BOUNDS,
    SKATING_DEFAULTS,
    run_skating_point,
)

__all__ = ["METRIC_KEYS", "SKATING_BOUNDS", "SKATING_DEFAULTS", "run_skating_point"]
