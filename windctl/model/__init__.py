"""The plant: rotor surfaces (:mod:`~windctl.model.rotor`), the analytic
Cp formula (:mod:`~windctl.model.aero`), the turbine and its python-control
block (:mod:`~windctl.model.turbine`), its structural degrees of freedom
(:mod:`~windctl.model.structure`), turbine presets and files
(:mod:`~windctl.model.turbines`), the steady state
(:mod:`~windctl.model.steady`) and
linearisation (:mod:`~windctl.model.linear`).
"""
