"""The fast engine: the loops of :mod:`windctl.sim.loops` stepped on the kernels.

The python-control path (:func:`control.input_output_response` on the
interconnected loop) is the reference; this engine runs the *same sampled
loop* — same blocks, same order of evaluation, same kernels of
:mod:`windctl.kernels` — sample by sample with no python-control inside
the step, for the many runs of sweeps and live tuning.  At each sample k
it evaluates the outputs from the state at k and the inputs at k (the
references, the controllers, the actuator, the sensor, the turbine), then
updates every state (the turbine's RK4 step over the held sample, the
controllers' windows or integrals, the ω* filter, the sensor's T_g(k−1)).

With numba installed (``pip install "windctl[fast]"``) and the
environment variable ``WINDCTL_NO_NUMBA`` unset the loop is compiled (and
cached on disk); otherwise it runs as plain Python — same code, same
numbers to round-off.  It stores the signals, not the estimator windows:
the iP's windows are ring buffers of N values.

Controllers are :class:`~windctl.control.IPParams` or
:class:`~windctl.control.PIParams`; an arbitrary
:class:`control.NonlinearIOSystem` stays on the python-control path.

The iP estimators have two forms here: ``"direct"`` (the weighted sums of
the window, O(N) per sample, the form of the python-control block) and
``"sliding"`` (O(1) per sample: running sums Σy, Σjy, Σu, Σiu, Σi²u,
re-synchronised from the window once per window so that round-off cannot
accumulate).  ``estimator_form="auto"`` (default) uses the sliding form for
windows longer than :data:`SLIDING_MIN_N` samples.
"""

import math

import numpy as np
import control as ct

from .. import kernels
from .._checks import check_positive, check_choice, ModelDomainError
from ..control import IPParams, PIParams
from ..control.faults import TorqueFault
from ..control.ip import ip_kernel_arrays, ESTIMATOR_FORMS, SLIDING_MIN_N
from ..control.pi import pi_kernel_arrays
from ..control.discon import DisconControl, MODE_PITCH_MARGIN
from ..control.envelope import controller_arrays, ESTIMATE_OUTPUT
from ..control.references import LOW_WIND_PITCH_RANGE
from ..model.steady import optimal_tip_speed_ratio
from ..model.turbine import load_turbine, domain_error
from ..model.structure import structure_signals
from .loops import (LOW_WIND_OUTPUTS, HIGH_WIND_OUTPUTS, ENVELOPE_SIGNALS,
                    DEFAULT_DT, envelope_start)
from ..model.turbine import (steady_structure_state, structure_kernel_state,
                             structure_start)

__all__ = ["loop_response", "low_wind_response", "high_wind_response",
           "envelope_response", "library_response", "kernels_module",
           "ESTIMATOR_FORMS",
           "SLIDING_MIN_N"]

_ROWS = {name: row for row, name in enumerate(kernels.ROW_SIGNALS
                                               + kernels.SROW_SIGNALS)}
_ROW_NAMES = {row: name for name, row in _ROWS.items()}
_BLOCKS = {kernels.BLK_REFERENCE: "reference", kernels.BLK_PITCH: "pitch",
           kernels.BLK_TORQUE: "torque", kernels.BLK_ACTUATOR: "actuator",
           kernels.BLK_SENSOR: "power_sensor",
           kernels.BLK_TURBINE: "turbine"}


def kernels_module(jit=None):
    """The kernels the engine runs: compiled or plain.

    Parameters
    ----------
    jit : bool or None
        None (default): compiled when numba is available
        (:func:`windctl.kernels.numba_available`), else plain Python;
        True: compiled (ImportError without numba); False: plain Python.

    Returns
    -------
    module : module
        :mod:`windctl.kernels` or its compiled copy.
    """
    if jit is None:
        jit = kernels.numba_available()
    return kernels.compiled() if jit else kernels


def _controller(spec, dt, y0, u0, y_ref0, name, form):
    """(kind, prm, a, b, ybuf, ubuf, st) of a controller for run_loop."""
    if isinstance(spec, IPParams):
        return (kernels.CTRL_IP,) + ip_kernel_arrays(spec, dt, y0, u0,
                                                     y_ref0, form)
    if isinstance(spec, PIParams):
        prm, st = pi_kernel_arrays(spec, dt, u0)
        dummy = np.zeros(2)
        return (kernels.CTRL_PI, prm, dummy, dummy.copy(), dummy.copy(),
                dummy.copy(), st)
    if isinstance(spec, ct.InputOutputSystem):
        raise TypeError(
            f"the fast engine runs windctl's IPParams/PIParams controllers; "
            f"the {name} controller is a {type(spec).__name__} "
            f"({spec.name!r}): use engine='control' for it")
    raise TypeError(f"the {name} controller must be IPParams or PIParams, "
                    f"got {type(spec).__name__}")


