"""The iP and PI blocks: estimators, the iP-PI identity, limits, errors."""

import numpy as np
import pytest
import control as ct

from windctl.control import (IPParams, PIParams, ip_controller,
                                 ip_design, ip_initial_state, pi_controller)
from windctl.control.ip import ip_output


def _drive(sys, y, y_ref, x0):
    T = sys.dt * np.arange(len(y))
    return ct.input_output_response(sys, T, [y, y_ref], X0=x0)


# ---- the estimation of F -------------------------------------------------

@pytest.mark.parametrize("estimator", ["algebraic", "mean"])
@pytest.mark.parametrize("dt, window", [(0.1, 1.0), (0.05, 20.0)])
def test_estimator_exact_slope_of_a_ramp(estimator, dt, window):
    """y = y0 + c t with u = 0: F_est = c exactly."""
    d = ip_design(IPParams(K_P=1.0, alpha=2.0, window=window,
                           estimator=estimator), dt)
    n, c = d.n, -0.37
    y = 3.0 + c * dt * np.arange(n + 1)
    x = np.concatenate((y[:n], np.zeros(n), [0.0]))
    _, f_est = ip_output(0, x, [y[n], 0.0], d)
    np.testing.assert_allclose(f_est, c, rtol=1e-10)


@pytest.mark.parametrize("estimator", ["algebraic", "mean", "crude"])
def test_estimator_exact_for_first_order_plant_with_known_F(estimator):
    """Sampled plant y_{k+1} = y_k + dt (F + α u_k) with a random u: every
    estimate equals F (the algebraic weights are built to be exact, the
    mean telescopes)."""
    rng = np.random.default_rng(1)
    dt, alpha, F = 0.05, -5e-7, 0.123
    d = ip_design(IPParams(K_P=1, alpha=alpha, window=1.0,
                           estimator=estimator), dt)
    n = d.n
    u = rng.uniform(0, 162e3, n)
    y = np.concatenate(([2.0], 2.0 + dt * np.cumsum(F + alpha * u)))
    x = np.concatenate((y[:n], u, [0.0]))
    _, f_est = ip_output(0, x, [y[n], 0.0], d)
    np.testing.assert_allclose(f_est, F, rtol=1e-9)


def test_algebraic_weights_tend_to_the_papers_integral():
    """As dt → 0 the discrete weights approach the kernels of
    F = −(6/τ³)∫[(τ − 2σ) y + α σ(τ − σ) u] dσ."""
    tau, dt = 2.0, 1e-3
    d = ip_design(IPParams(K_P=1, alpha=1, window=tau), dt)
    sigma = dt * np.arange(d.n + 1)
    np.testing.assert_allclose(d.y_weights / dt,
                               -6 / tau ** 3 * (tau - 2 * sigma),
                               atol=5e-3 * 6 / tau ** 2)
    s_u = sigma[:-1] + dt / 2
    np.testing.assert_allclose(d.u_weights / dt,
                               6 / tau ** 3 * s_u * (tau - s_u),
                               atol=5e-3 * 6 / tau)


# ---- the iP-PI identity ---------------------------------------------------

def test_crude_ip_equals_velocity_form_pi():
    """With the crude estimator, iP ≡ PI with Kp = −1/(α dt),
    Ki = −K_P/(α dt) (Fliess-Join), exactly, on a random sequence."""
    rng = np.random.default_rng(7)
    dt, K_P, alpha = 0.05, 0.45, -5e-7
    n = 500
    y = 3.0 + 0.3 * rng.standard_normal(n)
    y_ref = 3.0 + 0.3 * rng.standard_normal(n)
    ip = ip_controller(IPParams(K_P=K_P, alpha=alpha, estimator="crude"),
                       dt)
    pi = pi_controller(PIParams(Kp=-1 / (alpha * dt),
                                Ki=-K_P / (alpha * dt), anti_windup="none"),
                       dt)
    u0, kp = 50e3, -1 / (alpha * dt)
    e0 = y[0] - y_ref[0]
    # the iP has seen y = y[0], y* = y_ref[0] and u = u0 for a window;
    # the same past for the PI is the integral term u0 − Kp e0
    r_ip = _drive(ip, y, y_ref, ip_initial_state(ip.windctl_design, y[0],
                                                 u0, y_ref[0]))
    r_pi = _drive(pi, y, y_ref, [u0 - kp * e0, u0])
    np.testing.assert_allclose(r_ip.outputs[0], r_pi.outputs[0], rtol=1e-12,
                               atol=1e-6)
    # and by hand: Δu_k = Kp Δe_k + Ki dt e_k
    e = y - y_ref
    du = -np.diff(e) / (alpha * dt) - K_P / alpha * e[1:]
    np.testing.assert_allclose(np.diff(r_ip.outputs[0]), du, rtol=1e-9,
                               atol=1e-6)


