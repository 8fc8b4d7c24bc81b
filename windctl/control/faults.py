"""Generator-torque actuator, with the actuator faults of Section IV.C.

The actuator block sits between a torque controller and the turbine:
``Tg_cmd`` (N·m, the controller's command) → ``Tg`` (N·m, applied to the
rotor).  Without a fault it passes the command through.  The faults act
from a given time t_f on:

* loss of efficiency: T_applied = k · T_cmd (paper: k = 0.85);
* bias: T_applied = T_cmd − b (paper: b = 50 kN·m).

The turbine's ``Pe`` output is T_applied · ω: the measured power is the
real one.
"""

from dataclasses import dataclass

import numpy as np
import control as ct

from .._checks import check_finite, check_positive, check_choice, \
    check_output
from .. import kernels

__all__ = ["TorqueFault", "efficiency_fault", "bias_fault",
           "torque_actuator", "FAULT_KINDS"]

FAULT_KINDS = ("efficiency", "bias")


@dataclass(frozen=True)
class TorqueFault:
    """An actuator fault on the generator torque.

    Parameters
    ----------
    kind : str
        ``"efficiency"`` (T = value · T_cmd) or ``"bias"``
        (T = T_cmd − value).
    value : float
        Efficiency factor k (> 0) or bias b (N·m).
    time : float
        Time (s) from which the fault acts (t >= time), default 300.
    """

    kind: str
    value: float
    time: float = 300.0

    def __post_init__(self):
        check_choice("fault kind", self.kind, FAULT_KINDS)
        if self.kind == "efficiency":
            object.__setattr__(self, "value",
                               check_positive("efficiency", self.value))
        else:
            object.__setattr__(self, "value",
                               float(check_finite("bias", self.value)))
        object.__setattr__(self, "time", float(check_finite("time",
                                                            self.time)))

    @property
    def kernel_kind(self):
        """The ``kernels.FAULT_*`` code of this fault."""
        return (kernels.FAULT_EFFICIENCY if self.kind == "efficiency"
                else kernels.FAULT_BIAS)

    def apply(self, t, tg_cmd):
        """Applied torque (N·m) at time t for the command tg_cmd
        (:func:`windctl.kernels.torque_fault`)."""
        return kernels.torque_fault(t, tg_cmd, self.kernel_kind, self.value,
                                    self.time)


def efficiency_fault(k=0.85, time=300.0):
    """Loss of efficiency T = k T_cmd from `time` on (paper: 15 % at 300 s).

    Examples
    --------
    >>> f = windctl.control.faults.efficiency_fault()
    >>> f.apply(299.0, 100e3), f.apply(300.0, 100e3)
    (100000.0, 85000.0)
    """
    return TorqueFault("efficiency", k, time)


def bias_fault(b=50e3, time=300.0):
    """Bias T = T_cmd − b (N·m) from `time` on (paper: 50 kN·m at 300 s)."""
    return TorqueFault("bias", b, time)


def torque_actuator(fault=None, name="actuator"):
    """The generator-torque actuator as a static block.

    Parameters
    ----------
    fault : TorqueFault, optional
        Default None: ideal actuator.
    name : str
        System name.

    Returns
    -------
    sys : control.NonlinearIOSystem
        Static (dt = None): input ``Tg_cmd``, output ``Tg`` (N·m).
    """
    if fault is not None and not isinstance(fault, TorqueFault):
        raise TypeError(f"fault must be a TorqueFault, got "
                        f"{type(fault).__name__}")
    kind, value, time = (kernels.FAULT_NONE, 0.0, 0.0) if fault is None \
        else (fault.kernel_kind, fault.value, fault.time)

    def outfcn(t, x, u, prm):
        return np.array([check_output(name, "Tg", kernels.torque_fault(
            t, float(u[0]), kind, value, time), t)])
    return ct.nlsys(None, outfcn, inputs=["Tg_cmd"], outputs=["Tg"],
                    dt=None, name=name)
