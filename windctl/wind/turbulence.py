"""Turbulent hub-height wind of IEC 61400-1 (ed. 3, 2005 / ed. 4, 2019).

Normal turbulence model (NTM), IEC 61400-1 §6.3.1.3 (ed. 3) / §6.3.2.3
(ed. 4)::

    σ₁ = I_ref (0.75 V_hub + 5.6)                         (m/s)

Extreme turbulence model (ETM), §6.3.2.3 (ed. 3) / §6.3.3.3 (ed. 4)::

    σ₁ = c I_ref (0.072 (V_ave/c + 3)(V_hub/c − 4) + 10),  c = 2 m/s

with I_ref = 0.18, 0.16, 0.14, 0.12 for the turbulence classes A+, A, B, C
(A+ is new in ed. 4) and V_ave = 0.2 V_ref, V_ref = 50, 42.5, 37.5 m/s for
the wind classes I, II, III.  The longitudinal turbulence spectrum is
Kaimal's (Annex C of ed. 3 and ed. 4), one-sided::

    S(f) = σ₁² (4 L/V_hub) / (1 + 6 f L/V_hub)^(5/3),  L = 8.1 Λ₁,
    Λ₁ = 0.7 min(z_hub, 60 m)

whose integral over f ∈ [0, ∞) is σ₁²; over [a, b] it is
σ₁² [(1 + 6aL/V)^(−2/3) − (1 + 6bL/V)^(−2/3)].

Generation: the spectral representation method with deterministic
amplitudes and random phases (Shinozuka & Deodatis, Appl. Mech. Rev. 44(4),
1991; Veers, Sandia SAND88-0152, 1988 — the method of SNLWIND-3D and
TurbSim), evaluated by one inverse real FFT.  A record of n samples at
period dt has the frequencies f_k = k/(n dt), k = 1 … ⌈n/2⌉ − 1 (no
Nyquist bin for even n: its phase could not be random), each a cosine of
variance p_k = S(f_k) Δf, Δf = 1/(n dt), with an independent phase uniform
in [0, 2π).  Consequences, by Parseval's identity, for every seed:

* the record mean is exactly V_hub (no zero-frequency component);
* the variance of the discretised spectrum, Σ p_k, is below σ₁² because a
  record holds no energy below Δf/2 or above the Nyquist frequency f_N.
  The lost fraction 1 − Σ p_k / σ₁² is 13.1 %, 10.9 %, 7.5 % and 6.4 % at
  V_hub = 8, 10, 16 and 20 m/s for T = n dt = 600 s, dt = 0.05 s and
  L = 340.2 m (class B, z_hub >= 60 m).  It is close to the Kaimal band
  integral outside [Δf/2, f_N + Δf/2],
  1 − (1 + 3 L/(V T))^(−2/3) + (1 + 6 (f_N + Δf/2) L/V)^(−2/3)
  (10.6 % at 10 m/s; the midpoint sum loses a little more), whose
  first-order term in L/(V T) is 2 (L/V)/T (11.3 % at 10 m/s).
* ``exact_sigma=True`` (the default) scales the amplitudes by one factor,
  the same for every seed, so that the point record's standard deviation
  is exactly σ₁ — as IEC-conformant generators do (TurbSim's
  ``ScaleIEC = 1`` at the hub).  ``exact_sigma=
  False`` keeps the unscaled discretised Kaimal spectrum, whose
  periodogram follows S(f) at every resolved frequency.  No record is
  rescaled by its own sample statistics: with deterministic amplitudes
  there is nothing random to correct.
* The record is periodic with period n dt (the FFT's circularity).

Random streams (``stream``): with ``"per-wind"`` (the default) the phases
are drawn by ``numpy.random.default_rng(SeedSequence([seed, round(1000
V_hub)]))`` — PCG64, the same numbers on every platform — so that each
pair (mean wind, seed) has its own independent stream: the same seed at
two mean winds gives uncorrelated records, and the same (V_hub, seed) the
same record whatever the classes, model or caller (mean winds closer than
0.5 mm/s share a stream).  ``"shared"`` draws them by
``numpy.random.default_rng(seed)``: the same phases at every mean wind
(records at different means are then almost perfectly correlated).  See
:func:`turbulence_seed_sequence`.

Rotor-effective wind (optional, ``rotor_radius=R``): the rotor averages
the turbulence over its disc, so a one-mass model should not be driven by
point turbulence at frequencies whose eddies are smaller than the rotor.

``rotor_filter="coherence"`` (the default): the disc average under the
exponential coherence model that IEC 61400-1 gives with the Kaimal
spectrum (longitudinal component, separations r across the wind)::

    Coh(r, f) = exp(−12 √((f r / V_hub)² + (0.12 r / L_c)²)),  L_c = 8.1 Λ₁

The spectrum of the disc-averaged wind is |χ(f)|² S(f) with the rotor's
admittance (A = π R² the disc area)::

    |χ(f)|² = (1/A²) ∫∫ Coh(|x − x'|, f) dA dA' = ∫₀^2R p(r) Coh(r, f) dr

where p(r) is the density of the distance between two independent uniform
points of the disc (:func:`disc_distance_density`).  Coh is exp(−q r/(2R))
with q = 24 R √((f/V_hub)² + (0.12/L_c)²), so |χ|² is the Laplace transform
of p at q/(2R), evaluated by Gauss–Legendre quadrature (64 nodes, after a
change of variable that makes the integrand smooth; relative error
< 1e-13 against adaptive quadrature for q in [1e-4, 3e4]).  The record's
Fourier coefficients are multiplied by the real, positive |χ(f_k)|: the
rotor-effective record has the disc-average spectrum and the phases of
the point record.  Its variance is Σ p_k |χ(f_k)|² — about 0.79² σ₁² at
8 m/s for R = 21.65 m.

``rotor_filter="first-order"``: the first-order low-pass H(s) = 1/(1 + τ
s), τ = R/V_hub (:func:`rotor_filter_gain`), applied exactly in the
frequency domain.  It is a simplification of the rotor-averaging ("wind
speed admittance") filters of Sørensen, Hansen & Rosas, J. Wind Eng. Ind.
Aerodyn. 90 (2002) 1381–1402 and Petru & Thiringer, IEEE Trans. Power
Syst. 17(4) (2002) 1132–1139, and keeps more variance than the coherence
model (σ ratio 0.895 against 0.790 at 8 m/s for R = 21.65 m).

Either filter keeps the mean and the periodicity of the record.
"""

