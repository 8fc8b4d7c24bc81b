"""Full-envelope runs: cut-in to cut-out with one controller, any turbine.

The loop is the turbine block and one full-envelope controller
(:mod:`windctl.control.envelope`: the baseline, the iPs or the PIs
with the rule "fine pitch ⇒ torque loop")::

    v ──► turbine ──omega──► controller ──Tg, beta──► turbine
    v ───────────────────► controller   (ω* of the tracking torque laws)

:func:`envelope_loop` builds it with :func:`control.interconnect`;
:func:`envelope_response` runs it with python-control
(``engine="control"``) or on the kernels (``engine="fast"``,
:func:`windctl.kernels.run_envelope`, compiled by numba when installed):
the same samples to round-off.

Scenarios (:data:`ENVELOPE_SCENARIOS`), for any turbine; `duration`
defaults in :data:`DEFAULT_DURATIONS`:

``envelope-ramp``   wind held at cut-in, ramped to cut-out, held, ramped
                    back to cut-in (each ramp 40 % of the run).
``rated-crossing``  harmonic wind around the rated wind speed with the
                    paper's absolute amplitudes (0.2, 2, 1, 0.2 m/s at
                    0.1047, 0.2674, 1.309, 3.696 rad/s, Table III):
                    crossing rated all the time, the hardest case for the
                    switching.
``gust-step``       steps across rated: V_r − 2 → V_r + 3 → V_r − 2 →
                    V_r + 6 → V_r − 2 m/s, each a fifth of the run.

Metrics (:func:`envelope_metrics`) over the whole run: energy captured,
speed tracking against the steady speed of the instantaneous wind, power
error in region 3, time in each region, actuator travel and peak rates.
"""

from dataclasses import dataclass, field

import numpy as np
import control as ct

from .. import kernels
from .._checks import check_choice, check_positive, ModelDomainError
from ..analysis.metrics import error_stats, travel
from ..config import ENGINES, default
from ..control.envelope import (EnvelopeControl, envelope_controller,
                                controller_arrays)
from ..design.baseline import baseline_control
from ..design.envelope import ip_envelope_control, pi_envelope_control
from ..model.steady import (operating_point, optimal_tip_speed_ratio,
                            rated_wind_speed)
from ..model.turbine import turbine_system, load_turbine, domain_error
from ..sim.fast import kernels_module
from ..wind import series_wind, harmonic_wind

__all__ = ["ENVELOPE_SCENARIOS", "ENVELOPE_CONTROLLERS", "DEFAULT_DURATIONS",
           "ENVELOPE_SIGNALS", "envelope_wind", "envelope_control",
           "envelope_loop", "envelope_response", "envelope_metrics",
           "run_envelope", "EnvelopeResult", "operating_region"]

ENVELOPE_SCENARIOS = ("envelope-ramp", "rated-crossing", "gust-step")
ENVELOPE_CONTROLLERS = ("baseline", "ip", "pi")
DEFAULT_DURATIONS = {"envelope-ramp": 1200.0, "rated-crossing": 600.0,
                     "gust-step": 500.0}

#: Signals of :func:`envelope_response` (rows of the fast engine).
ENVELOPE_SIGNALS = ("omega", "omega_ref", "Pe", "Pt", "Tg", "beta", "Tt",
                    "lambda", "mode")
_ROWS = {"omega": kernels.EROW_OMEGA, "omega_ref": kernels.EROW_OMEGA_REF,
         "Pe": kernels.EROW_PE, "Pt": kernels.EROW_PT, "Tg": kernels.EROW_TG,
         "beta": kernels.EROW_BETA, "Tt": kernels.EROW_TT,
         "lambda": kernels.EROW_LAMBDA, "mode": kernels.EROW_MODE}

#: The paper's absolute harmonic amplitudes (m/s): Table III's A_k V_moy.
PAPER_ABSOLUTE_AMPLITUDES = (0.2, 2.0, 1.0, 0.2)


