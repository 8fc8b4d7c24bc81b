"""Closed loops joined with :func:`control.interconnect` and named signals.

Each loop is python-control's interconnection, as an
:class:`~windctl.sim.interconnection.Interconnection` (which solves each
sample's static loop once instead of twice: the same samples).

Low wind (SISO, Section IV.A, the paper's Fig. 3)::

    v ──► reference ──omega_ref──► torque ──Tg_cmd──► actuator ──Tg──► turbine
    beta (held, loop input) ───────────────────────────────────────────► turbine
          turbine ──omega──► torque

High wind (2×2 MIMO, Section IV.B, Fig. 7): pitch → ω and T_g → P_e::

    reference ──omega_ref──► pitch ──beta──► turbine
    reference ──Pe_ref────► torque ──Tg_cmd──► actuator ──Tg──► turbine
    turbine ──omega──► pitch
    turbine ──omega──► power_sensor ◄──Tg── actuator
    power_sensor ──Pe_meas──► torque

The torque controller is fed the sampled power η T_g(k−1) ω(k)
(:func:`windctl.control.sensors.power_sensor`): P_e = η T_g ω has no delay,
so feeding back η T_g(k) ω(k) would be an algebraic loop.

Controllers are given as :class:`~windctl.control.IPParams` or
:class:`~windctl.control.PIParams` (the loop builds the block) or as
any discrete-time block with the loop's signal names — so users can put
their own controller in.  Each block keeps its own parameters (they are
bound at construction, see :mod:`windctl.control`): python-control's
``interconnect`` merges the ``params`` dicts of its blocks, which would make
two controllers share gains.

Every block is discrete-time with the same sample period, except the
static actuator and reference blocks (dt = None); python-control cannot
mix continuous and discrete blocks in one interconnection.
"""

import copy
from dataclasses import dataclass, field

import numpy as np
import control as ct

from .._checks import check_choice, check_positive
from ..control import IPParams, PIParams, ip_controller, pi_controller
from ..control.discon import DisconControl, discon_controller
from ..control.envelope import (EnvelopeControl, envelope_controller,
                                ESTIMATE_OUTPUT)
from ..control.faults import torque_actuator
from ..control.sensors import power_sensor
from ..control.references import (optimal_speed_reference, rated_reference,
                                  optimal_pitch_reference)
from ..model.steady import operating_point
from ..model.turbine import (load_turbine, turbine_system,
                             steady_structure_state)
from ..model.structure import structure_signals
from .interconnection import interconnect

__all__ = ["Loop", "LOOP_KINDS", "low_wind_loop", "high_wind_loop",
           "envelope_loop", "envelope_start", "initial_state", "wiring",
           "LOW_WIND_OUTPUTS", "HIGH_WIND_OUTPUTS", "ENVELOPE_SIGNALS",
           "DEFAULT_DT"]

#: Default sample period (s); see :mod:`windctl.studies.scenarios` for why.
DEFAULT_DT = 0.05

LOW_WIND_OUTPUTS = ("omega", "omega_ref", "Pe", "Pt", "Tg_cmd", "Tg",
                    "Tt", "lambda")
HIGH_WIND_OUTPUTS = ("omega", "omega_ref", "Pe", "Pe_meas", "Pe_ref", "Pt",
                     "Tg_cmd", "Tg", "beta", "Tt", "lambda")
#: Outputs of :func:`envelope_loop` (``mode`` is 1 while the pitch acts).
ENVELOPE_SIGNALS = ("omega", "omega_ref", "Pe", "Pt", "Tg", "beta", "Tt",
                    "lambda", "mode")
#: The kinds of :class:`Loop`.
LOOP_KINDS = ("low", "high", "envelope")


