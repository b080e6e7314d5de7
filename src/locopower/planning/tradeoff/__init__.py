"""Energy-time trade-off on the planner's lattice (constrained plans, Pareto front), lower
bounds and gaps, and continuous refinement of lattice plans."""
