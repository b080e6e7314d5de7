"""The two implementations of one SBMPO search, called by :mod:`locopower.planning.planner` only:
:mod:`.python` (any model, sampler, world and objective) and :mod:`.compiled` (numba kernel for
the registered models on the built-in worlds)."""