def _controller(spec, dt, y, y_ref, u, name):
    if isinstance(spec, IPParams):
        return ip_controller(spec, dt, y=y, y_ref=y_ref, u=u, name=name)
    if isinstance(spec, PIParams):
        return pi_controller(spec, dt, y=y, y_ref=y_ref, u=u, name=name)
    if isinstance(spec, ct.NonlinearIOSystem):
        missing = {y, y_ref} - set(spec.input_labels) or (
            {u} - set(spec.output_labels))
        if missing:
            raise ValueError(
                f"the {name} controller block must have inputs {y!r}, "
                f"{y_ref!r} and output {u!r}; missing {sorted(missing)}")
        if spec.dt != dt:
            raise ValueError(f"the {name} controller block has dt = "
                             f"{spec.dt}, the loop dt = {dt}")
        return spec
    raise TypeError(f"the {name} controller must be IPParams, PIParams or a "
                    f"NonlinearIOSystem, got {type(spec).__name__}")


def _extra_outputs(*blocks):
    return [s for b in blocks for s in b.output_labels
            if s not in ("Tg_cmd", "beta")]


def low_wind_loop(torque, dt=DEFAULT_DT, turbine=None, fault=None,
                  reference_filter=None, substeps=1, name="low-wind",
                  optimal_pitch=False):
    """The SISO low-wind loop: T_g from the speed error, pitch held (or
    set to the best pitch at the measured λ).

    Parameters
    ----------
    torque : IPParams, PIParams or control.NonlinearIOSystem
        The torque controller (inputs ``omega``, ``omega_ref``; output
        ``Tg_cmd`` in N·m).
    dt : float, optional
        Sample period (s), default :data:`DEFAULT_DT`.
    turbine : TurbineParams, optional
        Default the paper's turbine.
    fault : TorqueFault, optional
        Actuator fault on T_g; default none.
    reference_filter : float, optional
        Time constant (s) of a low-pass filter on ω* (default none, as the
        paper).
    substeps : int, optional
        RK4 steps per sample in the turbine block.
    name : str, optional
        System name.
    optimal_pitch : bool, optional
        Default False: the pitch is a loop input (held, as windctl reads
        the paper).  True: β = argmax Cp(λ, β) over [0°, 2°] at the
        turbine's measured λ, from the static block
        :func:`windctl.control.references.optimal_pitch_reference` (the paper's
        "β varies between 0 and 2 degrees … to recover the maximum
        energy"); the loop then has the input ``v`` only and outputs
        ``beta`` too.  With the turbine's second-order pitch actuator the
        held input or the optimal pitch is the command ``beta_cmd`` and
        the loop outputs ``beta`` (the actuator's angle), ``beta_cmd``
        and ``beta_rate``.

    Returns
    -------
    loop : control.InterconnectedSystem
        Inputs ``v`` (m/s) and ``beta`` (deg); outputs
        :data:`LOW_WIND_OUTPUTS` and the controller's extra outputs
        (e.g. ``torque_F``, the iP's estimate of F).

    Examples
    --------
    >>> from windctl.control import PIParams
    >>> loop = windctl.sim.loops.low_wind_loop(PIParams(Kp=5e5, Ki=1e4))
    >>> loop.input_labels
    ['v', 'beta']
    """
    dt = check_positive("dt", dt)
    p = load_turbine(turbine)
    ctrl = _controller(torque, dt, "omega", "omega_ref", "Tg_cmd", "torque")
    blocks = [turbine_system(p, dt=dt, substeps=substeps),
              optimal_speed_reference(p, dt=dt, filter_tau=reference_filter),
              _measuring(ctrl, p), torque_actuator(fault)]
    inputs = ["v", "beta"]
    outputs = list(LOW_WIND_OUTPUTS) + list(structure_signals(
        p.structure, p.pitch_actuator))
    actuated = p.pitch_actuator != "ideal"
    if optimal_pitch:
        blocks.append(_commanding(optimal_pitch_reference(p), p))
        inputs = ["v"]
    elif actuated:                 # the held input is the command
        blocks.append(ct.nlsys(None, lambda t, x, u, params: u,
                               inputs=["beta_in"], outputs=["beta_cmd"],
                               dt=dt, name="pitch_command"))
    if optimal_pitch or actuated:
        outputs += ["beta"]
    return interconnect(
        blocks, inplist=["v", "beta_in"][:len(inputs)] if actuated
        else None, inputs=inputs, outputs=outputs + _extra_outputs(ctrl),
        name=name)


