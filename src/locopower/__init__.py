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

__all__ = ["__version__"]


def __getattr__(name: str) -> str:
    # ``__version__`` is looked up on first use (importlib.metadata costs ~30 ms of start-up).
    if name != "__version__":
        raise AttributeError(f"module 'locopower' has no attribute {name!r}")
    from importlib.metadata import PackageNotFoundError, version

    try:
        value = version("locopower")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        value = "0.0.0+unknown"
    globals()["__version__"] = value
    return value