def _fault(fault):
    if fault is None:
        return kernels.FAULT_NONE, 0.0, 0.0
    if not isinstance(fault, TorqueFault):
        raise TypeError(f"fault must be a TorqueFault, got "
                        f"{type(fault).__name__}")
    return fault.kernel_kind, fault.value, fault.time


def _grid(T, dt, v):
    T = np.array(T, dtype=float)
    if T.ndim != 1 or T.size < 2:
        raise ValueError("T must be a 1-D time grid with at least two "
                         "points")
    if not np.allclose(np.diff(T), dt):
        raise ValueError(f"T must be uniformly spaced with the sample "
                         f"period dt = {dt:g} s")
    return T, _samples(v, T)


def _samples(x, T):
    """A writable contiguous float copy of `x` broadcast to T (one numba
    signature for every call)."""
    return np.array(np.broadcast_to(np.asarray(x, dtype=float), T.shape))


def _signal(signals, name):
    try:
        return float(signals[name])
    except KeyError:
        raise ValueError(f"the fast engine needs the initial signal "
                         f"{name!r}") from None


_LAW_SIGNALS = {kernels.CTRL_IP: "u (iP law)",
                kernels.CTRL_PI: "u (unsaturated PI output)"}


def _run(loop_kind, T, v, beta, p, substeps, ref, refs, fault, pitch,
         torque, jit, pitch_range=(math.nan, math.nan), signals=None):
    k = kernels_module(jit)
    tp, cp_kind, cp_coeffs = p.kernel_params()
    out = np.full((kernels.N_ROWS, T.size), np.nan)
    sp, ct_coeffs = p.structure_params()
    xs = np.zeros(kernels.XS_SIZE)
    sout = np.full((kernels.N_SROWS, T.size if p.structured
                    else 1), np.nan)
    if p.structured:
        p.check_step(float(T[1] - T[0]) / substeps)
        try:
            x0 = structure_start(p, signals)
        except KeyError as err:
            raise ValueError(f"the fast engine needs the initial signal "
                             f"{err.args[0]!r}") from None
        xs = structure_kernel_state(x0, p)
    # non-finite values are detected and reported by run_loop itself
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        status = k.run_loop(loop_kind, T, v, beta, *pitch_range,
                            refs["omega0"], tp,
                            cp_kind, cp_coeffs, int(substeps), ref[0],
                            ref[1], ref[2], refs["omega_ref"],
                            refs["power_ref"], *fault, refs["sensor0"],
                            *pitch, *torque, out, sp, ct_coeffs, xs,
                            np.zeros((5, kernels.XS_SIZE)), sout)
    block, signal, i, value, offset = status
    if block != kernels.BLK_NONE:
        t = float(T[i]) + offset
        if block == kernels.BLK_TURBINE:
            raise domain_error(signal, t, value, p)
        name = _ROW_NAMES[signal]
        if block == kernels.BLK_PITCH and signal == kernels.ROW_BETA:
            name = _LAW_SIGNALS[pitch[0]]
        elif block == kernels.BLK_TORQUE and signal == kernels.ROW_TG_CMD:
            name = _LAW_SIGNALS[torque[0]]
        raise ModelDomainError(name, float(value),
                               "the block produced a non-finite value", t,
                               block=_BLOCKS[block])
    if p.structured:
        return np.vstack([out, sout])
    return out


def _response(T, out, labels, U, input_labels, name):
    Y = out[[_ROWS[s] for s in labels]]
    return ct.TimeResponseData(T, Y, None, np.atleast_2d(U),
                               output_labels=list(labels),
                               input_labels=list(input_labels),
                               sysname=name)


