"""Controller design: loop lags (:mod:`~windctl.design.lags`), PI tuning
rules and Ziegler–Nichols (:mod:`~windctl.design.tuning`), the pitch gain
schedule (:mod:`~windctl.design.schedule`), the baseline's design
(:mod:`~windctl.design.baseline`) and that design as a ROSCO ``DISCON.IN``
(:mod:`~windctl.design.discon_in`).
"""
