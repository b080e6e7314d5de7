"""locopower: energetics of legged and leg-wheel robots.

Sub-packages
------------
xrl
    XRL hexapod gait clock, kinematic, torque and power models, fitting from logs.
planning
    SBMPO planner, system models, worlds, costs and energy budgets (never imports ``sim``).
sim
    MuJoCo simulation of the Roller-Walker, its gaits, motor model and metrics.
studies
    Parameter sweeps, optimisation and executors (local processes, Dask).
literature
    Specific-resistance literature data and the Gabrielli-von Karman chart.
report
    The reproduction report (``locopower reproduce``).
cli
    Thin command-line layer, one module per command.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("locopower")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
