"""MuJoCo simulation of the Roller-Walker leg-wheel quadruped (spec: roller-walker.md).

Single runs: :func:`locopower.sim.api.run_skating_point` and :func:`run_crawl_point` (plain
dicts of metrics, picklable, for studies), or :func:`locopower.sim.skating.simulate_skating`
and :func:`locopower.sim.crawl_sim.simulate_crawl` (a full ``SimResult`` with time series).

Submodules: ``robot`` (Robot: the robot's description, the built-in Roller-Walker read from
``assets/roller_walker.yaml``), ``robot_file`` / ``robot_checks`` (robot files: reading,
checks), ``design`` (design-parameter runs), ``params`` (SimParams: lateral contact law, gear
model, drive overrides, step, integrator; calibrated defaults), ``model`` (MJCF building),
``trajectory`` (skating d(t), theta(t)), ``kinematics`` (leg IK), ``contact`` (rolling
resistance, wheel loads),
``lateral`` (lateral contact laws and the compiled step loop), ``motor`` (DC motor and gear
models), ``metrics`` (powers, epsilons, steady state), ``runner`` (integration loop, RunRecord),
``result`` (SimResult), ``skating`` (one skating run), ``crawl`` (crawl gait, support polygon),
``crawl_sim`` (one crawl run).

Importing this package does not import MuJoCo; the submodules do.
"""

from locopower.sim.api import (
    CRAWL_BOUNDS,
    METRIC_KEYS,
    SKATING_BOUNDS,
    SKATING_DEFAULTS,
    run_crawl_point,
    run_skating_point,
)

__all__ = [
    "CRAWL_BOUNDS",
    "METRIC_KEYS",
    "SKATING_BOUNDS",
    "SKATING_DEFAULTS",
    "run_crawl_point",
    "run_skating_point",
]
