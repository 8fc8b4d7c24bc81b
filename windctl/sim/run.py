"""One entry for every loop on either engine: :func:`simulate`.

A :class:`~windctl.sim.loops.Loop` (the paper's low- and high-wind loops,
the whole-envelope loop) runs on python-control
(:func:`control.input_output_response` on its interconnection, the
reference path) or on the fast engine (:func:`windctl.sim.fast.loop_response`,
the same sampled loop on the kernels: the same samples to round-off).
Both give a :class:`control.TimeResponseData` with the loop's named
signals; :mod:`windctl.studies` makes a
:class:`~windctl.sim.result.ScenarioResult` of it.
"""

import numpy as np
import control as ct

from .._checks import check_choice, ModelDomainError
from ..config import ENGINES, default
from .fast import loop_response
from .loops import Loop

__all__ = ["simulate"]


def simulate(loop, T, v, beta=None, engine=None, jit=None):
    """Run a loop on the time grid `T` with the wind `v`.

    Parameters
    ----------
    loop : Loop
        The loop (:class:`windctl.sim.loops.Loop`).
    T : array_like
        Uniform time grid (s) with step ``loop.dt``.
    v : array_like
        Wind speed at the samples (m/s).
    beta : array_like, optional
        The held pitch (deg) of a low-wind loop (its input ``beta``);
        default the turbine's fine pitch.
    engine : {"control", "fast"}, optional
        Default None: ``windctl.config.defaults["run.engine"]``.
    jit : bool or None
        Fast engine: compiled (numba) or plain kernels; default compiled
        when numba is installed.

    Returns
    -------
    resp : control.TimeResponseData
        The loop's outputs and inputs by name (SI, pitch in deg).

    Raises
    ------
    ModelDomainError
        If a block leaves the model's domain (names block, signal, time),
        or a signal is not finite.
    TypeError
        If `loop` is not a Loop.

    Examples
    --------
    >>> from windctl.control import PIParams
    >>> from windctl.sim.loops import Loop
    >>> loop = Loop("low", {"torque": PIParams(Kp=5e5, Ki=1e4, u_min=0,
    ...                                         u_max=162e3)}, None,
    ...             start=dict(v=8.0, omega=3.15, Tg_cmd=60e3))
    >>> T = 0.05 * np.arange(201)
    >>> a = simulate(loop, T, np.full(T.size, 8.0), engine="control")
    >>> b = simulate(loop, T, np.full(T.size, 8.0), engine="fast")
    >>> bool(np.max(np.abs(a.outputs["omega"] - b.outputs["omega"])) < 1e-9)
    True
    """
    if not isinstance(loop, Loop):
        raise TypeError(f"loop must be a windctl.sim.loops.Loop, got "
                        f"{type(loop).__name__}")
    engine = check_choice("engine", default("run.engine", engine), ENGINES)
    T = np.asarray(T, dtype=float)
    v = np.array(np.broadcast_to(np.asarray(v, dtype=float), T.shape))
    if "beta" in loop.inputs:
        beta = np.full_like(T, loop.turbine.pitch_min) if beta is None \
            else np.array(np.broadcast_to(np.asarray(beta, float), T.shape))
    if engine == "fast":
        resp = loop_response(loop, T, v, beta, jit)
    else:
        system = loop.system_at(v[0])
        U = [v, beta] if "beta" in loop.inputs else [v]
        try:
            resp = ct.input_output_response(system, T, U,
                                            X0=loop.initial_state(system))
        finally:                # a controller library's copy and files
            library = getattr(system, "windctl_library", None)
            if library is not None:
                library.close()
    bad = ~np.isfinite(resp.outputs)
    if bad.any():       # defensive: the blocks raise before a NaN appears
        i, k = np.argwhere(bad)[0]
        raise ModelDomainError(resp.output_labels[i], resp.outputs[i, k],
                               "the simulation produced a non-finite value",
                               float(T[k]))
    return resp
