"""Simulation: the closed loops as python-control interconnections
(:mod:`~windctl.sim.loops`, :mod:`~windctl.sim.interconnection`), the
fast engine (:mod:`~windctl.sim.fast`)
and the result of a run (:mod:`~windctl.sim.result`).
"""
