"""Controller design: loop lags (:mod:`~windctl.design.lags`), PI tuning
rules and Ziegler–Nichols (:mod:`~windctl.design.tuning`), the pitch gain
schedule (:mod:`~windctl.design.schedule`) and the baseline's design
(:mod:`~windctl.design.baseline`).
"""
