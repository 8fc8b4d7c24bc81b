"""Tests of windctl.wind.turbulence: IEC 61400-1 turbulent hub-height wind.

Every expected value comes from the IEC formulas evaluated here by hand or
from closed forms of the Kaimal spectrum, never from the implementation.

Closed forms used (one-sided Kaimal spectrum, T_L = L/V_hub):

* variance in a band [a, b]:  σ₁² [(1 + 6 a T_L)^(-2/3) − (1 + 6 b T_L)^(-2/3)]
* ∫₀^∞ S(f)² df = (8/7) σ₁⁴ T_L, so the sample correlation of two
  independent records of length T has the standard deviation
  sqrt(∫ S² df / (2 σ₁⁴ T)) = sqrt((4/7) T_L / T)   (Bartlett's formula);
  for two spectra S₁, S₂, sqrt(∫ S₁ S₂ df / (2 σ₁² σ₂² T)).

The rotor-disc admittance is checked against Monte Carlo averages over
pairs of points drawn uniformly on the disc (polar sampling r = R √U),
which use neither the distance density nor the quadrature of the module.
"""

import math

import numpy as np
import pytest
from scipy.signal import welch

from windctl.wind import (TURBULENCE_CLASSES, WIND_CLASSES, MAX_SAMPLES,
                          ROTOR_FILTERS, SEED_STREAMS,
                          TurbulenceParams, ntm_sigma, etm_sigma,
                          kaimal_spectrum, iec_coherence,
                          disc_distance_density, rotor_admittance,
                          rotor_filter_gain, turbulence_seed_sequence,
                          turbulent_wind)
from windctl._checks import ModelDomainError


def band_variance(p, a, b):
    """Closed-form variance of the Kaimal spectrum of `p` in [a, b] Hz."""
    tl = p.integral_scale / p.v_hub
    return p.sigma1 ** 2 * ((1 + 6 * a * tl) ** (-2 / 3)
                            - (1 + 6 * b * tl) ** (-2 / 3))


# --- IEC parameters by hand --------------------------------------------------

def test_classes():
    assert TURBULENCE_CLASSES == {"A+": 0.18, "A": 0.16, "B": 0.14, "C": 0.12}
    assert WIND_CLASSES == {"I": 50.0, "II": 42.5, "III": 37.5}


@pytest.mark.parametrize("v, cls, sigma", [
    (10.0, "A+", 0.18 * 13.1),      # 0.75*10 + 5.6 = 13.1
    (10.0, "A", 0.16 * 13.1),
    (15.0, "B", 0.14 * 16.85),      # 0.75*15 + 5.6 = 16.85
    (4.5, "C", 0.12 * 8.975),
])
def test_ntm_sigma_by_hand(v, cls, sigma):
    assert ntm_sigma(v, cls) == pytest.approx(sigma, rel=1e-14)
    assert TurbulenceParams(v, cls).sigma1 == pytest.approx(sigma, rel=1e-14)


@pytest.mark.parametrize("v, cls, wcls, sigma", [
    # 2 I_ref (0.072 (V_ave/2 + 3)(V/2 − 4) + 10), V_ave = 10, 8.5, 7.5
    (15.0, "A", "I", 2 * 0.16 * (0.072 * 8.0 * 3.5 + 10)),
    (20.0, "B", "II", 2 * 0.14 * (0.072 * 7.25 * 6.0 + 10)),
    (6.0, "C", "III", 2 * 0.12 * (0.072 * 6.75 * -1.0 + 10)),
])
def test_etm_sigma_by_hand(v, cls, wcls, sigma):
    assert etm_sigma(v, cls, wcls) == pytest.approx(sigma, rel=1e-14)
    p = TurbulenceParams(v, cls, wcls, model="etm")
    assert p.sigma1 == pytest.approx(sigma, rel=1e-14)


@pytest.mark.parametrize("z, lam", [(30.0, 21.0), (60.0, 42.0),
                                    (90.0, 42.0), (36.6, 25.62)])
def test_length_scales(z, lam):
    p = TurbulenceParams(8.0, hub_height=z)
    assert p.scale_parameter == pytest.approx(lam, rel=1e-14)
    assert p.integral_scale == pytest.approx(8.1 * lam, rel=1e-14)


def test_kaimal_integrates_to_sigma_squared():
    from scipy.integrate import quad
    p = TurbulenceParams(12.0, "A")
    total, _ = quad(lambda f: float(kaimal_spectrum(f, p)), 0, np.inf,
                    limit=200)
    assert total == pytest.approx(p.sigma1 ** 2, rel=1e-7)
    part, _ = quad(lambda f: float(kaimal_spectrum(f, p)), 0.01, 0.3)
    assert part == pytest.approx(band_variance(p, 0.01, 0.3), rel=1e-9)


