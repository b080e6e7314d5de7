"""Plots in these tests render off-screen."""

import matplotlib

matplotlib.use("Agg")