def low_wind_response(torque, T, v, beta, signals, dt=DEFAULT_DT,
                      turbine=None, fault=None, reference_filter=None,
                      substeps=1, jit=None, estimator_form="auto",
                      name="low-wind", optimal_pitch=False):
    """Response of :func:`windctl.sim.loops.low_wind_loop` on the kernels.

    Parameters
    ----------
    torque : IPParams or PIParams
        Torque controller (y = ω, u = T_g command).
    T : array_like
        Time grid (s), uniform with step `dt`.
    v, beta : array_like
        Wind speed (m/s) and held pitch (deg) at the samples (or scalars).
    signals : dict
        Signal values at t = 0 as for :func:`windctl.sim.loops.initial_state`
        (``v``, ``omega``, ``Tg_cmd``, optionally ``omega_ref``).
    dt, turbine, fault, reference_filter, substeps, name
        As :func:`windctl.sim.loops.low_wind_loop`.
    jit : bool or None
        Compiled or plain kernels (:func:`kernels_module`).
    estimator_form : str
        ``"auto"`` (default), ``"direct"`` or ``"sliding"`` (see the
        module docstring).
    optimal_pitch : bool
        As :func:`windctl.sim.loops.low_wind_loop`: True sets the pitch to
        the best one in :data:`windctl.control.references.LOW_WIND_PITCH_RANGE`
        at each sample's λ (:func:`windctl.kernels.optimal_pitch`); `beta`
        is then not used (pass None).

    Returns
    -------
    resp : control.TimeResponseData
        Outputs :data:`windctl.sim.loops.LOW_WIND_OUTPUTS` (and ``torque_F``
        for an iP; ``beta`` with `optimal_pitch`), inputs ``v`` and
        ``beta`` (``v`` only with `optimal_pitch`), like
        :func:`control.input_output_response` on the loop (no states).

    Raises
    ------
    TypeError
        If the controller is not IPParams or PIParams.
    ModelDomainError
        If a block leaves the model's domain (names block, signal, time).

    Examples
    --------
    >>> from windctl.control import PIParams
    >>> T = 0.05 * np.arange(201)
    >>> r = windctl.sim.fast.low_wind_response(
    ...     PIParams(Kp=5e5, Ki=1e4, u_min=0, u_max=162e3), T, 8.0, 0.0,
    ...     dict(v=8.0, omega=3.15, Tg_cmd=60e3), jit=False)
    >>> r.output_labels[:3], r.outputs["omega"].shape
    (['omega', 'omega_ref', 'Pe'], (201,))
    """
    dt = check_positive("dt", dt)
    check_choice("estimator_form", estimator_form, ESTIMATOR_FORMS)
    p = load_turbine(turbine)
    T, v = _grid(T, dt, v)
    if optimal_pitch:
        lo, hi = LOW_WIND_PITCH_RANGE
        if not p.pitch_min <= lo < hi <= p.pitch_max:
            raise ValueError(
                f"the optimal-pitch range {LOW_WIND_PITCH_RANGE} must lie "
                f"within the pitch limits [{p.pitch_min:g}, "
                f"{p.pitch_max:g}] deg")
        beta, pitch_range = np.full_like(T, lo), (lo, hi)
    else:
        beta, pitch_range = _samples(beta, T), (math.nan, math.nan)
    gain = optimal_tip_speed_ratio(p.pitch_min, p)[0] / p.radius
    if reference_filter is None:
        ref = (gain, -1.0, 0.0)
    else:
        tau = check_positive("reference_filter", reference_filter)
        ref = (gain, math.exp(-dt / tau), gain * _signal(signals, "v"))
    w0 = _signal(signals, "omega")
    q = _controller(torque, dt, w0, _signal(signals, "Tg_cmd"),
                    float(signals.get("omega_ref", w0)), "torque",
                    estimator_form)
    dummy = (kernels.CTRL_PI, np.zeros(kernels.PI_SIZE)) + tuple(
        np.zeros(2) for _ in range(5))
    refs = dict(omega0=w0, omega_ref=math.nan, power_ref=math.nan,
                sensor0=0.0)
    out = _run(kernels.LOOP_LOW, T, v, beta, p, substeps, ref, refs,
               _fault(fault), dummy, q, jit, pitch_range, signals)
    labels = list(LOW_WIND_OUTPUTS) \
        + list(structure_signals(p.structure, p.pitch_actuator)) \
        + (["beta"] if optimal_pitch or p.pitch_actuator != "ideal"
           else []) \
        + (["torque_F"] if isinstance(torque, IPParams) else [])
    if optimal_pitch:
        return _response(T, out, labels, np.atleast_2d(v), ["v"], name)
    return _response(T, out, labels, np.vstack([v, beta]), ["v", "beta"],
                     name)