import math
from dataclasses import dataclass

import numpy as np

from .._checks import (check_choice, check_positive, check_bool,
                       check_finite, check_seed, InputTypeError)
from ._common import check_wind

__all__ = ["TURBULENCE_CLASSES", "WIND_CLASSES", "MAX_SAMPLES", "MAX_MEAN",
           "ROTOR_FILTERS", "SEED_STREAMS",
           "TurbulenceParams", "ntm_sigma", "etm_sigma", "kaimal_spectrum",
           "iec_coherence", "disc_distance_density", "rotor_admittance",
           "rotor_filter_gain", "turbulence_seed_sequence", "turbulent_wind"]

#: IEC turbulence class -> I_ref, the expected turbulence intensity at 15 m/s.
TURBULENCE_CLASSES = {"A+": 0.18, "A": 0.16, "B": 0.14, "C": 0.12}

#: IEC wind class -> V_ref (m/s), the 50-year 10-min extreme at hub height;
#: the annual mean is V_ave = 0.2 V_ref.
WIND_CLASSES = {"I": 50.0, "II": 42.5, "III": 37.5}

#: Largest record generated (samples): 1e7 (≈ 160 MB of float64 in flight).
MAX_SAMPLES = 10_000_000

#: Highest 10-min mean wind (m/s) of a turbulent record: V_ref of wind
#: class I, the extreme 10-min mean of IEC 61400-1; no turbine faces more.
MAX_MEAN = 50.0

#: Rotor filters of :func:`turbulent_wind`: the IEC-coherence disc average
#: (default) and the first-order low-pass τ = R/V_hub.
ROTOR_FILTERS = ("coherence", "first-order")

