"""Controllers as discrete-time python-control blocks.

* :mod:`windctl.control.ip` — the intelligent proportional (iP)
  controller of model-free control, with the estimation of F
* :mod:`windctl.control.pi` — a classic PI with limits and anti-windup
* :mod:`windctl.control.envelope` — full-envelope control: a torque
  law and a pitch law with one switching rule (one python-control block)
* :mod:`windctl.design.baseline` — the industry baseline (ROSCO-like)
  on that block

Both use the error e = y − y* and bind their parameters to the block.
"""

from .ip import (IPParams, IPDesign, ip_design, ip_controller,
                 ip_initial_state, ESTIMATORS)
from .pi import PIParams, pi_controller, ANTI_WINDUP

__all__ = ["IPParams", "IPDesign", "ip_design", "ip_controller",
           "ip_initial_state", "ESTIMATORS", "PIParams", "pi_controller",
           "ANTI_WINDUP"]