def high_wind_response(pitch, torque, T, v, signals, dt=DEFAULT_DT,
                       turbine=None, fault=None, omega_ref=None,
                       power_ref=None, substeps=1, jit=None,
                       estimator_form="auto", name="high-wind"):
    """Response of :func:`windctl.sim.loops.high_wind_loop` on the kernels.

    Parameters
    ----------
    pitch, torque : IPParams or PIParams
        Pitch controller (ω → β) and torque controller (P_e,meas → T_g).
    T, v, signals, jit, estimator_form
        As :func:`low_wind_response`; `signals` needs ``omega``, ``beta``,
        ``Tg_cmd``, ``Tg``, ``Pe_meas`` (and optionally ``omega_ref``,
        ``Pe_ref``).
    dt, turbine, fault, omega_ref, power_ref, substeps, name
        As :func:`windctl.sim.loops.high_wind_loop`.

    Returns
    -------
    resp : control.TimeResponseData
        Outputs :data:`windctl.sim.loops.HIGH_WIND_OUTPUTS` (and ``pitch_F``,
        ``torque_F`` for iPs), input ``v``.

    Raises
    ------
    TypeError, ModelDomainError
        As :func:`low_wind_response`.
    """
    dt = check_positive("dt", dt)
    check_choice("estimator_form", estimator_form, ESTIMATOR_FORMS)
    p = load_turbine(turbine)
    T, v = _grid(T, dt, v)
    w_ref = p.omega_rated if omega_ref is None else check_positive(
        "omega_ref", omega_ref)
    p_ref = p.power_rated if power_ref is None else check_positive(
        "power_ref", power_ref)
    w0 = _signal(signals, "omega")
    c_pitch = _controller(pitch, dt, w0, _signal(signals, "beta"),
                          float(signals.get("omega_ref", w0)), "pitch",
                          estimator_form)
    pe0 = _signal(signals, "Pe_meas")
    c_torque = _controller(torque, dt, pe0, _signal(signals, "Tg_cmd"),
                           float(signals.get("Pe_ref", pe0)), "torque",
                           estimator_form)
    refs = dict(omega0=w0, omega_ref=w_ref, power_ref=p_ref,
                sensor0=_signal(signals, "Tg"))
    out = _run(kernels.LOOP_HIGH, T, v, np.zeros_like(T), p, substeps,
               (0.0, -1.0, 0.0), refs, _fault(fault), c_pitch, c_torque,
               jit, signals=signals)
    labels = list(HIGH_WIND_OUTPUTS) \
        + list(structure_signals(p.structure, p.pitch_actuator)) \
        + [
        f"{n}_F" for n, c in (("pitch", pitch), ("torque", torque))
        if isinstance(c, IPParams)]
    return _response(T, out, labels, v, ["v"], name)


_EROWS = {name: row for row, name in enumerate(kernels.EROW_SIGNALS)}
_SROWS = {name: row for row, name in enumerate(kernels.SROW_SIGNALS)}


def _structure_arrays(p, T, w0, v0, tg0, b0, dt, substeps):
    """(sp, ct_coeffs, xs, wk, sout): the structure's arguments of the
    envelope kernels, the state at the steady point (ω, V, T_g, β); the
    step dt/substeps checked against the structure's modes."""
    sp, ct_coeffs = p.structure_params()
    xs = np.zeros(kernels.XS_SIZE)
    if p.structured:
        p.check_step(dt / substeps)
        xs = structure_kernel_state(
            steady_structure_state(p, w0, v0, tg0, b0), p)
    sout = np.full((kernels.N_SROWS, T.size if p.structured
                    else 1), np.nan)
    return sp, ct_coeffs, xs, np.zeros((5, kernels.XS_SIZE)), sout


