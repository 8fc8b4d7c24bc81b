"""Studies of many runs: the paper's scenarios
(:mod:`~windctl.studies.scenarios`), whole-envelope runs
(:mod:`~windctl.studies.envelope`), sweeps (:mod:`~windctl.studies.sweep`),
comparisons (:mod:`~windctl.studies.compare`) and the task runner
(:mod:`~windctl.studies.runner`).
"""
