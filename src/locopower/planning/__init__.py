"""Sampling-Based Model Predictive Optimization (SBMPO) and energy-aware planning.

Separation (as in OMPL): a *system model* (propagation and state validity), a *problem* (start,
goal region, world, objective, control samples) and the *planner* (implicit grid, limits). This
package never imports :mod:`locopower.sim`.
"""