def high_wind_loop(pitch, torque, dt=DEFAULT_DT, turbine=None, fault=None,
                   omega_ref=None, power_ref=None, substeps=1,
                   name="high-wind"):
    """The 2×2 MIMO high-wind loop: pitch → ω and T_g → P_e.

    Parameters
    ----------
    pitch : IPParams, PIParams or control.NonlinearIOSystem
        Pitch controller (inputs ``omega``, ``omega_ref``; output ``beta``
        in degrees).
    torque : IPParams, PIParams or control.NonlinearIOSystem
        Torque controller (inputs ``Pe_meas``, ``Pe_ref``; output
        ``Tg_cmd``).
    dt, turbine, fault, substeps, name
        As :func:`low_wind_loop`.
    omega_ref, power_ref : float, optional
        References (rad/s, W); default the turbine's ω_rated and P_rated.

    Returns
    -------
    loop : control.InterconnectedSystem
        Input ``v`` (m/s); outputs :data:`HIGH_WIND_OUTPUTS` and the
        controllers' extra outputs (``pitch_F``, ``torque_F`` for iPs).
    """
    dt = check_positive("dt", dt)
    p = load_turbine(turbine)
    c_pitch = _controller(pitch, dt, "omega", "omega_ref", "beta", "pitch")
    c_torque = _controller(torque, dt, "Pe_meas", "Pe_ref", "Tg_cmd",
                           "torque")
    blocks = [turbine_system(p, dt=dt, substeps=substeps),
              rated_reference(p, omega_ref, power_ref),
              _commanding(_measuring(c_pitch, p), p), c_torque,
              torque_actuator(fault), _measuring(power_sensor(dt, p), p)]
    return interconnect(
        blocks, inputs=["v"],
        outputs=list(HIGH_WIND_OUTPUTS)
        + list(structure_signals(p.structure, p.pitch_actuator))
        + _extra_outputs(c_pitch, c_torque),
        name=name)


def envelope_start(control, v0):
    """(ω, T_g, β) of the steady point at wind `v0` where the envelope loop
    starts (:func:`windctl.model.steady.operating_point`)."""
    op = operating_point(float(v0), control.turbine,
                         envelope=False)
    return op.omega, op.Tg, op.beta


def _measuring(block, turbine):
    """`block` measuring the generator speed ``omega_g`` instead of
    ``omega`` when the turbine has a structure (a shallow copy with the
    input renamed: ``update_names`` replaces the copy's signal index, the
    block's own is untouched; the block itself otherwise)."""
    if turbine.structure == "rigid" or "omega" not in block.input_labels:
        return block
    renamed = copy.copy(block)       # shallow: a library block holds ctypes
    renamed.update_names(inputs=["omega_g" if n == "omega" else n
                                 for n in block.input_labels])
    return renamed


def _commanding(block, turbine):
    """`block` with its output ``beta`` renamed ``beta_cmd`` when the
    turbine has the second-order pitch actuator (whose output ``beta`` is
    the angle the rotor sees; a shallow copy as :func:`_measuring`)."""
    if turbine.pitch_actuator == "ideal" or "beta" not in block.output_labels:
        return block
    renamed = copy.copy(block)
    renamed.update_names(outputs=["beta_cmd" if n == "beta" else n
                                  for n in block.output_labels])
    return renamed