#: Random streams of :func:`turbulent_wind`: one per (mean wind, seed)
#: (default), or one per seed shared by every mean wind.
SEED_STREAMS = ("per-wind", "shared")

_ETM_C = 2.0            # m/s, the constant c of the ETM
_COH_DECAY = 12.0       # the coherence decrement of IEC 61400-1
_COH_SCALE = 0.12       # the factor of r / L_c in IEC 61400-1's coherence


@dataclass(frozen=True)
class TurbulenceParams:
    """Parameters of an IEC 61400-1 turbulent hub-height wind.

    Parameters
    ----------
    v_hub : float
        10-min mean wind speed at hub height (m/s), > 0.
    turbulence_class : {'A+', 'A', 'B', 'C'}, optional
        IEC turbulence class (default 'B').
    wind_class : {'I', 'II', 'III'}, optional
        IEC wind class (default 'I'); used by the ETM (through V_ave) and
        by the extreme gusts (through V_ref).
    model : {'ntm', 'etm'}, optional
        Normal (default) or extreme turbulence model.
    hub_height : float, optional
        Hub height z_hub (m), > 0.  Default 60 m: from there on Λ₁ no
        longer grows (Λ₁ = 42 m), so the default is the IEC value for any
        hub at 60 m or higher.

    Raises
    ------
    ValueError
        If `v_hub` or `hub_height` is not a finite positive number, or a
        class or the model is unknown (the message lists the allowed
        values).

    Examples
    --------
    >>> p = TurbulenceParams(10.0, "B")
    >>> round(p.sigma1, 4), p.scale_parameter, round(p.integral_scale, 1)
    (1.834, 42.0, 340.2)
    >>> round(p.coherence_scale, 1)
    340.2
    """

    v_hub: float
    turbulence_class: str = "B"
    wind_class: str = "I"
    model: str = "ntm"
    hub_height: float = 60.0

    def __post_init__(self):
        object.__setattr__(self, "v_hub", check_positive("v_hub",
                                                         self.v_hub))
        object.__setattr__(self, "hub_height",
                           check_positive("hub_height", self.hub_height))
        check_choice("turbulence class", self.turbulence_class,
                     tuple(TURBULENCE_CLASSES))
        check_choice("wind class", self.wind_class, tuple(WIND_CLASSES))
        check_choice("turbulence model", self.model, ("ntm", "etm"))

    @property
    def i_ref(self):
        """Reference turbulence intensity I_ref of the class (-)."""
        return TURBULENCE_CLASSES[self.turbulence_class]

    @property
    def v_ref(self):
        """Reference wind speed V_ref of the wind class (m/s)."""
        return WIND_CLASSES[self.wind_class]

    @property
    def v_ave(self):
        """Annual mean wind speed V_ave = 0.2 V_ref (m/s)."""
        return 0.2 * self.v_ref

    @property
    def sigma1(self):
        """Standard deviation σ₁ of the longitudinal turbulence (m/s)."""
        if self.model == "etm":
            return etm_sigma(self.v_hub, self.turbulence_class,
                             self.wind_class)
        return ntm_sigma(self.v_hub, self.turbulence_class)

    @property
    def scale_parameter(self):
        """Turbulence scale parameter Λ₁ = 0.7 min(z_hub, 60 m) (m)."""
        return 0.7 * min(self.hub_height, 60.0)

    @property
    def integral_scale(self):
        """Integral scale L = 8.1 Λ₁ of the Kaimal spectrum (m)."""
        return 8.1 * self.scale_parameter

    @property
    def coherence_scale(self):
        """Coherence scale L_c = 8.1 Λ₁ of the IEC coherence model (m)."""
        return 8.1 * self.scale_parameter


def ntm_sigma(v_hub, turbulence_class="B"):
    """σ₁ = I_ref (0.75 V_hub + 5.6) of the normal turbulence model (m/s).

    Examples
    --------
    >>> round(ntm_sigma(15.0, "A"), 6)
    2.696
    """
    v_hub = check_positive("v_hub", v_hub)
    check_choice("turbulence class", turbulence_class,
                 tuple(TURBULENCE_CLASSES))
    return TURBULENCE_CLASSES[turbulence_class] * (0.75 * v_hub + 5.6)


