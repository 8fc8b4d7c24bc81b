"""Simulation: the closed loops as python-control interconnections
(:mod:`~windctl.sim.loops`), the fast engine (:mod:`~windctl.sim.fast`)
and the result of a run (:mod:`~windctl.sim.result`).
"""