# --- record statistics -------------------------------------------------------

LONG = dict(duration=10800.0, dt=0.1)          # 3 h, 108001 samples


@pytest.fixture(scope="module")
def long_record():
    p = TurbulenceParams(10.0, "B")
    t, v = turbulent_wind(p, seed=1, exact_sigma=False, **LONG)
    return p, t, v


def test_grid(long_record):
    _, t, v = long_record
    assert t.size == v.size == 108001
    np.testing.assert_allclose(t[[0, 1, -1]], [0.0, 0.1, 10800.0],
                               rtol=0, atol=1e-9)


def test_mean_and_sigma(long_record):
    """Unscaled: mean exactly V_hub; variance = the discretised spectrum.

    With deterministic amplitudes every record's variance is Σ S(f_k) Δf
    (Parseval), the midpoint rule of the Kaimal integral over
    [Δf/2, f_max + Δf/2]: the tolerance is the midpoint rule's error bound
    Σ Δf³/24 max|S''| on each cell, derived below, not a guess.  The
    shortfall against σ₁² (no energy below Δf/2 or above Nyquist) is
    predicted by the closed form: σ/σ₁ = 0.9919 here.
    """
    p, t, v = long_record
    n, dt = t.size, 0.1
    df = 1 / (n * dt)
    f_max = ((n + 1) // 2 - 1) * df
    expected = band_variance(p, df / 2, f_max + df / 2)
    tl = p.integral_scale / p.v_hub
    f_lo = df * np.arange(1, (n + 1) // 2) - df / 2    # S'' falls with f
    s2 = (kaimal_spectrum(f_lo, p) * (6 * tl) ** 2 * (5 / 3) * (8 / 3)
          / (1 + 6 * f_lo * tl) ** 2)
    bound = np.sum(df ** 3 / 24 * s2)
    assert abs(v.mean() - 10.0) < 1e-12
    assert abs(v.var() - expected) <= bound + 1e-12
    assert v.std() / p.sigma1 == pytest.approx(
        math.sqrt(expected) / p.sigma1, abs=1e-4)
    assert 0.99 < v.std() / p.sigma1 < 0.995


@pytest.mark.parametrize("exact_sigma", [True, False])
def test_every_seed_has_the_same_variance(exact_sigma):
    p = TurbulenceParams(8.0, "A")
    stds = [turbulent_wind(p, 600.0, 0.05, s, exact_sigma=exact_sigma)[1]
            .std() for s in range(5)]
    np.testing.assert_allclose(stds, stds[0], rtol=1e-12)
    if exact_sigma:
        np.testing.assert_allclose(stds, p.sigma1, rtol=1e-12)


@pytest.mark.parametrize("v", [8.0, 10.0, 16.0, 20.0])
@pytest.mark.parametrize("seed", [0, 7])
def test_default_record_sigma_is_sigma1(v, seed):
    """By default the record's standard deviation is σ₁ (to round-off)."""
    p = TurbulenceParams(v, "B")
    t, x = turbulent_wind(p, 600.0, 0.05, seed)
    assert t.size == 12001
    assert x.std() == pytest.approx(p.sigma1, rel=1e-12)
    assert x.mean() == pytest.approx(v, rel=1e-14)


@pytest.mark.parametrize("v, lost", [(8.0, 0.131), (10.0, 0.109),
                                     (16.0, 0.075), (20.0, 0.064)])
def test_unscaled_variance_loss(v, lost):
    """The variance lost by the unscaled synthesis (the module's figures).

    Measured loss 1 − Σ p_k / σ₁² against the figure quoted by the module
    (3 decimals), and against the Kaimal band integral outside
    [Δf/2, f_N + Δf/2]: the midpoint sum loses at most 0.5 % of σ₁² more
    (its error is largest at the steep low-frequency end); the first-order
    term 2 (L/V)/T of that band integral at 10 m/s is 11.3 %.
    """
    p = TurbulenceParams(v, "B")
    t, x = turbulent_wind(p, 600.0, 0.05, 2, exact_sigma=False)
    n, dt = t.size, 0.05
    measured = 1 - x.var() / p.sigma1 ** 2
    assert measured == pytest.approx(lost, abs=5e-4)
    df = 1 / (n * dt)
    f_top = ((n + 1) // 2 - 1) * df + df / 2
    band = 1 - band_variance(p, df / 2, f_top) / p.sigma1 ** 2
    assert 0 < measured - band < 0.005
    if v == 10.0:
        assert 2 * p.integral_scale / v / 600.0 == pytest.approx(0.113,
                                                                 abs=5e-4)


@pytest.mark.parametrize("v, cls, model", [(6.0, "A+", "ntm"),
                                           (18.0, "C", "etm")])
def test_exact_sigma(v, cls, model):
    p = TurbulenceParams(v, cls, model=model)
    t, x = turbulent_wind(p, 600.0, 0.05, 3, exact_sigma=True)
    assert x.std() == pytest.approx(p.sigma1, rel=1e-12)
    assert x.mean() == pytest.approx(v, rel=1e-14)
    np.testing.assert_array_equal(turbulent_wind(p, 600.0, 0.05, 3)[1], x)
    _, y = turbulent_wind(p, 600.0, 0.05, 3, exact_sigma=False)
    # the same phases: the scaled record is the unscaled one times a factor
    np.testing.assert_allclose((x - v) / (y - v), x.std() / y.std(),
                               rtol=1e-6)


def test_periodogram_follows_kaimal(long_record):
    """Welch PSD, averaged on log-spaced bands, against the Kaimal spectrum.

    Tolerance: for a Gaussian process a Welch estimate from K Hann segments
    with 50 % overlap has a relative variance (1 + 2 ρ²)/K, ρ = 0.167 the
    correlation of neighbouring segments (Welch 1967); averaging n_b bins
    that are correlated over the Hann window's equivalent noise bandwidth
    (1.5 bins) divides it by max(n_b/1.5, 1).  The test allows 4 standard
    deviations.  That bound is conservative here: with deterministic
    amplitudes the estimate scatters less than for a Gaussian process.
    Bands start at 4 segment bins (leakage of the Hann window below) and
    end at 0.8 Nyquist.
    """
    p, t, v = long_record
    nper, dt = 2048, 0.1
    f, psd = welch(v, fs=1 / dt, window="hann", nperseg=nper,
                   noverlap=nper // 2, detrend="constant")
    k = (v.size - nper) // (nper // 2) + 1
    edges = np.logspace(np.log10(4 / (nper * dt)), np.log10(0.8 * 0.5 / dt),
                        16)
    errors = []
    for a, b in zip(edges[:-1], edges[1:]):
        m = (f >= a) & (f < b)
        nb = int(m.sum())
        assert nb >= 2
        err = psd[m].mean() / kaimal_spectrum(f[m], p).mean() - 1
        tol = 4 * math.sqrt((1 + 2 * 0.167 ** 2) / k / max(nb / 1.5, 1))
        assert abs(err) < tol, (a, b, err, tol)
        errors.append(err)
    # measured on seed 1: |error| <= 5.0 % below 0.1 Hz, <= 1.1 % above
    assert max(abs(e) for e in errors) < 0.06


def test_inertial_range_slope(long_record):
    """Far above V/(6L) the Kaimal spectrum falls as f^(-5/3)."""
    p, t, v = long_record
    f, psd = welch(v, fs=10.0, nperseg=2048)
    m = (f > 0.5) & (f < 4.0)
    slope = np.polyfit(np.log(f[m]), np.log(psd[m]), 1)[0]
    tl = p.integral_scale / p.v_hub
    # exact local slope of the Kaimal law at the band's geometric centre
    fc = math.sqrt(0.5 * 4.0)
    expected = -5 / 3 * 6 * fc * tl / (1 + 6 * fc * tl)
    assert slope == pytest.approx(expected, abs=0.02)


# --- seeds -------------------------------------------------------------------

def test_same_seed_same_series():
    p = TurbulenceParams(11.0, "A")
    a = turbulent_wind(p, 300.0, 0.05, 42)
    b = turbulent_wind(p, 300.0, 0.05, 42)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    c = turbulent_wind(p, 300.0, 0.05, 43)[1]
    assert not np.array_equal(a[1], c)


@pytest.mark.parametrize("stream, source", [
    ("per-wind", np.random.SeedSequence([7, 9000])),
    ("shared", 7)])
@pytest.mark.parametrize("exact_sigma", [False, True])
def test_record_is_the_documented_sum_of_cosines(stream, source,
                                                 exact_sigma):
    """FFT record = direct sum of cosines with the documented phases:
    default_rng(SeedSequence([seed, round(1000 V)])) per wind, or
    default_rng(seed) shared; amplitudes scaled to σ₁ if exact_sigma."""
    p, n, dt, seed = TurbulenceParams(9.0, "C"), 201, 0.5, 7
    t, v = turbulent_wind(p, (n - 1) * dt, dt, seed, exact_sigma=exact_sigma,
                          stream=stream)
    k = np.arange(1, 101)
    f = k / (n * dt)
    var = kaimal_spectrum(f, p) / (n * dt)
    if exact_sigma:
        var *= p.sigma1 ** 2 / var.sum()
    amp = np.sqrt(2 * var)
    phase = np.random.default_rng(source).uniform(0, 2 * np.pi, k.size)
    direct = 9.0 + np.cos(2 * np.pi * np.outer(t, f) + phase) @ amp
    np.testing.assert_allclose(v, direct, rtol=0, atol=1e-12)


def test_seed_sequence_rule():
    assert turbulence_seed_sequence(5, 16.0).entropy == [5, 16000]
    assert turbulence_seed_sequence(5, 8.0004).entropy == [5, 8000]
    assert turbulence_seed_sequence(0, 10.0005).entropy == [0, 10000]
    assert SEED_STREAMS == ("per-wind", "shared")


def _corr_sd(p1, p2, duration):
    """Standard deviation of the sample correlation of two independent
    records (Bartlett): sqrt(∫ S₁ S₂ df / (2 σ₁² σ₂² T))."""
    from scipy.integrate import quad
    num, _ = quad(lambda f: float(kaimal_spectrum(f, p1)
                                  * kaimal_spectrum(f, p2)), 0, np.inf,
                  limit=200)
    return math.sqrt(num / (2 * p1.sigma1 ** 2 * p2.sigma1 ** 2 * duration))


def test_same_seed_different_winds_uncorrelated():
    """Same seed at 8 and 16 m/s: independent streams.

    The sample correlation of two independent records has the standard
    deviation sd = 0.167 for 600 s records (so |r| < 0.1 cannot hold for
    every seed there) and 0.0278 for 6-h records, used here: every seed
    0-9 has |r| < 0.1 (measured at most 0.083), and the RMS of r over 40
    seeds is within ±40 % of sd (measured 0.030 over 200 seeds).  The
    shared stream (one phase set for every wind) gives r = 0.989 for every
    600 s record (0.986 for 6 h).
    """
    p8, p16 = TurbulenceParams(8.0, "B"), TurbulenceParams(16.0, "B")
    assert _corr_sd(p8, p16, 600.0) == pytest.approx(0.167, abs=5e-4)
    duration, dt = 21600.0, 1.0
    sd = _corr_sd(p8, p16, duration)
    assert sd == pytest.approx(0.0278, abs=1e-4)
    r = np.array([np.corrcoef(
        turbulent_wind(p8, duration, dt, s, min_speed=0.1)[1],
        turbulent_wind(p16, duration, dt, s)[1])[0, 1] for s in range(40)])
    assert np.all(np.abs(r[:10]) < 0.1)
    assert 0.6 * sd < math.sqrt(np.mean(r ** 2)) < 1.4 * sd
    for seed in (0, 3):
        a = turbulent_wind(p8, 600.0, 0.05, seed, stream="shared")[1]
        b = turbulent_wind(p16, 600.0, 0.05, seed, stream="shared")[1]
        assert np.corrcoef(a, b)[0, 1] == pytest.approx(0.989, abs=5e-4)


def test_same_wind_and_seed_same_record_whatever_the_class():
    """The stream depends on (mean wind, seed) only: the class or model
    scale the record, the phases stay."""
    a = turbulent_wind(TurbulenceParams(12.0, "A"), 600.0, 0.05, 3)[1]
    b = turbulent_wind(TurbulenceParams(12.0, "A"), 600.0, 0.05, 3)[1]
    np.testing.assert_array_equal(a, b)
    c = turbulent_wind(TurbulenceParams(12.0, "C", model="etm"), 600.0,
                       0.05, 3)[1]
    np.testing.assert_allclose(np.corrcoef(a, c)[0, 1], 1.0, rtol=1e-12)


def test_different_seeds_uncorrelated():
    """Sample correlation of independent records: std sqrt((4/7) T_L / T).

    40 pairs of 1-h records: every |ρ| below 4.5 standard deviations and
    their RMS within ±40 % of the prediction (the RMS of 40 samples has a
    relative standard deviation ≈ 1/sqrt(80) = 11 %, so ±3.6 of them).
    """
    p, duration, dt = TurbulenceParams(10.0, "B"), 3600.0, 0.5
    sd = math.sqrt(4 / 7 * p.integral_scale / p.v_hub / duration)
    rho = np.array([np.corrcoef(turbulent_wind(p, duration, dt, 2 * i)[1],
                                turbulent_wind(p, duration, dt, 2 * i + 1)[1]
                                )[0, 1] for i in range(40)])
    assert np.all(np.abs(rho) < 4.5 * sd)
    assert 0.6 * sd < math.sqrt(np.mean(rho ** 2)) < 1.4 * sd


# --- rotor filter ------------------------------------------------------------

def test_rotor_filter_is_first_order_low_pass():
    p, radius = TurbulenceParams(10.0, "B"), 20.0
    t, point = turbulent_wind(p, 600.0, 0.05, 5)
    _, rotor = turbulent_wind(p, 600.0, 0.05, 5, rotor_radius=radius,
                              rotor_filter="first-order")
    assert rotor.mean() == pytest.approx(10.0, rel=1e-14)
    n = t.size
    f = np.fft.rfftfreq(n, 0.05)[1:(n + 1) // 2]
    ratio = np.fft.rfft(rotor - 10)[1:(n + 1) // 2] / np.fft.rfft(
        point - 10)[1:(n + 1) // 2]
    tau = radius / 10.0
    np.testing.assert_allclose(ratio, 1 / (1 + 2j * np.pi * f * tau),
                               rtol=1e-8)
    assert rotor.std() < point.std()
    np.testing.assert_allclose(rotor_filter_gain(f, 10.0, radius),
                               1 / (1 + 2j * np.pi * f * tau), rtol=1e-14)


def _disc_pairs(radius, n, seed):
    """Distances of n pairs of independent uniform points of a disc."""
    rng = np.random.default_rng(seed)
    rho = radius * np.sqrt(rng.uniform(size=(2, n)))
    phi = rng.uniform(0.0, 2 * np.pi, size=(2, n))
    x, y = rho * np.cos(phi), rho * np.sin(phi)
    return np.hypot(x[0] - x[1], y[0] - y[1])


@pytest.mark.parametrize("radius", [21.65, 63.0])
def test_disc_distance_density_moments(radius):
    """Integral 1, mean 128 R/(45 π), mean square R² (= 2 E|x|²)."""
    from scipy.integrate import quad

    def moment(m):
        return quad(lambda r: r ** m * float(disc_distance_density(r, radius)),
                    0, 2 * radius, epsabs=0, epsrel=1e-12)[0]
    assert moment(0) == pytest.approx(1.0, rel=1e-10)
    assert moment(1) == pytest.approx(128 * radius / (45 * np.pi), rel=1e-10)
    assert moment(2) == pytest.approx(radius ** 2, rel=1e-10)
    np.testing.assert_array_equal(
        disc_distance_density([-1.0, 2 * radius + 1e-9], radius), 0.0)
    # against the Monte Carlo histogram of pair distances (2e5 pairs,
    # 20 bins: each bin's relative standard error is below 2 %)
    d = _disc_pairs(radius, 200_000, 1)
    edges = np.linspace(0, 2 * radius, 21)
    hist, _ = np.histogram(d, edges)
    expected = np.array([quad(lambda r: float(disc_distance_density(
        r, radius)), a, b)[0] for a, b in zip(edges[:-1], edges[1:])])
    np.testing.assert_allclose(hist / d.size, expected, rtol=0.08, atol=2e-4)


def test_iec_coherence_formula():
    p = TurbulenceParams(16.0, "B")
    r, f = 30.0, 0.2
    lc = 8.1 * 42.0
    by_hand = math.exp(-12 * math.sqrt((f * r / 16.0) ** 2
                                       + (0.12 * r / lc) ** 2))
    assert float(iec_coherence(r, f, p)) == pytest.approx(by_hand, rel=1e-14)
    assert p.coherence_scale == pytest.approx(lc, rel=1e-14)


@pytest.mark.parametrize("v, radius, hub", [(8.0, 21.65, 60.0),
                                            (16.0, 21.65, 60.0),
                                            (11.4, 63.0, 90.0),
                                            (25.0, 63.0, 90.0)])
def test_admittance_against_monte_carlo(v, radius, hub):
    """|χ|² = E_pairs[Coh(|x − x'|, f)] over 4e5 pairs of uniform points of
    the disc; tolerance 5 standard errors of the Monte Carlo mean."""
    p = TurbulenceParams(v, "B", hub_height=hub)
    d = _disc_pairs(radius, 400_000, 2)
    f = np.array([0.0, 0.01, 0.05, 0.1, 0.3, 1.0])
    coh = iec_coherence(d[:, None], f[None, :], p)
    mc, se = coh.mean(axis=0), coh.std(axis=0) / math.sqrt(d.size)
    chi2 = rotor_admittance(f, p, radius)
    assert np.all(np.abs(chi2 - mc) < 5 * se), (chi2 - mc) / se
    assert np.all(np.diff(chi2) < 0) and np.all((chi2 > 0) & (chi2 < 1))


def test_admittance_against_adaptive_quadrature():
    """The Gauss–Legendre evaluation against scipy's adaptive quad of the
    same 1-D integral ∫ p(r) Coh(r, f) dr, from f = 0 to 20 Hz and
    R = 1 to 120 m (q = 24 R √(...) from 0.005 to 3.6e3): < 1e-12."""
    from scipy.integrate import quad
    p = TurbulenceParams(9.0, "A")
    for radius in (1.0, 21.65, 63.0, 120.0):
        f = np.array([0.0, 1e-3, 0.02, 0.1, 0.5, 2.0, 20.0])
        chi2 = rotor_admittance(f, p, radius)
        ref = [quad(lambda r: float(disc_distance_density(r, radius)
                                    * iec_coherence(r, fi, p)),
                    0, 2 * radius, epsabs=0, epsrel=1e-13, limit=400)[0]
               for fi in f]
        np.testing.assert_allclose(chi2, ref, rtol=1e-12)
    # far above the cut-off: 2/(R² s²), s = 12 √((f/V)² + (0.12/L_c)²)
    f, radius = 500.0, 63.0
    s = 12 * math.hypot(f / 9.0, 0.12 / p.coherence_scale)
    assert float(rotor_admittance(f, p, radius)) == pytest.approx(
        2 / (radius * s) ** 2, rel=1e-3)


def test_coherence_and_admittance_against_pyconturb():
    """PyConTurb's IEC coherence matrix (an independent implementation):
    the same coherence for a pair of points (1e-12), and its mean over the
    1264 points of a 40 × 40 grid inside the disc (cell centres), the
    midpoint rule of the disc-pair integral, within 1 % of |χ|² at 0, 0.05
    and 0.2 Hz (measured 0.02 %, 0.18 %, 0.40 %: the grid's error)."""
    pd = pytest.importorskip("pandas")
    coherence = pytest.importorskip("pyconturb.coherence")
    p, radius = TurbulenceParams(16.0, "B"), 21.65

    def cor_mat(f, y, z):
        spat = pd.DataFrame([np.zeros(y.size), np.arange(y.size), y, z],
                            index=["k", "p_id", "y", "z"])
        return coherence.get_iec_cor_mat(f, spat, u_ref=p.v_hub,
                                         l_c=p.coherence_scale)
    pair = cor_mat([0.2], np.array([0.0, 30.0]), np.array([0.0, 0.0]))
    assert pair[0, 0, 1] == pytest.approx(float(iec_coherence(30.0, 0.2, p)),
                                          rel=1e-12)
    m = 40
    g = (np.arange(m) + 0.5) * 2 * radius / m - radius
    y, z = np.meshgrid(g, g)
    inside = y ** 2 + z ** 2 < radius ** 2
    f = np.array([0.0, 0.05, 0.2])
    grid = cor_mat(f, y[inside], z[inside]).mean(axis=(1, 2))
    np.testing.assert_allclose(grid, rotor_admittance(f, p, radius),
                               rtol=0.01)


def test_admittance_figures():
    """At 16 m/s, R = 21.65 m: |χ|² = 0.506 at 0.05 Hz and 0.514 at the
    Welch bin 50/1024 Hz = 0.0488 Hz, where the first-order filter passes
    0.853 (0.847 at 0.05 Hz)."""
    p = TurbulenceParams(16.0, "B")
    f = np.array([0.05, 50 / 1024])
    np.testing.assert_allclose(rotor_admittance(f, p, 21.65),
                               [0.5061, 0.5135], atol=1e-4)
    np.testing.assert_allclose(np.abs(rotor_filter_gain(f, 16.0, 21.65)) ** 2,
                               [0.8469, 0.8530], atol=1e-4)


def test_rotor_filter_is_the_coherence_admittance():
    """Default filter: each Fourier coefficient times |χ(f_k)|."""
    p, radius = TurbulenceParams(10.0, "B"), 20.0
    t, point = turbulent_wind(p, 600.0, 0.05, 5)
    _, rotor = turbulent_wind(p, 600.0, 0.05, 5, rotor_radius=radius)
    np.testing.assert_array_equal(
        rotor, turbulent_wind(p, 600.0, 0.05, 5, rotor_radius=radius,
                              rotor_filter="coherence")[1])
    assert rotor.mean() == pytest.approx(10.0, rel=1e-14)
    n = t.size
    f = np.fft.rfftfreq(n, 0.05)[1:(n + 1) // 2]
    ratio = np.fft.rfft(rotor - 10)[1:(n + 1) // 2] / np.fft.rfft(
        point - 10)[1:(n + 1) // 2]
    np.testing.assert_allclose(ratio, np.sqrt(rotor_admittance(f, p, radius)),
                               rtol=1e-8)
    assert ROTOR_FILTERS == ("coherence", "first-order")


# σ_rotor / σ_point of 600 s records at dt = 0.05 s, class B (the same for
# every seed): coherence and first-order filters
SIGMA_RATIOS = [
    (21.65, 60.0, 8.0, 0.7897, 0.8947),
    (21.65, 60.0, 16.0, 0.8028, 0.9033),
    (63.0, 90.0, 8.0, 0.6454, 0.7993),
    (63.0, 90.0, 16.0, 0.6646, 0.8148),
]


@pytest.mark.parametrize("radius, hub, v, coherence, first_order",
                         SIGMA_RATIOS)
def test_rotor_sigma_ratio_against_disc_average(radius, hub, v, coherence,
                                                first_order):
    """σ ratio of the rotor-effective record against an independent disc
    average: the variance of the disc mean is E_pairs[C(|x − x'|)], C(r) =
    Σ_k p_k Coh(r, f_k) the covariance of two points at distance r in the
    record's band, over 2000 Monte Carlo pairs of uniform points of the
    disc.  Required: within 3 %; measured 0.02 % apart, a tenth of the
    Monte Carlo standard error (0.0013-0.0021 in the ratio; 5 of them are
    allowed)."""
    p = TurbulenceParams(v, "B", hub_height=hub)
    t, point = turbulent_wind(p, 600.0, 0.05, 11)
    _, rotor = turbulent_wind(p, 600.0, 0.05, 11, rotor_radius=radius)
    _, first = turbulent_wind(p, 600.0, 0.05, 11, rotor_radius=radius,
                              rotor_filter="first-order")
    ratio = rotor.std() / point.std()
    n = t.size
    f = np.arange(1, (n + 1) // 2) / (n * 0.05)
    weight = kaimal_spectrum(f, p)
    weight /= weight.sum()
    d = _disc_pairs(radius, 2000, 3)
    cov = np.concatenate([iec_coherence(c[:, None], f[None, :], p) @ weight
                          for c in np.array_split(d, 8)])
    mc = math.sqrt(cov.mean())
    se = cov.std() / math.sqrt(d.size) / (2 * mc)
    assert ratio == pytest.approx(mc, rel=0.03)
    assert abs(ratio - mc) < 5 * se
    assert ratio == pytest.approx(coherence, abs=1e-4)
    assert first.std() / point.std() == pytest.approx(first_order, abs=1e-4)


def test_min_speed_clips():
    p = TurbulenceParams(2.0, "A+", model="etm")
    with pytest.raises(ModelDomainError, match=r"V = .* at t = .* must be "
                                               r"> 0 m/s"):
        turbulent_wind(p, 3600.0, 0.1, 0)
    _, v = turbulent_wind(p, 3600.0, 0.1, 0, min_speed=0.5)
    assert v.min() == 0.5


# --- bad inputs --------------------------------------------------------------

P = TurbulenceParams(10.0)


@pytest.mark.parametrize("call, exc, match", [
    (lambda: TurbulenceParams(0.0), ValueError, r"v_hub must be positive"),
    (lambda: TurbulenceParams(-3.0), ValueError, r"v_hub must be positive"),
    (lambda: TurbulenceParams(float("nan")), ValueError,
     r"v_hub must be finite"),
    (lambda: TurbulenceParams("10"), ValueError, r"v_hub must be a real"),
    (lambda: TurbulenceParams(10.0, "D"), ValueError,
     r"unknown turbulence class 'D'; allowed: 'A\+', 'A', 'B', 'C'"),
    (lambda: TurbulenceParams(10.0, wind_class="IV"), ValueError,
     r"unknown wind class 'IV'; allowed: 'I', 'II', 'III'"),
    (lambda: TurbulenceParams(10.0, model="nwp"), ValueError,
     r"unknown turbulence model 'nwp'; allowed: 'ntm', 'etm'"),
    (lambda: TurbulenceParams(10.0, hub_height=0), ValueError,
     r"hub_height must be positive"),
    (lambda: turbulent_wind(P, 10.0, 10.0, 1), ValueError,
     r"dt must be < duration, got dt = 10 s and duration = 10 s"),
    (lambda: turbulent_wind(P, 10.0, 20.0, 1), ValueError,
     r"dt must be < duration"),
    (lambda: turbulent_wind(P, float("nan"), 0.1, 1), ValueError,
     r"duration must be finite"),
    (lambda: turbulent_wind(P, 600.0, 0.0, 1), ValueError,
     r"dt must be positive"),
    (lambda: turbulent_wind(P, 600.0, float("inf"), 1), ValueError,
     r"dt must be finite"),
    (lambda: turbulent_wind(P, 1e9, 0.01, 1), ValueError,
     r"1e\+11 samples exceeds the limit of 1e\+07"),
    (lambda: turbulent_wind(P, 600.0, 0.1, -1), ValueError,
     r"seed must be an integer >= 0, got -1"),
    (lambda: turbulent_wind(P, 600.0, 0.1, 1.5), TypeError,
     r"seed must be an integer >= 0, got 1.5"),
    (lambda: turbulent_wind(P, 600.0, 0.1, None), TypeError,
     r"seed must be an integer"),
    (lambda: turbulent_wind(10.0, 600.0, 0.1, 1), TypeError,
     r"params must be a TurbulenceParams, got float"),
    (lambda: turbulent_wind(P, 600.0, 0.1, 1, rotor_radius=-2), ValueError,
     r"rotor_radius must be positive"),
    (lambda: turbulent_wind(P, 600.0, 0.1, 1, min_speed=0), ValueError,
     r"min_speed must be positive"),
    (lambda: kaimal_spectrum([-1.0], P), ValueError, r"frequencies >= 0"),
    (lambda: turbulent_wind(P, 600.0, 0.1, 1, exact_sigma="yes"), TypeError,
     r"exact_sigma must be True or False, got 'yes'"),
    (lambda: turbulent_wind(P, 600.0, 0.1, 1, exact_sigma=None), TypeError,
     r"exact_sigma must be True or False, got None"),
    (lambda: turbulent_wind(P, 600.0, 0.1, 1, rotor_filter="tau"),
     ValueError, r"unknown rotor_filter 'tau'; allowed: 'coherence', "
                 r"'first-order'"),
    (lambda: turbulent_wind(P, 600.0, 0.1, 1, rotor_filter=True), TypeError,
     r"rotor_filter must be one of 'coherence', 'first-order', got True "
     r"\(bool\)"),
    (lambda: turbulent_wind(P, 600.0, 0.1, 1, stream="global"), ValueError,
     r"unknown stream 'global'; allowed: 'per-wind', 'shared'"),
    (lambda: turbulent_wind(P, 600.0, 0.1, 1, stream=None), TypeError,
     r"stream must be one of 'per-wind', 'shared', got None"),
    (lambda: turbulent_wind(P, 600.0, 0.1, 1, rotor_radius=float("nan")),
     ValueError, r"rotor_radius must be finite"),
    (lambda: rotor_admittance([0.1, float("nan")], P, 20.0), ValueError,
     r"f must be finite"),
    (lambda: rotor_admittance([-0.1], P, 20.0), ValueError,
     r"f must be finite frequencies >= 0 Hz"),
    (lambda: rotor_admittance(["a"], P, 20.0), TypeError,
     r"f must be numeric"),
    (lambda: rotor_admittance(0.1, P, -20.0), ValueError,
     r"rotor_radius must be positive, got -20.0"),
    (lambda: rotor_admittance(0.1, P, float("nan")), ValueError,
     r"rotor_radius must be finite"),
    (lambda: rotor_admittance(0.1, 10.0, 20.0), TypeError,
     r"params must be a TurbulenceParams, got float"),
    (lambda: disc_distance_density(1.0, 0.0), ValueError,
     r"radius must be positive, got 0.0"),
    (lambda: disc_distance_density(float("nan"), 1.0), ValueError,
     r"r must be finite"),
    (lambda: iec_coherence(-1.0, 0.1, P), ValueError,
     r"r must be finite separations >= 0 m"),
    (lambda: iec_coherence(1.0, -0.1, P), ValueError,
     r"f must be finite frequencies >= 0 Hz"),
    (lambda: turbulence_seed_sequence(-1, 8.0), ValueError,
     r"seed must be an integer >= 0, got -1"),
    (lambda: turbulence_seed_sequence(1, float("nan")), ValueError,
     r"v_hub must be finite"),
    (lambda: turbulence_seed_sequence(1, -8.0), ValueError,
     r"v_hub must be positive, got -8.0"),
    (lambda: turbulent_wind(TurbulenceParams(500.0), 60.0, 0.1, 0),
     ValueError,
     r"v_hub = 500 m/s is above MAX_MEAN = 50 m/s, the extreme 10-min "
     r"mean of IEC 61400-1 \(V_ref of wind class I\)"),
])
def test_bad_input(call, exc, match):
    with pytest.raises(exc, match=match):
        call()


def test_frozen():
    with pytest.raises(AttributeError):
        P.v_hub = 3.0
    assert MAX_SAMPLES == 10_000_000
