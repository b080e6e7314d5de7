"""XRL hexapod: Buehler gait clock, kinematic, torque and power models, and fitting from logs.

The published model (xrl-hexapod.md, sections 4 and 7) is available as
:func:`locopower.xrl.model.published_model`.
"""