def _turbine_x0(turbine, w0, v0, tg0, b0):
    """The turbine block's initial state at the steady point (ω, V, T_g,
    β): ``[ω]`` for the rigid turbine."""
    if not turbine.structured:
        return [w0]
    return list(steady_structure_state(turbine, w0, v0, tg0, b0))


def envelope_loop(control, dt, v0, substeps=1, name="envelope"):
    """The full-envelope loop as a python-control interconnection::

        v ──► turbine ──omega──► controller ──Tg, beta──► turbine
        v ───────────────────► controller   (ω* of the tracking torque laws)

    Parameters
    ----------
    control : EnvelopeControl or DisconControl
        The whole-envelope controller (:mod:`windctl.control.envelope`), or
        a controller library with its DISCON.IN
        (:class:`windctl.control.discon.DisconControl`: the block of
        :func:`~windctl.control.discon.discon_controller` on a fresh copy
        of the library, ``loop.windctl_library``).
    dt : float
        Sample period (s).
    v0 : float
        Wind speed at t = 0 (m/s): the loop starts at its steady point.
    substeps : int
        RK4 steps per sample in the turbine block.
    name : str

    Returns
    -------
    loop : control.InterconnectedSystem
        Input ``v``; outputs :data:`ENVELOPE_SIGNALS` (and the turbine's
        structural signals,
        :func:`~windctl.model.structure.structure_signals`, and the wind
        estimate ``v_hat`` (m/s) of a controller with a wind estimator);
        ``loop.windctl_x0`` its initial state.  With a structured turbine
        the controller measures the generator speed ``omega_g``.

    Examples
    --------
    >>> from windctl.design.baseline import baseline_control
    >>> loop = windctl.sim.loops.envelope_loop(baseline_control(), 0.05, 8.0)
    >>> loop.input_labels, loop.output_labels[-1]
    (['v'], 'mode')
    """
    if isinstance(control, DisconControl):
        return _library_loop(control, check_positive("dt", dt), v0,
                             substeps, name)
    if not isinstance(control, EnvelopeControl):
        raise TypeError(f"control must be an EnvelopeControl or a "
                        f"DisconControl, got {type(control).__name__}")
    dt = check_positive("dt", dt)
    w0, tg0, b0 = envelope_start(control, v0)
    p = control.turbine
    ctrl = envelope_controller(control, dt, w0, tg0, b0)
    turb = turbine_system(p, dt=dt, substeps=substeps)
    laws = [_measuring(b, p) for b in (control.torque_block,
                                       control.pitch_block)
            if b is not None]
    loop = interconnect([turb, _commanding(_measuring(ctrl, p), p),
                            *laws], inputs=["v"],
                           outputs=list(ENVELOPE_SIGNALS)
                           + list(structure_signals(p.structure,
                                                    p.pitch_actuator))
                           + _estimate_outputs(control),
                           name=name)
    loop.windctl_x0 = np.concatenate(
        [_turbine_x0(p, w0, v0, tg0, b0), ctrl.windctl_x0]
        + [np.asarray(getattr(b, "windctl_x0", np.zeros(b.nstates)), float)
           for b in laws])
    return loop


def _estimate_outputs(control):
    """``["v_hat"]`` for a controller with a wind estimator, else []."""
    return [] if control.wind_estimator is None else [ESTIMATE_OUTPUT]


def _library_loop(control, dt, v0, substeps, name):
    """The envelope loop with a controller library
    (:func:`windctl.control.discon.discon_controller` on a fresh
    :meth:`DisconControl.open`); ``loop.windctl_library`` is the library,
    closed by :func:`windctl.sim.run.simulate` after the run."""
    w0, tg0, b0 = envelope_start(control, v0)
    p = control.turbine
    _check_actuator("library", p)
    turb = turbine_system(p, dt=dt, substeps=substeps)
    lib = control.open(dt)
    ctrl = discon_controller(lib, w0, tg0, b0)
    loop = interconnect([turb, _measuring(ctrl, p)], inputs=["v"],
                           outputs=list(ENVELOPE_SIGNALS)
                           + list(structure_signals(p.structure)),
                           name=name)
    loop.windctl_x0 = np.concatenate([_turbine_x0(p, w0, v0, tg0, b0),
                                      ctrl.windctl_x0])
    loop.windctl_library = lib
    return loop