def test_ip_closes_a_first_order_loop_with_rate_K_P():
    """Plant dy/dt = −a y + b u with α = b: the error decays at K_P."""
    dt, K_P, a, b = 0.01, 2.0, 0.5, 3.0
    ip = ip_controller(IPParams(K_P=K_P, alpha=b, window=0.2), dt,
                       y="y", y_ref="r", u="u")
    plant = ct.nlsys(lambda t, x, u, p: x + dt * (-a * x + b * u),
                     lambda t, x, u, p: x, inputs=["u"], outputs=["y"],
                     states=1, dt=dt, name="plant")
    loop = ct.interconnect([plant, ip], inputs=["r"],
                           outputs=["y", "u", "ip_F"])
    T = dt * np.arange(401)
    x0 = np.concatenate(([0.0], ip_initial_state(ip.windctl_design, 0.0,
                                                 0.0, 1.0)))
    r = ct.input_output_response(loop, T, [np.ones_like(T)], X0=x0)
    e = r.outputs[0] - 1.0
    k = np.searchsorted(T, [1.0, 2.0])
    # after the window has filled: e(2)/e(1) ≈ exp(−K_P)
    np.testing.assert_allclose(e[k[1]] / e[k[0]], np.exp(-K_P), rtol=0.1)


# ---- limits ----------------------------------------------------------------

@pytest.mark.parametrize("make", [
    lambda: ip_controller(IPParams(K_P=0.45, alpha=-5e-7, window=1.0,
                                   u_min=0, u_max=162e3), 0.05),
    lambda: pi_controller(PIParams(Kp=5e5, Ki=1e4, u_min=0, u_max=162e3),
                          0.05),
])
def test_outputs_never_leave_limits(make):
    sys = make()
    rng = np.random.default_rng(3)
    n = 2000
    y = 3 + rng.standard_normal(n)
    x0 = sys.windctl_initial_state({"omega": 3.0, "Tg": 80e3,
                                    "omega_ref": 3.0})
    r = _drive(sys, y, np.full(n, 3.0), x0)
    u = r.outputs[0]
    assert u.min() >= 0 and u.max() <= 162e3
    assert (u == 0).any() and (u == 162e3).any()    # it did saturate


def test_rate_limit():
    sys = pi_controller(PIParams(Kp=1e6, Ki=0, rate_limit=1e4), 0.1)
    r = _drive(sys, np.full(50, 4.0), np.full(50, 3.0), [0.0, 0.0])
    np.testing.assert_allclose(np.diff(r.outputs[0]), 1e3)   # 1e4 · 0.1


@pytest.mark.parametrize("anti_windup, bound", [("clamping", 2.0),
                                                ("back-calculation", 4.0)])
def test_pi_recovers_after_long_saturation(anti_windup, bound):
    """500 s saturated high, then the error reverses: the output leaves
    the limit within `bound` s; without anti-windup it stays for > 100 s."""
    dt = 0.05
    n1, n2 = int(500 / dt), int(200 / dt)
    y = np.concatenate((np.full(n1, 4.0), np.full(n2, 2.5)))
    y_ref = np.full(n1 + n2, 3.0)
    times = {}
    for aw in (anti_windup, "none"):
        sys = pi_controller(PIParams(Kp=5e5, Ki=1e4, u_min=0, u_max=162e3,
                                     anti_windup=aw), dt)
        u = _drive(sys, y, y_ref, [80e3, 80e3]).outputs[0]
        assert np.all(u[n1 - 10:n1] == 162e3)
        left = np.flatnonzero(u[n1:] < 162e3)
        times[aw] = left[0] * dt if left.size else np.inf
    assert times[anti_windup] <= bound
    assert times["none"] > 100.0


def test_ip_f_estimate_output_and_names():
    sys = ip_controller(IPParams(K_P=1, alpha=1, window=1.0), 0.1,
                        name="pitch", y="omega", u="beta")
    assert sys.output_labels == ["beta", "pitch_F"]
    assert sys.nstates == 2 * 10 + 1 and sys.dt == 0.1


# ---- bad input ---------------------------------------------------------------

@pytest.mark.parametrize("kwargs, match", [
    (dict(K_P=1, alpha=0), "alpha must be non-zero"),
    (dict(K_P=np.nan, alpha=1), "K_P must be finite"),
    (dict(K_P=1, alpha=1, u_min=5, u_max=5), "u_min < u_max"),
    (dict(K_P=1, alpha=1, u_min=6, u_max=5), "u_min < u_max"),
    (dict(K_P=1, alpha=1, window=0), "window must be positive"),
    (dict(K_P=1, alpha=1, rate_limit=-1), "rate_limit must be positive"),
    (dict(K_P=1, alpha=1, estimator="kalman"),
     "allowed: 'algebraic', 'mean', 'crude'"),
    (dict(K_P=1, alpha=1, u_max=np.nan), "u_max must not be NaN"),
])
def test_ip_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        IPParams(**kwargs)