def envelope_wind(scenario, t, turbine=None):
    """The wind speed (m/s) of an envelope scenario on the grid `t`.

    Raises
    ------
    ValueError
        For an unknown scenario.

    Examples
    --------
    >>> t = np.linspace(0.0, 1200.0, 7)
    >>> [round(float(x), 2) for x in envelope_wind("envelope-ramp", t,
    ...                                            "nrel-5mw")]
    [3.0, 9.42, 18.58, 25.0, 18.58, 9.42, 3.0]
    """
    check_choice("scenario", scenario, ENVELOPE_SCENARIOS)
    p = load_turbine(turbine)
    t = np.asarray(t, dtype=float)
    d = t[-1] - t[0]
    v_in, v_out = p.v_cut_in, p.v_cut_out
    if scenario == "envelope-ramp":
        f = np.array([0.0, 0.05, 0.45, 0.55, 0.95, 1.0])
        return series_wind(t, t[0] + d * f,
                           [v_in, v_in, v_out, v_out, v_in, v_in])
    v_r = rated_wind_speed(p)
    if scenario == "rated-crossing":
        amps = np.array(PAPER_ABSOLUTE_AMPLITUDES) / v_r
        return harmonic_wind(t, v_r, amplitudes=amps)
    levels = np.array([-2.0, 3.0, -2.0, 6.0, -2.0]) + v_r
    k = np.minimum(((t - t[0]) / d * 5).astype(int), 4)
    return np.clip(levels[k], v_in, v_out)


def envelope_control(controller, turbine=None, **options):
    """The :class:`EnvelopeControl` of a controller name.

    ``"baseline"``: :func:`windctl.design.baseline.baseline_control`
    (`options`: ``params=BaselineParams(...)``); ``"ip"``:
    :func:`~windctl.design.envelope.ip_envelope_control`; ``"pi"``:
    :func:`~windctl.design.envelope.pi_envelope_control` (e.g.
    ``scheduled=True``).
    """
    check_choice("controller", controller, ENVELOPE_CONTROLLERS)
    factory = {"baseline": baseline_control, "ip": ip_envelope_control,
               "pi": pi_envelope_control}[controller]
    return factory(turbine, **options)


def _start(control, v0):
    op = operating_point(float(v0), control.turbine)
    return op.omega, op.Tg, op.beta


def envelope_loop(control, dt, v0, substeps=1, name="envelope"):
    """The full-envelope loop as a python-control interconnection.

    Parameters
    ----------
    control : EnvelopeControl
    dt : float
        Sample period (s).
    v0 : float
        Wind speed at t = 0 (m/s): the loop starts at its steady point.
    substeps : int
        RK4 steps per sample in the turbine block.

    Returns
    -------
    loop : control.InterconnectedSystem
        Input ``v``; outputs :data:`ENVELOPE_SIGNALS`; ``loop.windctl_x0``
        its initial state.
    """
    if not isinstance(control, EnvelopeControl):
        raise TypeError(f"control must be an EnvelopeControl, got "
                        f"{type(control).__name__}")
    dt = check_positive("dt", dt)
    w0, tg0, b0 = _start(control, v0)
    ctrl = envelope_controller(control, dt, w0, tg0, b0)
    turb = turbine_system(control.turbine, dt=dt, substeps=substeps)
    loop = ct.interconnect(
        [turb, ctrl], inputs=["v"],
        outputs=["omega", "omega_ref", "Pe", "Pt", "Tg", "beta", "Tt",
                 "lambda", "mode"], name=name)
    loop.windctl_x0 = np.concatenate([[w0], ctrl.windctl_x0])
    return loop