def _check_actuator(kind, turbine):
    """Refuse the second-order pitch actuator with a controller library
    (``kind`` ``"library"``: ROSCO has its own, the DISCON.IN's
    ``PA_Mode``)."""
    if turbine.pitch_actuator == "ideal" or kind != "library":
        return
    raise ValueError(f"pitch_actuator {turbine.pitch_actuator!r} is not "
                     "available with a controller library (ROSCO's own is "
                     "its DISCON.IN's PA_Mode)")


@dataclass(frozen=True, eq=False)
class Loop:
    """A closed loop as both engines run it.

    One description for python-control (:meth:`system`, :meth:`initial_state`)
    and for the fast engine (:func:`windctl.sim.fast.loop_response`), so
    that an option of a loop is written once;
    :func:`windctl.sim.run.simulate` runs it on either.

    Attributes
    ----------
    kind : {"low", "high", "envelope"}
        The paper's SISO low-wind loop (:func:`low_wind_loop`), its 2×2
        high-wind loop (:func:`high_wind_loop`) or the whole-envelope loop
        (:func:`envelope_loop`).
    controllers : dict
        ``{"torque": c}`` (low), ``{"pitch": c, "torque": c}`` (high) with
        c an :class:`~windctl.control.IPParams`,
        :class:`~windctl.control.PIParams` or (python-control only) a
        block; ``{"envelope": EnvelopeControl}`` or ``{"envelope":
        DisconControl}`` (a compiled controller library, e.g. ROSCO's:
        :mod:`windctl.control.discon`).
    turbine : TurbineParams
    dt : float
        Sample period (s).
    start : dict
        Signal values at t = 0 (:func:`initial_state`); the envelope loop
        starts at the steady point of the first wind sample instead.
    fault : TorqueFault, optional
    reference_filter : float, optional
        Low wind: time constant of the ω* filter (s).
    optimal_pitch : bool
        Low wind: the pitch from the measured λ instead of a held input.
    substeps : int
        RK4 steps per sample of the turbine.
    """

    kind: str
    controllers: dict
    turbine: object
    dt: float = DEFAULT_DT
    start: dict = field(default_factory=dict)
    fault: object = None
    reference_filter: float = None
    optimal_pitch: bool = False
    substeps: int = 1

    def __post_init__(self):
        check_choice("loop kind", self.kind, LOOP_KINDS)
        object.__setattr__(self, "dt", check_positive("dt", self.dt))
        object.__setattr__(self, "turbine", load_turbine(self.turbine))
        need = {"low": ("torque",), "high": ("pitch", "torque"),
                "envelope": ("envelope",)}[self.kind]
        if not isinstance(self.controllers, dict) \
                or sorted(self.controllers) != sorted(need):
            raise ValueError(f"a {self.kind!r} loop needs the controllers "
                             f"{need}, got {self.controllers!r}")
        _check_actuator("library" if isinstance(
            self.controllers.get("envelope"), DisconControl) else self.kind,
            self.turbine)

    @property
    def inputs(self):
        """The loop's inputs: ``["v", "beta"]`` for the low-wind loop with
        a held pitch, else ``["v"]``."""
        held = self.kind == "low" and not self.optimal_pitch
        return ["v", "beta"] if held else ["v"]

    def system(self):
        """The python-control interconnection of this loop."""
        c, p = self.controllers, self.turbine
        if self.kind == "low":
            return low_wind_loop(c["torque"], dt=self.dt, turbine=p,
                                 fault=self.fault,
                                 reference_filter=self.reference_filter,
                                 substeps=self.substeps,
                                 optimal_pitch=self.optimal_pitch)
        if self.kind == "high":
            return high_wind_loop(c["pitch"], c["torque"], dt=self.dt,
                                  turbine=p, fault=self.fault,
                                  substeps=self.substeps)
        raise ValueError("the envelope loop starts at the first wind "
                         "sample: use system_at(v0)")

    def system_at(self, v0):
        """The python-control interconnection, started at wind `v0` (m/s)
        for the envelope loop."""
        if self.kind != "envelope":
            return self.system()
        return envelope_loop(self.controllers["envelope"], self.dt, v0,
                             substeps=self.substeps)

    def initial_state(self, system):
        """The initial state of :meth:`system_at` (:func:`initial_state`
        from :attr:`start`; the envelope loop carries its own)."""
        if self.kind == "envelope":
            return system.windctl_x0
        return initial_state(system, self.start)