def etm_sigma(v_hub, turbulence_class="B", wind_class="I"):
    """σ₁ of the extreme turbulence model (m/s).

    σ₁ = c I_ref (0.072 (V_ave/c + 3)(V_hub/c − 4) + 10), c = 2 m/s.

    Examples
    --------
    >>> round(etm_sigma(15.0, "A", "I"), 6)   # 2 * 0.16 * (0.072*8*3.5 + 10)
    3.84512
    """
    v_hub = check_positive("v_hub", v_hub)
    check_choice("turbulence class", turbulence_class,
                 tuple(TURBULENCE_CLASSES))
    check_choice("wind class", wind_class, tuple(WIND_CLASSES))
    c, v_ave = _ETM_C, 0.2 * WIND_CLASSES[wind_class]
    return c * TURBULENCE_CLASSES[turbulence_class] * (
        0.072 * (v_ave / c + 3.0) * (v_hub / c - 4.0) + 10.0)


def kaimal_spectrum(f, params):
    """One-sided Kaimal spectrum S(f) of the longitudinal wind (m²/s²/Hz).

    Parameters
    ----------
    f : array_like
        Frequencies (Hz), >= 0.
    params : TurbulenceParams
        The wind (σ₁, L, V_hub).

    Returns
    -------
    S : ndarray
        σ₁² (4 L/V) / (1 + 6 f L/V)^(5/3); its integral over [0, ∞) is σ₁².

    Examples
    --------
    >>> p = TurbulenceParams(10.0, "B")
    >>> bool(np.isclose(kaimal_spectrum(0.0, p), p.sigma1**2 * 4 * 340.2 / 10))
    True
    """
    f = np.asarray(f, dtype=float)
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise ValueError("f must be finite frequencies >= 0 Hz")
    time_scale = params.integral_scale / params.v_hub
    return (params.sigma1 ** 2 * 4.0 * time_scale
            / (1.0 + 6.0 * f * time_scale) ** (5.0 / 3.0))


def _check_params(params):
    if not isinstance(params, TurbulenceParams):
        raise TypeError(f"params must be a TurbulenceParams, got "
                        f"{type(params).__name__}")
    return params


def _frequencies(f):
    f = check_finite("f", f)
    if np.any(f < 0):
        raise ValueError("f must be finite frequencies >= 0 Hz")
    return f


def iec_coherence(r, f, params):
    """IEC 61400-1 exponential coherence Coh(r, f) of the longitudinal wind.

    Coh(r, f) = exp(−12 √((f r / V_hub)² + (0.12 r / L_c)²)), L_c = 8.1 Λ₁.

    Parameters
    ----------
    r : array_like
        Separations across the wind (m), >= 0.
    f : array_like
        Frequencies (Hz), >= 0; broadcast against `r`.
    params : TurbulenceParams
        The wind (V_hub, L_c).

    Returns
    -------
    coh : ndarray
        Coherence (-), in (0, 1].

    Examples
    --------
    >>> p = TurbulenceParams(10.0, "B")
    >>> float(iec_coherence(0.0, 1.0, p))
    1.0
    >>> bool(np.isclose(iec_coherence(34.02, 0.0, p), np.exp(-0.144)))
    True
    """
    params = _check_params(params)
    r = check_finite("r", r)
    if np.any(r < 0):
        raise ValueError("r must be finite separations >= 0 m")
    f = _frequencies(f)
    return np.exp(-_COH_DECAY * np.hypot(f * r / params.v_hub,
                                         _COH_SCALE * r
                                         / params.coherence_scale))


