"""Analysis of runs: metrics (:mod:`~windctl.analysis.metrics`), loads and
damage-equivalent loads (:mod:`~windctl.analysis.loads`), statistics
(:mod:`~windctl.analysis.stats`).
"""