def envelope_response(control, T, v, substeps=1, jit=None, name="envelope",
                      estimator_form="direct"):
    """Response of :func:`windctl.sim.loops.envelope_loop` on the kernels
    (:func:`windctl.kernels.run_envelope`), started at the steady point of
    the first wind sample.

    `estimator_form` is the iPs' (:data:`ESTIMATOR_FORMS`); its default
    ``"direct"`` is the form of the python-control envelope block (the
    same kernels), so both engines give the same samples.

    Returns
    -------
    resp : control.TimeResponseData
        Outputs :data:`windctl.sim.loops.ENVELOPE_SIGNALS` (the
        structure's signals and, with a wind estimator, ``v_hat`` after
        them, as :func:`windctl.sim.loops.envelope_loop`), input ``v``.

    Raises
    ------
    ModelDomainError
        If the turbine leaves the model's domain (names signal and time).
    """
    if control.torque_block is not None or control.pitch_block is not None:
        raise TypeError("a user's law block (torque_block, pitch_block) runs "
                        "on python-control only: use engine='control'")
    T, v = _grid(T, float(T[1] - T[0]), v)
    dt = float(T[1] - T[0])
    p = control.turbine
    k = kernels_module(jit)
    w0, tg0, b0 = envelope_start(control, v[0])
    args = controller_arrays(control, dt, w0, tg0, b0,
                             estimator_form)
    tp, kind, coeffs = p.kernel_params()
    struct = _structure_arrays(p, T, w0, v[0], tg0, b0, dt, int(substeps))
    out = np.full((kernels.N_EROWS, T.size), np.nan)
    code, i, value, offset = k.run_envelope(T, v, w0, tp, kind, coeffs,
                                            int(substeps), *args, out,
                                            *struct)
    if code != kernels.DOM_OK:
        raise domain_error(code, float(T[i]) + offset, value, p)
    extra = list(structure_signals(p.structure, p.pitch_actuator))
    Y = out[[_EROWS[s] for s in ENVELOPE_SIGNALS]]
    if extra:
        Y = np.vstack([Y, struct[-1][[_SROWS[s] for s in extra]]])
    if control.wind_estimator is not None:
        Y = np.vstack([Y, out[kernels.EROW_V_HAT]])
        extra.append(ESTIMATE_OUTPUT)
    return ct.TimeResponseData(T, Y, None, np.atleast_2d(v),
                               output_labels=list(ENVELOPE_SIGNALS) + extra,
                               input_labels=["v"], sysname=name)


def library_response(control, T, v, substeps=1, jit=None,
                     name="envelope"):
    """Response of the envelope loop with a controller library
    (:class:`windctl.control.discon.DisconControl`) on the fast engine: a
    plain Python loop that calls the library once per sample
    (:meth:`~windctl.control.discon.ControllerLibrary.step`) and steps the
    turbine on the kernels (:func:`windctl.kernels.turbine_step`).

    The same samples as python-control's run of
    :func:`windctl.sim.loops.envelope_loop` (the turbine block and
    :func:`~windctl.control.discon.discon_controller`): at t_k the outputs
    come from ω_k and the held demands; the library sees ω_k, v_k and the
    demands applied at t_k, and its new demands apply from t_{k+1}.

    Returns
    -------
    resp : control.TimeResponseData
        Outputs :data:`windctl.sim.loops.ENVELOPE_SIGNALS`, input ``v``.

    Raises
    ------
    ModelDomainError
        If the turbine leaves the model's domain (names signal and time).
    ControllerLibraryError
        If the library fails (its message and the time).
    """
    T, v = _grid(T, float(T[1] - T[0]), v)
    dt = float(T[1] - T[0])
    p = control.turbine
    k = kernels_module(jit)
    tp, kind, coeffs = p.kernel_params()
    eta, substeps = p.generator_efficiency, int(substeps)
    w, tg, beta = envelope_start(control, v[0])
    if p.structured:
        return _structured_library_response(control, T, v, dt, substeps, k,
                                            w, tg, beta, name)
    out = np.empty((len(ENVELOPE_SIGNALS), T.size))
    lib = control.open(dt)
    try:
        fine, w_ref = lib.fine_pitch + MODE_PITCH_MARGIN, lib.speed_reference
        step, aero, domain = lib.step, k.turbine_aero, k.turbine_domain
        last = T.size - 1
        for i in range(T.size):
            t, vi = float(T[i]), float(v[i])
            code = domain(w, vi, tg, beta, tp)
            if code != kernels.DOM_OK:
                raise domain_error(code, t, kernels.domain_value(
                    code, w, vi, tg, beta), p)
            lam, tt, pt = aero(w, vi, beta, tp, kind, coeffs)
            out[:, i] = (w, w_ref, eta * tg * w, pt, tg, beta, tt, lam,
                         float(beta > fine))
            if i == last:
                break
            demands = step(t, w, vi, tg, beta)
            w, code, value, offset = k.turbine_step(
                w, vi, tg, beta, dt, substeps, tp, kind, coeffs)
            if code != kernels.DOM_OK:
                raise domain_error(code, t + offset, value, p)
            tg, beta = demands
    finally:
        lib.close()
    return ct.TimeResponseData(T, out, None, np.atleast_2d(v),
                               output_labels=list(ENVELOPE_SIGNALS),
                               input_labels=["v"], sysname=name)