def disc_distance_density(r, radius):
    """Density of the distance between two uniform points of a disc (1/m).

    For two independent points uniformly distributed on a disc of radius R,
    the distance r = |x − x'| has the density, with u = r/(2R) ∈ [0, 1]::

        p(r) = (4 r / (π R²)) (arccos u − u √(1 − u²))

    (0 outside [0, 2R]); its integral is 1, its mean 128 R/(45 π) and its
    mean square R².

    Parameters
    ----------
    r : array_like
        Distances (m).
    radius : float
        Disc radius R (m), > 0.

    Returns
    -------
    p : ndarray
        Density (1/m).

    Examples
    --------
    >>> from scipy.integrate import quad
    >>> total, _ = quad(lambda r: float(disc_distance_density(r, 20.0)),
    ...                 0.0, 40.0)
    >>> round(total, 10)
    1.0
    """
    radius = check_positive("radius", radius)
    r = check_finite("r", r)
    u = np.clip(r / (2.0 * radius), 0.0, 1.0)
    p = (4.0 * r / (np.pi * radius ** 2)) * (np.arccos(u)
                                             - u * np.sqrt(1.0 - u * u))
    return np.where((r >= 0) & (r <= 2.0 * radius), p, 0.0)


# Gauss–Legendre nodes and weights on [0, 1] for _disc_mean_exp
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(64)
_GL_NODES, _GL_WEIGHTS = (_GL_NODES + 1.0) / 2.0, _GL_WEIGHTS / 2.0
_GL_SPLIT = 80.0        # q above which the integral is truncated at 40/q


def _disc_weight(u):
    """Density of u = |x − x'|/(2R) for uniform points of a disc."""
    return (16.0 / np.pi) * u * (np.arccos(u) - u * np.sqrt(1.0 - u * u))


def _disc_mean_exp(q):
    """E[exp(−q u)], u = |x − x'|/(2R), for q >= 0 (array)."""
    q = np.asarray(q, dtype=float)
    out = np.empty(q.shape)
    low = q <= _GL_SPLIT
    # u = 1 − v²: the (1 − u)^(3/2) end point becomes smooth in v
    u = 1.0 - _GL_NODES ** 2
    weights = _disc_weight(u) * 2.0 * _GL_NODES * _GL_WEIGHTS
    out[low] = np.exp(-np.multiply.outer(q[low], u)) @ weights
    # large q: exp(−q u) < e^−40 beyond u = 40/q <= 0.5, where the density
    # is smooth
    qh = q[~low]
    top = (_GL_SPLIT / 2.0) / qh
    uh = np.multiply.outer(top, _GL_NODES)
    out[~low] = (_disc_weight(uh) * np.exp(-qh[..., None] * uh)
                 ) @ _GL_WEIGHTS * top
    return out


def rotor_admittance(f, params, rotor_radius):
    """Power admittance |χ(f)|² of a rotor disc under the IEC coherence.

    |χ(f)|² = (1/A²) ∫∫ Coh(|x − x'|, f) dA dA' over the disc of radius R
    (A = π R²), with Coh of :func:`iec_coherence`: the ratio of the
    spectrum of the disc-averaged longitudinal wind to the point spectrum.
    Computed as the 1-D integral ∫₀^2R p(r) Coh(r, f) dr with p of
    :func:`disc_distance_density` (see the module notes).

    Parameters
    ----------
    f : array_like
        Frequencies (Hz), >= 0.
    params : TurbulenceParams
        The wind (V_hub, L_c).
    rotor_radius : float
        Rotor radius R (m), > 0.

    Returns
    -------
    chi2 : ndarray
        Admittance (-), in (0, 1), decreasing in f; → 2/(R² s²) for large
        f, s = 12 √((f/V_hub)² + (0.12/L_c)²).

    Examples
    --------
    >>> p = TurbulenceParams(16.0, "B")
    >>> round(float(rotor_admittance(0.05, p, 21.65)), 4)
    0.5061
    >>> round(float(rotor_admittance(0.0, p, 21.65)), 4)
    0.9211
    """
    params = _check_params(params)
    f = _frequencies(f)
    rotor_radius = check_positive("rotor_radius", rotor_radius)
    s = _COH_DECAY * np.hypot(f / params.v_hub,
                              _COH_SCALE / params.coherence_scale)
    return _disc_mean_exp(2.0 * rotor_radius * s)