def envelope_response(control, T, v, engine=None, substeps=1, jit=None):
    """Run the full-envelope loop on the time grid `T` with wind `v`.

    Parameters
    ----------
    control : EnvelopeControl
    T : array_like
        Uniform time grid (s).
    v : array_like
        Wind speed (m/s) at the samples.
    engine : {"control", "fast"}, optional
        :func:`control.input_output_response` or the kernels; default
        None: ``windctl.config.defaults["run.engine"]``.
    substeps : int
        RK4 steps per sample.
    jit : bool or None
        Fast engine: compiled (numba) or plain kernels, default compiled
        when available.

    Returns
    -------
    signals : dict
        Arrays by name (:data:`ENVELOPE_SIGNALS`), SI, pitch in deg.

    Raises
    ------
    ModelDomainError
        If the run leaves the model's domain (names signal and time).
    """
    engine = check_choice("engine", default("run.engine", engine), ENGINES)
    T = np.asarray(T, dtype=float)
    dt = float(T[1] - T[0])
    if not np.allclose(np.diff(T), dt):
        raise ValueError("T must be uniformly spaced")
    v = np.array(np.broadcast_to(np.asarray(v, dtype=float), T.shape))
    p = control.turbine
    if engine == "control":
        loop = envelope_loop(control, dt, v[0], substeps=substeps)
        resp = ct.input_output_response(loop, T, v, X0=loop.windctl_x0)
        return {name: resp.outputs[name] for name in ENVELOPE_SIGNALS}
    k = kernels_module(jit)
    w0, tg0, b0 = _start(control, v[0])
    args = controller_arrays(control, dt, w0, tg0, b0)
    tp, kind, coeffs = p.kernel_params()
    out = np.full((kernels.N_EROWS, T.size), np.nan)
    code, i, value, offset = k.run_envelope(T, v, w0, tp, kind, coeffs,
                                            int(substeps), *args, out)
    if code != kernels.DOM_OK:
        raise domain_error(code, float(T[i]) + offset, value, p)
    return {name: out[row] for name, row in _ROWS.items()}


def _steady_speed(p, v, lam_opt):
    return np.clip(lam_opt * v / p.radius, p.omega_min, p.omega_rated)


def operating_region(p, signals):
    """Region label per sample from the simulated state.

    ``"3"`` while the pitch is active (mode 1); otherwise ``"2.5"`` if
    ω ≥ 0.99 ω_rated or T_g ≥ 0.999 T_rated, ``"1.5"`` if ω ≤ 1.01 ω_min
    (ω_min > 0), else ``"2"``.
    """
    w, tg = signals["omega"], signals["Tg"]
    out = np.full(w.shape, "2", dtype=object)
    if p.omega_min > 0:
        out[w <= 1.01 * p.omega_min] = "1.5"
    out[(w >= 0.99 * p.omega_rated) | (tg >= 0.999 * p.torque_rated)] = "2.5"
    out[signals["mode"] > 0.5] = "3"
    return out


def envelope_metrics(T, v, signals, turbine):
    """Metrics of a full-envelope run (whole run).

    Returns
    -------
    m : dict
        ``energy_mwh`` (∫P_e dt), ``omega_mae``, ``omega_std``,
        ``omega_rms`` (rad/s,
        against the steady speed clip(λ_opt V/R, ω_min, ω_rated) of the
        instantaneous wind, the same reference for every controller),
        ``omega_max`` (rad/s), ``pe_r3_mae_kw`` (|P_e − P_rated| where the
        wind is above rated), ``pe_max_kw``, ``time_region`` (s per region
        of :func:`operating_region`), ``pitch_travel_deg``,
        ``torque_travel_mnm`` (Σ|ΔT_g|, MN·m, rotor shaft),
        ``pitch_rate_max`` (deg/s), ``torque_rate_max`` (N·m/s).
    """
    p = load_turbine(turbine)
    dt = float(T[1] - T[0])
    lam = optimal_tip_speed_ratio(p.pitch_min, p)[0]
    e = signals["omega"] - _steady_speed(p, v, lam)
    mae, std, rms = error_stats(e)
    r3 = v > rated_wind_speed(p)
    regions = operating_region(p, signals)
    return dict(
        energy_mwh=float(np.trapezoid(signals["Pe"], T) / 3.6e9),
        omega_mae=mae, omega_std=std, omega_rms=rms,
        omega_max=float(np.max(signals["omega"])),
        pe_r3_mae_kw=(float(np.mean(np.abs(signals["Pe"][r3]
                                           - p.power_rated)) / 1e3)
                      if r3.any() else 0.0),
        pe_max_kw=float(np.max(signals["Pe"]) / 1e3),
        time_region={r: float(np.sum(regions == r) * dt)
                     for r in ("1.5", "2", "2.5", "3")},
        pitch_travel_deg=travel(signals["beta"]),
        torque_travel_mnm=travel(signals["Tg"]) / 1e6,
        pitch_rate_max=float(np.max(np.abs(np.diff(signals["beta"]))) / dt),
        torque_rate_max=float(np.max(np.abs(np.diff(signals["Tg"]))) / dt))


