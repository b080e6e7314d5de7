"""Specific-resistance literature data and the Gabrielli-von Karman comparison chart.

- :mod:`~locopower.literature.dataset`: the literature table shipped with locopower
  (``data/specific_resistance_literature.csv``, provenance in ``data/SOURCES.md``), user robot
  tables, and the power-basis classification used for marking.
- :mod:`~locopower.literature.chart`: :func:`chart_data` (every row and how it is drawn) and
  :func:`plot_chart` (log-log speed vs specific resistance with the limiting line).
"""

from locopower.literature.chart import (
    GVK_A_PER_MPH,
    GVK_A_S_PER_M,
    OWN_GROUP,
    chart_data,
    limiting_line,
    plot_chart,
)
from locopower.literature.dataset import (
    BASIS_CATEGORIES,
    COLUMNS,
    STATUS_VALUES,
    classify_power_basis,
    literature_csv_path,
    load_literature,
    load_robot_csv,
    validate_robot_table,
)

__all__ = [
    "BASIS_CATEGORIES",
    "COLUMNS",
    "GVK_A_PER_MPH",
    "GVK_A_S_PER_M",
    "OWN_GROUP",
    "STATUS_VALUES",
    "chart_data",
    "classify_power_basis",
    "limiting_line",
    "literature_csv_path",
    "load_literature",
    "load_robot_csv",
    "plot_chart",
    "validate_robot_table",
]