@pytest.mark.parametrize("dt, window, match", [
    (0.0, 1.0, "dt must be positive"),
    (-0.1, 1.0, "dt must be positive"),
    (0.1, 0.1, "at least two samples"),
    (0.1, 0.14, "at least two samples"),
])
def test_ip_bad_design(dt, window, match):
    with pytest.raises(ValueError, match=match):
        ip_controller(IPParams(K_P=1, alpha=1, window=window), dt)


@pytest.mark.parametrize("kwargs, match", [
    (dict(Kp=0, Ki=0), "both zero"),
    (dict(Kp=1, Ki=1, u_min=1, u_max=0), "u_min < u_max"),
    (dict(Kp=1, Ki=1, anti_windup="magic"),
     "allowed: 'clamping', 'back-calculation', 'none'"),
    (dict(Kp=1, Ki=0, anti_windup="back-calculation"), "tracking_time"),
    (dict(Kp=np.inf, Ki=1), "Kp must be finite"),
])
def test_pi_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        PIParams(**kwargs)


def test_pi_bad_dt():
    with pytest.raises(ValueError, match="dt must be positive"):
        pi_controller(PIParams(Kp=1, Ki=1), 0)


# ---- wrong types and signs -------------------------------------------------

@pytest.mark.parametrize("kwargs, error, match", [
    (dict(K_P=0, alpha=1), ValueError, r"K_P must be > 0 .* got K_P = 0\.0"),
    (dict(K_P=-1, alpha=1), ValueError, r"K_P must be > 0 .* K_P = -1\.0"),
    (dict(K_P="1", alpha=1), TypeError, r"K_P must be a real number, got '1'"),
    (dict(K_P=True, alpha=1), TypeError, "K_P must be a real number, got "
                                         r"True \(bool\)"),
    (dict(K_P=1, alpha=[1, 2]), TypeError, "alpha must be a real number"),
    (dict(K_P=1, alpha=1, window="1"), TypeError, "window must be a real"),
    (dict(K_P=1, alpha=1, u_min="0"), TypeError, "u_min must be a real"),
    (dict(K_P=1, alpha=1, u_max=False), TypeError, "u_max must be a real"),
    (dict(K_P=1, alpha=1, reference_derivative="no"), TypeError,
     r"reference_derivative must be True or False, got 'no' \(str\)"),
    (dict(K_P=1, alpha=1, reference_derivative=0), TypeError,
     "reference_derivative must be True or False, got 0"),
])
def test_ip_refuses_wrong_types_and_signs(kwargs, error, match):
    with pytest.raises(error, match=match):
        IPParams(**kwargs)


def test_ip_keeps_numpy_numbers_and_bools():
    p = IPParams(K_P=np.float32(0.5), alpha=np.array(-2.0),
                 reference_derivative=np.bool_(False))
    assert (p.K_P, p.alpha, p.reference_derivative) == (0.5, -2.0, False)
    assert type(p.K_P) is float and type(p.reference_derivative) is bool


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(Kp="1", Ki=1), TypeError, r"Kp must be a real number, got '1'"),
    (dict(Kp=1, Ki=True), TypeError, "Ki must be a real number, got True"),
    (dict(Kp=1, Ki=1, rate_limit="2"), TypeError, "rate_limit must be a real"),
    (dict(Kp=1, Ki=1, tracking_time=-1), ValueError,
     "tracking_time = -1 is used only by anti_windup='back-calculation', "
     "not 'clamping'"),
    (dict(Kp=1, Ki=1, anti_windup="none", tracking_time=2.0), ValueError,
     "used only by anti_windup='back-calculation'"),
    (dict(Kp=1, Ki=1, anti_windup="back-calculation", tracking_time=-1),
     ValueError, "tracking_time must be positive, got -1.0"),
    (dict(Kp=1, Ki=1, anti_windup="back-calculation", tracking_time="1"),
     TypeError, "tracking_time must be a real number"),
])
def test_pi_refuses_wrong_types(kwargs, error, match):
    with pytest.raises(error, match=match):
        PIParams(**kwargs)


def test_type_errors_are_value_errors_too():
    # code that catches the ValueError of windctl's checks keeps working
    with pytest.raises(ValueError, match="Kp must be a real number"):
        PIParams(Kp="1", Ki=1)
