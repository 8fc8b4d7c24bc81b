"""Reference blocks: the speed and power set-points of the loops.

* Low wind: ω* = λ_opt V / R, the speed of maximum power capture, from the
  measured wind (optionally low-pass filtered; the paper does not filter).
* High wind: the rated speed ω_rated and the rated power P_rated.
* Low-wind pitch (an option, off by default): the paper's "β varies between
  0 and 2 degrees … to recover the maximum energy", read as
  β = argmax Cp(λ, β) over β ∈ [0°, 2°] at the measured λ, on the
  turbine's own rotor surface (:func:`optimal_pitch`, block
  :func:`optimal_pitch_reference`).
"""

import math

import numpy as np
import control as ct

from .. import kernels
from .._checks import check_positive, check_output
from ..model.aero import CpCoefficients
from ..model.steady import optimal_tip_speed_ratio
from ..model.turbine import load_turbine

__all__ = ["optimal_speed_reference", "rated_reference", "optimal_pitch",
           "optimal_pitch_reference", "LOW_WIND_PITCH_RANGE"]

#: Pitch range (deg) of the low-wind optimal-pitch option: the paper's
#: "β varies between 0 and 2 degrees".
LOW_WIND_PITCH_RANGE = (0.0, 2.0)


def optimal_speed_reference(turbine=None, dt=None, filter_tau=None,
                            lambda_opt=None, name="reference"):
    """The optimal-λ speed reference ω* = λ_opt V / R as a block.

    Parameters
    ----------
    turbine : TurbineParams, optional
        Turbine (radius, Cp surface, fine pitch); default the paper's.
    dt : float, optional
        Sample period (s); needed with `filter_tau`.
    filter_tau : float, optional
        Time constant (s) of a first-order low-pass filter on ω*
        (exact discretisation y_k = a y_{k−1} + (1 − a) r_k,
        a = exp(−dt/τ)).  Default None: no filter, as the paper.
    lambda_opt : float, optional
        Tip-speed ratio to track; default the optimum at the fine pitch
        (8.524).
    name : str
        System name.

    Returns
    -------
    sys : control.NonlinearIOSystem
        Input ``v`` (m/s), output ``omega_ref`` (rad/s); static
        (dt = None) without filter, else discrete with one state.

    Raises
    ------
    ValueError
        If `filter_tau` is given without a positive `dt`, or is <= 0.

    Examples
    --------
    >>> ref = windctl.control.references.optimal_speed_reference()
    >>> round(float(ref.output(0, [], [10.0])[0]), 4)
    3.937
    """
    p = load_turbine(turbine)
    lam = optimal_tip_speed_ratio(p.pitch_min, p)[0] if lambda_opt is None \
        else check_positive("lambda_opt", lambda_opt)
    gain = lam / p.radius
    if filter_tau is None:
        def static(t, x, u, prm):
            return np.array([check_output(name, "omega_ref",
                                          kernels.speed_reference(
                                              float(u[0]), gain), t)])
        return ct.nlsys(None, static, inputs=["v"], outputs=["omega_ref"],
                        dt=None, name=name)
    tau = check_positive("filter_tau", filter_tau)
    if dt is None:
        raise ValueError("filter_tau needs the sample period dt")
    dt = check_positive("dt", dt)
    a = math.exp(-dt / tau)

    def outfcn(t, x, u, prm):
        return np.array([check_output(name, "omega_ref",
                                      kernels.filtered_reference(
                                          float(x[0]), float(u[0]), gain,
                                          a), t)])

    sys = ct.nlsys(lambda t, x, u, prm: outfcn(t, x, u, prm), outfcn,
                   inputs=["v"], outputs=["omega_ref"],
                   states=["omega_ref[k-1]"], dt=dt, name=name)
    sys.windctl_initial_state = lambda s: np.array([gain * float(s["v"])])
    sys.windctl_reference = (gain, a)
    return sys


def rated_reference(turbine=None, omega_ref=None, power_ref=None,
                    name="reference"):
    """Constant high-wind references ω* = ω_rated and P_e* = P_rated.

    Parameters
    ----------
    turbine : TurbineParams, optional
        Default the paper's (ω_rated = 4.6 rad/s, P_rated = 600 kW).
    omega_ref : float, optional
        Speed reference (rad/s); default ``turbine.omega_rated``.
    power_ref : float, optional
        Power reference (W); default ``turbine.power_rated``.
    name : str
        System name.

    Returns
    -------
    sys : control.NonlinearIOSystem
        Static block: input ``v`` (unused, so that the block sits in the
        loop like the low-wind reference), outputs ``omega_ref`` (rad/s)
        and ``Pe_ref`` (W).
    """
    p = load_turbine(turbine)
    w = p.omega_rated if omega_ref is None else check_positive(
        "omega_ref", omega_ref)
    pw = p.power_rated if power_ref is None else check_positive(
        "power_ref", power_ref)
    value = np.array([w, pw])
    return ct.nlsys(None, lambda t, x, u, prm: value, inputs=["v"],
                    outputs=["omega_ref", "Pe_ref"], dt=None, name=name)