def _structured_library_response(control, T, v, dt, substeps, k, w, tg,
                                 beta, name):
    """:func:`library_response` on a structured turbine: the library
    measures the generator speed ω_g."""
    p = control.turbine
    tp, kind, coeffs = p.kernel_params()
    sp, ctc, xs, wk, sout = _structure_arrays(p, T, w, v[0], tg, beta, dt,
                                              substeps)
    eta = p.generator_efficiency
    out = np.empty((len(ENVELOPE_SIGNALS), T.size))
    lib = control.open(dt)
    try:
        fine, w_ref = lib.fine_pitch + MODE_PITCH_MARGIN, lib.speed_reference
        last = T.size - 1
        for i in range(T.size):
            t, vi = float(T[i]), float(v[i])
            code = k.struct_domain(xs, vi, tg, beta, tp, sp)
            if code != kernels.DOM_OK:
                raise domain_error(code, t, k.struct_domain_value(
                    code, xs, vi, tg, beta, sp), p)
            lam, tt, pt, t_lss, thrust, xdd, _, _ = k.struct_outputs(
                xs, vi, tg, beta, tp, kind, coeffs, sp, ctc)
            k.struct_store(sout, i, xs, t_lss, thrust, xdd, tp, sp, beta)
            w_g = float(xs[kernels.XS_OMEGA_G])
            out[:, i] = (xs[kernels.XS_OMEGA], w_ref, eta * tg * w_g, pt, tg,
                         beta, tt, lam, float(beta > fine))
            if i == last:
                break
            demands = lib.step(t, w_g, vi, tg, beta)
            code, value, offset = k.struct_step(
                xs, vi, tg, beta, dt, substeps, tp, kind, coeffs, sp, ctc, wk)
            if code != kernels.DOM_OK:
                raise domain_error(code, t + offset, value, p)
            tg, beta = demands
    finally:
        lib.close()
    extra = list(structure_signals(p.structure, p.pitch_actuator))
    Y = np.vstack([out, sout[[_SROWS[s] for s in extra]]])
    return ct.TimeResponseData(T, Y, None, np.atleast_2d(v),
                               output_labels=list(ENVELOPE_SIGNALS) + extra,
                               input_labels=["v"], sysname=name)


def loop_response(loop, T, v, beta=None, jit=None, estimator_form=None):
    """Run a :class:`windctl.sim.loops.Loop` on the kernels.

    Parameters
    ----------
    loop : Loop
    T : array_like
        Time grid (s), uniform with step ``loop.dt``.
    v : array_like
        Wind speed at the samples (m/s).
    beta : array_like, optional
        The held pitch (deg) of a low-wind loop without optimal pitch.
    jit : bool or None
        Compiled or plain kernels (:func:`kernels_module`).
    estimator_form : str or None
        The iPs' form (:data:`ESTIMATOR_FORMS`); None (default): each
        loop's default, ``"auto"`` for the low- and high-wind loops
        (:func:`low_wind_response`), ``"direct"`` for the envelope loop
        (:func:`envelope_response`).

    Returns
    -------
    resp : control.TimeResponseData
        The outputs and inputs of the python-control loop, by name.

    Raises
    ------
    TypeError
        If a controller is a block (python-control only).
    """
    c = loop.controllers
    if loop.kind == "envelope" and isinstance(c["envelope"], DisconControl):
        return library_response(c["envelope"], T, v,
                                substeps=loop.substeps, jit=jit)
    form = {} if estimator_form is None else dict(
        estimator_form=estimator_form)
    if loop.kind == "envelope":
        return envelope_response(c["envelope"], T, v,
                                 substeps=loop.substeps, jit=jit, **form)
    kw = dict(dt=loop.dt, turbine=loop.turbine, fault=loop.fault,
              substeps=loop.substeps, jit=jit, **form)
    if loop.kind == "low":
        return low_wind_response(c["torque"], T, v, beta, loop.start,
                                 reference_filter=loop.reference_filter,
                                 optimal_pitch=loop.optimal_pitch, **kw)
    return high_wind_response(c["pitch"], c["torque"], T, v, loop.start,
                              **kw)
