"""Sampled measurements that the loops feed back.

The electrical power fed back to the high-wind torque controller is the
power measured at the sampling instant t_k, just before the controller
sets the new torque: the torque applied over the last hold interval times
the current speed, through the generator efficiency η:
P_e,meas(k) = η T_g(k−1) ω(k).  This is what a sampled power transducer
reads, and it is what makes the T_g → P_e loop causal: P_e = η T_g ω has
no delay (relative degree 0), so feeding back η T_g(k) ω(k) would be an
algebraic loop.
"""

import numpy as np
import control as ct

from .._checks import check_positive, check_output
from .. import kernels
from ..model.turbine import load_turbine

__all__ = ["power_sensor"]


def power_sensor(dt, turbine=None, name="power_sensor"):
    """Sampled electrical-power measurement η T_g(k−1) ω(k).

    Parameters
    ----------
    dt : float
        Sample period (s), > 0.
    turbine : TurbineParams, optional
        Turbine (its generator efficiency η); default the paper's
        (η = 1).
    name : str
        System name.

    Returns
    -------
    sys : control.NonlinearIOSystem
        Discrete block: inputs ``omega`` (rad/s) and ``Tg`` (applied,
        N·m); output ``Pe_meas`` (W); state ``Tg[k-1]``.

    Examples
    --------
    >>> s = windctl.control.sensors.power_sensor(0.05)
    >>> float(s.output(0, [100e3], [4.6, 120e3])[0])
    460000.0
    """
    dt = check_positive("dt", dt)
    tp = load_turbine(turbine).kernel_params()[0]

    def outfcn(t, x, u, p):
        return np.array([check_output(name, "Pe_meas",
                                      kernels.power_measurement(
                                          float(x[0]), float(u[0]), tp),
                                      t)])

    sys = ct.nlsys(lambda t, x, u, p: np.array([u[1]]), outfcn,
                   inputs=["omega", "Tg"], outputs=["Pe_meas"],
                   states=["Tg[k-1]"], dt=dt, name=name)
    sys.windctl_initial_state = lambda s: np.array([float(s["Tg"])])
    return sys
