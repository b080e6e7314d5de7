"""The search core: interfaces, problem, config, result, search rules, goal distance, samplers,
worlds and generic objectives. Imports nothing from the backends, models, energy or scenarios."""
