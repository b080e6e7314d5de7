"""Scenarios: the YAML schema (:mod:`.schema`, :mod:`.sections`), loading (:mod:`.loading`),
running (:mod:`.running`: plan, compare, battery, recharging), the reference problems A-D
(:mod:`.reference`) and the built-in scenario files (``*.yaml`` in this folder)."""