@dataclass(frozen=True, eq=False)
class EnvelopeResult:
    """A full-envelope run: time, wind, signals and metrics."""

    scenario: str
    controller: str
    turbine: object
    T: np.ndarray
    v: np.ndarray
    signals: dict
    metrics: dict
    control: EnvelopeControl = field(repr=False, default=None)

    def __repr__(self):
        m = self.metrics
        return (f"EnvelopeResult({self.scenario!r}, {self.controller!r}, "
                f"energy {m['energy_mwh']:.4g} MWh, omega MAE "
                f"{m['omega_mae']:.4g} rad/s)")


def run_envelope(scenario, controller="baseline", turbine="paper-600kw",
                 engine=None, dt=0.05, duration=None, substeps=1,
                 control=None, jit=None, wind=None, **options):
    """Run an envelope scenario with one controller on one turbine.

    Parameters
    ----------
    scenario : str
        One of :data:`ENVELOPE_SCENARIOS`, or with `wind` any label (e.g.
        ``"turbulent"``).
    controller : str
        ``"baseline"``, ``"ip"`` or ``"pi"`` (:func:`envelope_control`).
    turbine : str, TurbineParams
        Default ``"paper-600kw"``.
    engine : {"control", "fast"}, optional
        Default None: ``windctl.config.defaults["run.engine"]``
        ("control", python-control; "fast" for many runs).
    dt : float
        Sample period (s), default 0.05.
    duration : float, optional
        Default :data:`DEFAULT_DURATIONS`.
    substeps : int
    control : EnvelopeControl, optional
        A ready controller (overrides `controller` and `options`).
    jit : bool or None
    wind : array_like, optional
        The wind speed (m/s) on the run's grid ``dt * arange(n)``, n =
        round(duration / dt) + 1, instead of the scenario's (e.g. a
        turbulent record of :func:`windctl.studies.scenarios.load_case_wind`).
    **options
        For the controller factory (:func:`envelope_control`).

    Returns
    -------
    result : EnvelopeResult

    Raises
    ------
    ValueError
        For an unknown scenario (without `wind`) or a `wind` of another
        length than the grid.

    Examples
    --------
    >>> r = run_envelope("gust-step", "baseline", "nrel-5mw", duration=100)
    >>> sorted(r.metrics)[:3]
    ['energy_mwh', 'omega_mae', 'omega_max']
    """
    if wind is None or duration is None:
        check_choice("scenario", scenario, ENVELOPE_SCENARIOS)
    dt = check_positive("dt", dt)
    p = load_turbine(turbine)
    duration = DEFAULT_DURATIONS[scenario] if duration is None else \
        check_positive("duration", duration)
    if duration < 10 * dt:
        raise ValueError("duration must be at least 10 samples")
    if control is None:
        control = envelope_control(controller, p, **options)
    else:
        controller = control.name
    T = dt * np.arange(int(round(duration / dt)) + 1)
    if wind is None:
        v = envelope_wind(scenario, T, p)
    else:
        v = np.asarray(wind, dtype=float)
        if v.shape != T.shape:
            raise ValueError(f"wind has shape {v.shape}; the grid of "
                             f"duration {duration:g} s at dt {dt:g} s has "
                             f"{T.size} samples")
    sig = envelope_response(control, T, v, engine=engine, substeps=substeps,
                            jit=jit)
    bad = [n for n, s in sig.items() if not np.all(np.isfinite(s))]
    if bad:                                  # defensive
        raise ModelDomainError(bad[0], float("nan"),
                               "the simulation produced a non-finite value")
    return EnvelopeResult(scenario=scenario, controller=controller,
                          turbine=p, T=T, v=v, signals=sig,
                          metrics=envelope_metrics(T, v, sig, p),
                          control=control)