def initial_state(loop, signals, extra=None):
    """The loop's initial state from the values of its signals at t = 0.

    Each windctl block knows how to start from its signals (the turbine
    from ``omega``; an iP as if it had seen its y and u for a whole
    window; a PI without bump from its output).

    Parameters
    ----------
    loop : control.InterconnectedSystem
    signals : dict
        Signal values at t = 0, e.g. ``{"v": 7, "omega": 2.76,
        "Tg_cmd": 45e3, "beta": 0, "Pe": ...}``.
    extra : dict, optional
        Initial states of other blocks with states, by block name.

    Returns
    -------
    x0 : ndarray

    Raises
    ------
    ValueError
        If a block with states is neither a windctl block nor in `extra`,
        or a needed signal is missing.
    """
    extra = {} if extra is None else extra
    parts = []
    for sys in loop.syslist:
        if sys.name in extra:
            parts.append(np.atleast_1d(np.asarray(extra[sys.name], float)))
        elif sys.nstates == 0:
            continue
        elif sys.name == "turbine" or hasattr(sys, "windctl_initial_state"):
            try:
                x = ([signals["omega"]] if not hasattr(
                    sys, "windctl_initial_state")
                    else sys.windctl_initial_state(signals))
            except KeyError as err:
                raise ValueError(f"initial_state: block {sys.name!r} needs "
                                 f"the signal {err.args[0]!r}") from None
            parts.append(np.asarray(x, dtype=float))
        else:
            raise ValueError(f"block {sys.name!r} has {sys.nstates} states: "
                             "give them in extra={name: x0}")
        if parts[-1].size != sys.nstates:
            raise ValueError(f"initial state of {sys.name!r} has "
                             f"{parts[-1].size} values, needs {sys.nstates}")
    return np.concatenate(parts) if parts else np.zeros(0)


def wiring(loop):
    """The connections of an interconnected system, by block and signal.

    Parameters
    ----------
    loop : control.InterconnectedSystem

    Returns
    -------
    edges : list of (str, str)
        Sorted ``(source, destination)`` pairs such as
        ``("turbine.omega", "torque.omega")``; external inputs appear as
        ``("input.v", "turbine.v")``.

    Examples
    --------
    >>> from windctl.control import PIParams
    >>> loop = windctl.sim.loops.low_wind_loop(PIParams(Kp=5e5, Ki=1e4))
    >>> ("actuator.Tg", "turbine.Tg") in windctl.sim.loops.wiring(loop)
    True
    """
    ins = [f"{s.name}.{lab}" for s in loop.syslist for lab in s.input_labels]
    outs = [f"{s.name}.{lab}" for s in loop.syslist
            for lab in s.output_labels]
    edges = [(outs[j], ins[i]) for i, j in zip(*np.nonzero(loop.connect_map))]
    edges += [(f"input.{loop.input_labels[j]}", ins[i])
              for i, j in zip(*np.nonzero(loop.input_map))]
    return sorted(edges)