def rotor_filter_gain(f, v_hub, rotor_radius):
    """Complex gain 1/(1 + j 2π f τ), τ = R/V_hub, of the first-order rotor
    filter (``rotor_filter="first-order"``); f in Hz, V_hub in m/s, R in m.

    Examples
    --------
    >>> f_c = 1 / (2 * np.pi * 2.0)     # tau = R/V = 20/10 = 2 s
    >>> round(abs(complex(rotor_filter_gain(f_c, 10.0, 20.0))) ** 2, 12)
    0.5
    """
    tau = check_positive("rotor_radius", rotor_radius) / check_positive(
        "v_hub", v_hub)
    return 1.0 / (1.0 + 2j * np.pi * np.asarray(f, dtype=float) * tau)


def _samples(duration, dt):
    duration = check_positive("duration", duration)
    dt = check_positive("dt", dt)
    if dt >= duration:
        raise ValueError(f"dt must be < duration, got dt = {dt:g} s and "
                         f"duration = {duration:g} s")
    ratio = duration / dt
    if ratio >= MAX_SAMPLES:
        raise ValueError(
            f"duration / dt = {ratio:.4g} samples exceeds the limit of "
            f"{MAX_SAMPLES:g} (MAX_SAMPLES); use a longer dt or a shorter "
            "duration")
    return duration, dt, int(math.floor(ratio + 1e-9)) + 1


def _check_option(name, value, allowed):
    if not isinstance(value, str):
        raise InputTypeError(
            f"{name} must be one of " + ", ".join(map(repr, allowed))
            + f", got {value!r} ({type(value).__name__})")
    return check_choice(name, value, allowed)


def turbulence_seed_sequence(seed, v_hub):
    """The random stream of a turbulent record at mean wind `v_hub`.

    ``numpy.random.SeedSequence([seed, round(1000 * v_hub)])``: each pair
    (seed, mean wind to the mm/s) has its own independent stream, used by
    :func:`turbulent_wind` with ``stream="per-wind"`` (its default).

    Parameters
    ----------
    seed : int
        Seed (>= 0).
    v_hub : float
        Mean wind speed (m/s), > 0.

    Returns
    -------
    numpy.random.SeedSequence

    Examples
    --------
    >>> turbulence_seed_sequence(3, 8.0).entropy
    [3, 8000]
    """
    seed = check_seed(seed)
    v_hub = check_positive("v_hub", v_hub)
    return np.random.SeedSequence([seed, int(round(1000.0 * v_hub))])


