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
in [0, 2π) drawn by ``numpy.random.default_rng(seed)`` (PCG64, the same
numbers on every platform).  Consequences, by Parseval's identity, for
every seed:

* the record mean is exactly V_hub (no zero-frequency component);
* the record variance is exactly Σ p_k — the variance of the discretised
  spectrum.  It is a little below σ₁² because the record holds no energy
  below Δf/2 (the lost fraction is ≈ 2 (L/V)/T: 6 % of the variance for
  T = 600 s at 10 m/s, L = 340 m) or above the Nyquist frequency.  That is
  the honest content of a finite record of the Kaimal process, and the
  periodogram then follows the Kaimal spectrum at every resolved frequency.
  With ``exact_sigma=True`` the amplitudes are scaled by one factor (the
  same for every seed) so that the record's standard deviation is exactly
  σ₁ — as TurbSim's ``ScaleIEC = 1`` does at the hub — for users who read
  σ₁ as the 10-min standard deviation.  No record is rescaled by its own
  sample statistics: with deterministic amplitudes there is nothing random
  to correct.
* The record is periodic with period n dt (the FFT's circularity).

Rotor-effective wind (optional, ``rotor_radius=R``): the rotor averages
the turbulence over its disc, so a one-mass model should not be driven by
point turbulence at frequencies whose eddies are smaller than the rotor.
windctl uses a first-order low-pass H(s) = 1/(1 + τ s) with τ = R/V_hub,
applied exactly in the frequency domain (the record stays periodic, the
mean is unchanged, the spectrum becomes |H|² S).  This is a documented
simplification of the rotor-averaging ("wind speed admittance") filters of
Sørensen, Hansen & Rosas, J. Wind Eng. Ind. Aerodyn. 90 (2002) 1381–1402
and Petru & Thiringer, IEEE Trans. Power Syst. 17(4) (2002) 1132–1139,
which also have a cut-off that scales with V_hub/R; their published higher
order coefficients are *not* used here.
"""

import math
from dataclasses import dataclass

import numpy as np

from .._checks import check_choice, check_positive, check_seed
from ._common import check_wind

__all__ = ["TURBULENCE_CLASSES", "WIND_CLASSES", "MAX_SAMPLES",
           "TurbulenceParams", "ntm_sigma", "etm_sigma", "kaimal_spectrum",
           "rotor_filter_gain", "turbulent_wind"]

#: IEC turbulence class -> I_ref, the expected turbulence intensity at 15 m/s.
TURBULENCE_CLASSES = {"A+": 0.18, "A": 0.16, "B": 0.14, "C": 0.12}

#: IEC wind class -> V_ref (m/s), the 50-year 10-min extreme at hub height;
#: the annual mean is V_ave = 0.2 V_ref.
WIND_CLASSES = {"I": 50.0, "II": 42.5, "III": 37.5}

#: Largest record generated (samples): 1e7 (≈ 160 MB of float64 in flight).
MAX_SAMPLES = 10_000_000

_ETM_C = 2.0            # m/s, the constant c of the ETM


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


def rotor_filter_gain(f, v_hub, rotor_radius):
    """Complex gain 1/(1 + j 2π f τ), τ = R/V_hub, of the rotor filter.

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


def turbulent_wind(params, duration, dt, seed, rotor_radius=None,
                   exact_sigma=False, min_speed=None):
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
        Seed (>= 0) of ``numpy.random.default_rng``: the same seed gives the
        same record on every platform.
    rotor_radius : float, optional
        If given (m, > 0), the rotor-effective wind: the point turbulence
        low-pass filtered by 1/(1 + τ s), τ = R/V_hub (see the module
        notes).  Default: point turbulence.
    exact_sigma : bool, optional
        Scale the spectrum so that the record's standard deviation is
        exactly σ₁ (before the rotor filter).  Default False: the record
        holds the discretised Kaimal spectrum unscaled.
    min_speed : float, optional
        If given (m/s, > 0), speeds below it are raised to it (a record at
        a low mean speed and high turbulence can reach V <= 0).  Default:
        such a record raises ModelDomainError.

    Returns
    -------
    t : ndarray
        Times (s), ``dt * arange(n)``.
    v : ndarray
        Wind speeds (m/s); mean exactly ``params.v_hub`` (unless clipped).

    Raises
    ------
    TypeError
        If `params` is not a TurbulenceParams or `seed` not an integer.
    ValueError
        If `duration`, `dt`, `rotor_radius` or `min_speed` is not a finite
        positive number, ``dt >= duration``, the record would exceed
        MAX_SAMPLES, `seed` is negative, or V <= 0 somewhere without
        `min_speed` (a ModelDomainError naming the time).

    Examples
    --------
    >>> t, v = turbulent_wind(TurbulenceParams(10.0, "B"), 600.0, 0.05, 1)
    >>> t.size, round(float(v.mean()), 12)
    (12001, 10.0)

    On a loop's own time grid (linear interpolation):

    >>> from windctl.wind import series_wind
    >>> V = series_wind(np.arange(0.0, 600.0, 0.01), t, v)
    """
    if not isinstance(params, TurbulenceParams):
        raise TypeError(f"params must be a TurbulenceParams, got "
                        f"{type(params).__name__}")
    duration, dt, n = _samples(duration, dt)
    seed = check_seed(seed)
    if rotor_radius is not None:
        rotor_radius = check_positive("rotor_radius", rotor_radius)
    if min_speed is not None:
        min_speed = check_positive("min_speed", min_speed)

    k = np.arange(1, (n + 1) // 2)          # no 0 Hz, no Nyquist bin
    f = k / (n * dt)
    variance = kaimal_spectrum(f, params) / (n * dt)     # p_k = S Δf
    if exact_sigma and variance.size:
        variance *= params.sigma1 ** 2 / variance.sum()
    phases = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, k.size)
    coef = np.zeros(n // 2 + 1, dtype=complex)
    coef[k] = n * np.sqrt(variance / 2.0) * np.exp(1j * phases)
    if rotor_radius is not None:
        coef[k] *= rotor_filter_gain(f, params.v_hub, rotor_radius)
    t = dt * np.arange(n)
    v = params.v_hub + np.fft.irfft(coef, n)
    if min_speed is not None:
        v = np.maximum(v, min_speed)
    return t, check_wind(t, v)
