"""Specific resistance from measured data: battery voltage/current and speed or distance logs.

- :mod:`~locopower.measurement.log`: read and check a CSV/Parquet log (:func:`read_log`).
- :mod:`~locopower.measurement.steady`: steady-state window, automatic or given.
- :mod:`~locopower.measurement.specific_resistance`: gross and net specific resistance with
  uncertainty (:func:`measure_specific_resistance`).
- :mod:`~locopower.measurement.synthetic`: synthetic logs with a known answer (labelled
  synthetic); :func:`demo_log_path` is the one shipped for ``locopower measure --demo``.
"""

from pathlib import Path

from locopower.measurement.log import (
    LogColumnError,
    LogTimeError,
    LogValueError,
    MeasurementLog,
    read_log,
)
from locopower.measurement.specific_resistance import (
    MeasurementConfig,
    SpecificResistanceResult,
    measure_specific_resistance,
)
from locopower.measurement.steady import SteadyWindow, parse_window, select_steady_window
from locopower.measurement.synthetic import (
    ROLLER_WALKER_BASAL_POWER_W,
    ROLLER_WALKER_MASS_KG,
    SyntheticLogConfig,
    synthetic_log,
    write_synthetic_log,
)

#: File name of the shipped demo log (``measurement/data/``).
DEMO_LOG_NAME = "demo_roller_walker_synthetic.csv"


def demo_log_path() -> Path:
    """Path of the shipped synthetic demo log (``SyntheticLogConfig()`` defaults, seed 0)."""
    from importlib import resources

    return Path(str(resources.files("locopower.measurement") / "data" / DEMO_LOG_NAME))


__all__ = [
    "DEMO_LOG_NAME",
    "ROLLER_WALKER_BASAL_POWER_W",
    "ROLLER_WALKER_MASS_KG",
    "LogColumnError",
    "LogTimeError",
    "LogValueError",
    "MeasurementConfig",
    "MeasurementLog",
    "SpecificResistanceResult",
    "SteadyWindow",
    "SyntheticLogConfig",
    "demo_log_path",
    "measure_specific_resistance",
    "parse_window",
    "read_log",
    "select_steady_window",
    "synthetic_log",
    "write_synthetic_log",
]
