"""XRL hexapod: Buehler gait clock, kinematic, torque and power models, and fitting from logs.

Modules
-------
clock
    Buehler clock: each leg's angle and angular velocity for a gait [f, t_g, d_f, phi_0, phi_s].
kinematics, power_model, torque, curves
    ``v(f)``, ``rho(t_g)``; per-side ``P = a(rho) v + b(rho)``; ``tau(rho) = A exp(-B rho) + C``;
    every model states its validity range and refuses to extrapolate unless asked.
model
    :class:`~locopower.xrl.model.XrlModel` and its JSON file; the published model is
    :func:`locopower.xrl.model.published_model`.
logs
    Reading summary tables and raw time series (CSV/Parquet) into per-trial side power/torque.
fitting, curvefit
    :func:`~locopower.xrl.fitting.fit_xrl_models` -> :class:`~locopower.xrl.fitting.FitReport`.
synthetic
    Seeded SYNTHETIC logs from a known model (clearly labelled), shipped in ``locopower/data``.
plots
    Power surface, power versus speed, energy per metre, torque, kinematics, clock, fit plots.
"""