def optimal_pitch(lam, turbine=None, beta_range=LOW_WIND_PITCH_RANGE):
    """The pitch that maximises Cp(λ, β) at a given tip-speed ratio.

    A pure function of floats (no state, no solver): Cp is evaluated on a
    grid of 41 pitches over `beta_range`, then the best grid point is
    refined by 40 golden-section steps inside its two grid cells (to
    ≈ 1e−9 deg).  The grid is needed because, for 9 ≲ λ ≲ 13, Cp(λ, ·) has
    a local maximum at β = 0 and another inside the range.  Cp is the
    turbine's own rotor surface as the simulations evaluate it
    (:func:`windctl.kernels.rotor_cp` on
    :meth:`~windctl.model.turbine.TurbineParams.kernel_params`): the
    analytic formula, or a table's bicubic patches
    (:func:`windctl.kernels.optimal_pitch`, which the fast engine runs
    too).

    Parameters
    ----------
    lam : float
        Tip-speed ratio λ = Rω/V (> 0).
    turbine : TurbineParams or str or os.PathLike or CpCoefficients, optional
        The turbine whose surface is searched (anything
        :func:`windctl.model.turbine.load_turbine` takes), or the
        coefficients of an analytic surface; default the paper's
        (Table II).
    beta_range : (float, float), optional
        Pitch range (deg), default (0, 2); for a tabulated surface it must
        lie within the table's β range.

    Returns
    -------
    beta : float
        argmax over β in `beta_range` of Cp(λ, β) (deg).

    Raises
    ------
    ValueError
        If `lam` is not a finite positive number, or the range is not
        (lo, hi) with -1 < lo < hi.

    Examples
    --------
    At the optimal λ of the fine pitch the best pitch is the fine pitch;
    near the global peak of the surface (λ ≈ 11.04) it is ≈ 1.51°:

    >>> windctl.control.references.optimal_pitch(8.524)
    0.0
    >>> round(windctl.control.references.optimal_pitch(11.037), 3)
    1.507

    A tabulated turbine is searched on its own table:

    >>> round(windctl.control.references.optimal_pitch(11.037, "nrel-5mw"),
    ...       2)
    1.62
    """
    lam = check_positive("lam", lam)
    lo, hi = (float(b) for b in beta_range)
    if not (math.isfinite(lo) and math.isfinite(hi) and -1.0 < lo < hi):
        raise ValueError(f"beta_range must be (lo, hi) with -1 < lo < hi "
                         f"(deg), got {beta_range}")
    kind, coeffs = _surface(turbine)

    return float(kernels.optimal_pitch(kind, coeffs, lam, lo, hi))


def _surface(turbine):
    """(cp_kind, cp_coeffs) of the kernels for a turbine or the
    coefficients of an analytic surface."""
    if isinstance(turbine, CpCoefficients):
        return kernels.CP_ANALYTIC, turbine.as_array()
    _, kind, coeffs = load_turbine(turbine).kernel_params()
    return kind, coeffs


def optimal_pitch_reference(turbine=None, beta_range=LOW_WIND_PITCH_RANGE,
                            name="pitch"):
    """Low-wind pitch β = argmax Cp(λ, β) at the measured λ, as a block.

    The paper's low-wind text says "the blade pitch angle β varies between
    0 and 2 degrees" and "blades are positioned to recover the maximum
    energy"; this block is that reading (:func:`optimal_pitch`).  It is
    static, so that it joins a discrete-time loop.

    Parameters
    ----------
    turbine : TurbineParams, optional
        Turbine (its own rotor surface, analytic or tabulated); default
        the paper's.
    beta_range : (float, float), optional
        Pitch range (deg), default :data:`LOW_WIND_PITCH_RANGE`; it must
        lie within the turbine's pitch limits.
    name : str
        System name.

    Returns
    -------
    sys : control.NonlinearIOSystem
        Static block (dt = None): input ``lambda`` (the turbine's measured
        tip-speed ratio), output ``beta`` (deg).

    Examples
    --------
    >>> blk = windctl.control.references.optimal_pitch_reference()
    >>> blk.input_labels, blk.output_labels
    (['lambda'], ['beta'])
    >>> round(float(blk.output(0, [], [11.037])[0]), 3)
    1.507
    """
    p = load_turbine(turbine)
    lo, hi = (float(b) for b in beta_range)
    if not p.pitch_min <= lo < hi <= p.pitch_max:
        raise ValueError(f"beta_range {beta_range} must lie within the "
                         f"pitch limits [{p.pitch_min:g}, {p.pitch_max:g}]"
                         " deg")

    # python-control evaluates a loop's static blocks many times per
    # sample (until the static signals settle), mostly at the same λ:
    # the last search is kept (a pure function of λ, so the same numbers)
    last = [math.nan, lo]

    def outfcn(t, x, u, prm):
        lam = float(u[0])
        if not lam > 0:
            # only python-control's first guess of the loop's static
            # signals (all zeros): the turbine that outputs λ refuses
            # ω <= 0 and V <= 0 itself, so a real λ is always > 0
            return np.array([lo])
        if lam != last[0]:
            last[:] = lam, optimal_pitch(lam, p, (lo, hi))
        return np.array([last[1]])

    return ct.nlsys(None, outfcn, inputs=["lambda"], outputs=["beta"],
                    dt=None, name=name)
