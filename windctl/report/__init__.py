"""Reports and figures: plots (:mod:`~windctl.report.plots`,
:mod:`~windctl.report.sweep_plots`), the reproduction of the paper
(:mod:`~windctl.report.reproduction`), the envelope report
(:mod:`~windctl.report.envelope`), the verdicts on physical loads
(:mod:`~windctl.report.loads`) and live tuning in Jupyter
(:mod:`~windctl.report.interactive`).
"""