def turbulent_wind(params, duration, dt, seed, rotor_radius=None,
                   exact_sigma=True, min_speed=None, *,
                   rotor_filter="coherence", stream="per-wind"):
    """Turbulent hub-height wind speed V(t) of IEC 61400-1 (Kaimal).

    Parameters
    ----------
    params : TurbulenceParams
        Mean speed, classes, model and hub height.
    duration : float
        Length of the record (s), > dt.
    dt : float
        Sample period (s), > 0.  The record has ``floor(duration/dt) + 1``
        samples (at most :data:`MAX_SAMPLES`), from t = 0.
    seed : int
        Seed (>= 0) of the phases: the same (seed, ``params.v_hub``) gives
        the same record on every platform (see `stream`).
    rotor_radius : float, optional
        If given (m, > 0), the rotor-effective wind of a rotor of radius R,
        filtered by `rotor_filter` (see the module notes).  Default: point
        turbulence.
    exact_sigma : bool, optional
        Scale the spectrum by one factor so that the point record's
        standard deviation is exactly σ₁ (m/s), before the rotor filter
        (default True, as IEC-conformant generators do).  False: the record
        holds the discretised Kaimal spectrum unscaled, whose variance is
        below σ₁² (by 10.9 % at 10 m/s for a 600 s record, see the module
        notes).
    min_speed : float, optional
        If given (m/s, > 0), speeds below it are raised to it (a record at
        a low mean speed and high turbulence can reach V <= 0).  Default:
        such a record raises ModelDomainError.
    rotor_filter : {'coherence', 'first-order'}, optional
        Rotor filter used with `rotor_radius`: ``"coherence"`` (default)
        multiplies the spectrum by the disc admittance
        :func:`rotor_admittance` of the IEC exponential coherence;
        ``"first-order"`` filters by 1/(1 + τ s), τ = R/V_hub
        (:func:`rotor_filter_gain`).  Ignored without `rotor_radius`.
    stream : {'per-wind', 'shared'}, optional
        Random stream of the phases: ``"per-wind"`` (default) one per
        (mean wind, seed), :func:`turbulence_seed_sequence`; ``"shared"``
        ``numpy.random.default_rng(seed)``, the same phases at every mean
        wind.

    Returns
    -------
    t : ndarray
        Times (s), ``dt * arange(n)``.
    v : ndarray
        Wind speeds (m/s); mean exactly ``params.v_hub`` (unless clipped).

    Raises
    ------
    TypeError
        If `params` is not a TurbulenceParams, `seed` not an integer,
        `exact_sigma` not a bool, or `rotor_filter` or `stream` not a
        string.
    ValueError
        If `duration`, `dt`, `rotor_radius` or `min_speed` is not a finite
        positive number, ``dt >= duration``, the record would exceed
        MAX_SAMPLES, the mean is above :data:`MAX_MEAN`, `seed` is
        negative, `rotor_filter` or `stream` is unknown, or V <= 0
        somewhere without `min_speed` (a ModelDomainError naming the
        time).

    Examples
    --------
    >>> p = TurbulenceParams(10.0, "B")
    >>> t, v = turbulent_wind(p, 600.0, 0.05, 1)
    >>> t.size, round(float(v.mean()), 12), round(float(v.std()), 4)
    (12001, 10.0, 1.834)

    The unscaled synthesis loses the variance outside the record's band:

    >>> _, u = turbulent_wind(p, 600.0, 0.05, 1, exact_sigma=False)
    >>> round(float(1 - u.var() / p.sigma1 ** 2), 3)
    0.109

    The rotor-effective wind of a rotor of radius 21.65 m:

    >>> _, r = turbulent_wind(p, 600.0, 0.05, 1, rotor_radius=21.65)
    >>> round(float(r.std() / v.std()), 3)
    0.795

    On a loop's own time grid (linear interpolation):

    >>> from windctl.wind import series_wind
    >>> V = series_wind(np.arange(0.0, 600.0, 0.01), t, v)
    """
    params = _check_params(params)
    if params.v_hub > MAX_MEAN:
        raise ValueError(
            f"v_hub = {params.v_hub:g} m/s is above MAX_MEAN = "
            f"{MAX_MEAN:g} m/s, the extreme 10-min mean of IEC 61400-1 "
            "(V_ref of wind class I): no turbine faces such a turbulent "
            "mean")
    duration, dt, n = _samples(duration, dt)
    seed = check_seed(seed)
    if rotor_radius is not None:
        rotor_radius = check_positive("rotor_radius", rotor_radius)
    exact_sigma = check_bool("exact_sigma", exact_sigma)
    if min_speed is not None:
        min_speed = check_positive("min_speed", min_speed)
    rotor_filter = _check_option("rotor_filter", rotor_filter, ROTOR_FILTERS)
    stream = _check_option("stream", stream, SEED_STREAMS)

    k = np.arange(1, (n + 1) // 2)          # no 0 Hz, no Nyquist bin
    f = k / (n * dt)
    variance = kaimal_spectrum(f, params) / (n * dt)     # p_k = S Δf
    if exact_sigma and variance.size:
        variance *= params.sigma1 ** 2 / variance.sum()
    source = (turbulence_seed_sequence(seed, params.v_hub)
              if stream == "per-wind" else seed)
    phases = np.random.default_rng(source).uniform(0.0, 2.0 * np.pi, k.size)
    coef = np.zeros(n // 2 + 1, dtype=complex)
    coef[k] = n * np.sqrt(variance / 2.0) * np.exp(1j * phases)
    if rotor_radius is not None:
        if rotor_filter == "coherence":
            coef[k] *= np.sqrt(rotor_admittance(f, params, rotor_radius))
        else:
            coef[k] *= rotor_filter_gain(f, params.v_hub, rotor_radius)
    t = dt * np.arange(n)
    v = params.v_hub + np.fft.irfft(coef, n)
    if min_speed is not None:
        v = np.maximum(v, min_speed)
    return t, check_wind(t, v)
