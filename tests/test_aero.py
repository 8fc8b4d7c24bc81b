"""Cp surface, tip-speed ratio, aerodynamic torque and power."""

import math

import numpy as np
import pytest

import windctl
from windctl.model.aero import CpCoefficients


def cp_by_hand(lam, beta):
    """Table II formula written out independently of windctl."""
    inv = 1.0 / (lam + 0.08 * beta) - 0.035 / (beta ** 3 + 1.0)
    return 0.4 * (116.0 * inv - 0.4 * beta - 5.0) * math.exp(-21.0 * inv) \
        + 0.02 * lam


@pytest.mark.parametrize("lam, beta, expected", [
    # 1/λi = 1/8 − 0.035 = 0.09 → 0.4 (10.44 − 5) e^−1.89 + 0.16
    (8.0, 0.0, 0.4 * 5.44 * math.exp(-1.89) + 0.16),
    # 1/λi = 1/10 − 0.035 = 0.065 → 0.4 (7.54 − 5) e^−1.365 + 0.2
    (10.0, 0.0, 0.4 * 2.54 * math.exp(-1.365) + 0.2),
    # β = 1: 1/λi = 1/8.08 − 0.0175
    (8.0, 1.0, 0.4 * (116 * (1 / 8.08 - 0.0175) - 0.4 - 5)
     * math.exp(-21 * (1 / 8.08 - 0.0175)) + 0.16),
    # β = 10: 1/λi = 1/6.8 − 0.035/1001
    (6.0, 10.0, 0.4 * (116 * (1 / 6.8 - 0.035 / 1001) - 4 - 5)
     * math.exp(-21 * (1 / 6.8 - 0.035 / 1001)) + 0.12),
    (5.0, 29.0, cp_by_hand(5.0, 29.0)),
])
def test_cp_hand_values(lam, beta, expected):
    np.testing.assert_allclose(windctl.cp(lam, beta), expected, rtol=1e-13)


def test_cp_hand_value_numbers():
    # the first two rows above evaluated on paper: 0.48873, 0.45947
    np.testing.assert_allclose(windctl.cp([8.0, 10.0], 0.0),
                               [0.488732, 0.459467], atol=1e-6)


def test_cp_vectorised_broadcasts():
    lam = np.linspace(2, 14, 7)[:, None]
    beta = np.array([0.0, 5.0, 20.0])[None, :]
    out = windctl.cp(lam, beta)
    assert out.shape == (7, 3)
    expected = [[cp_by_hand(a, b) for b in beta[0]] for a in lam[:, 0]]
    np.testing.assert_allclose(out, expected, rtol=1e-13)


def test_cp_custom_coefficients():
    c = CpCoefficients(c6=0.0)
    np.testing.assert_allclose(windctl.cp(8.0, 0.0, c),
                               cp_by_hand(8.0, 0.0) - 0.16, rtol=1e-13)


@pytest.mark.parametrize("lam, beta, match", [
    (0.0, 0.0, "lambda"),
    (-1.0, 0.0, "lambda"),
    (8.0, -1.0, "beta"),
    (8.0, -3.0, "beta"),
    (float("nan"), 0.0, "finite"),
    (8.0, float("inf"), "finite"),
    ("a", 0.0, "numeric"),
    (8.0, 90.0, r"Cp = -3\.1926 is outside the model's domain: at lambda "
                r"= 8, beta = 90 deg it is below -1"),
])
def test_cp_domain_errors(lam, beta, match):
    with pytest.raises(ValueError, match=match):
        windctl.cp(lam, beta)


def test_power_and_torque_by_hand():
    p = windctl.TurbineParams()
    omega, v, beta = 4.0, 10.0, 0.0
    lam = 21.65 * 4.0 / 10.0
    pt = 0.5 * 1.29 * math.pi * 21.65 ** 2 * cp_by_hand(lam, 0.0) * 1000.0
    np.testing.assert_allclose(windctl.tip_speed_ratio(omega, v, p.radius),
                               lam, rtol=1e-15)
    np.testing.assert_allclose(windctl.aero_power(omega, v, beta), pt,
                               rtol=1e-13)
    # paper's torque formula ½ρπR³V²Cp/λ equals P_t/ω
    tt = 0.5 * 1.29 * math.pi * 21.65 ** 3 * 100.0 * cp_by_hand(lam, 0) / lam
    np.testing.assert_allclose(windctl.aero_torque(omega, v, beta), tt,
                               rtol=1e-13)
    np.testing.assert_allclose(tt, pt / omega, rtol=1e-13)


@pytest.mark.parametrize("omega, v, match", [
    (0.0, 8.0, "omega"), (-1.0, 8.0, "omega"),
    (3.0, 0.0, "v ="), (3.0, -2.0, "v ="),
])
def test_power_domain_errors(omega, v, match):
    with pytest.raises(ValueError, match=match):
        windctl.aero_power(omega, v, 0.0)


def test_domain_error_is_value_error_with_signal():
    with pytest.raises(windctl.ModelDomainError) as info:
        windctl.aero_torque(3.0, -1.0, 0.0)
    assert info.value.signal == "v" and info.value.value == -1.0


def test_pitch_domain_bound_is_where_the_surface_turns_unphysical():
    """BETA_MIN = -0.5 deg: above it |Cp| < 1 over lambda in [0.5, 20];
    0.1 deg below it Cp already falls under -1 (and -1e12 at -0.99)."""
    from windctl.model.aero import BETA_MIN, _cp, CpCoefficients
    lam = np.linspace(0.5, 20, 4000)
    c = CpCoefficients()
    for beta in np.linspace(BETA_MIN, 2.0, 26):
        assert np.min(_cp(lam, beta, c)) > -1.0
        assert np.max(_cp(lam, beta, c)) < 16 / 27          # Betz
    assert np.min(_cp(lam, BETA_MIN - 0.1, c)) < -1.0
    assert np.min(_cp(lam, -0.99, c)) < -1e11


@pytest.mark.parametrize("beta", [-0.999, -0.95, -0.51])
def test_cp_refuses_pitch_below_domain(beta):
    with pytest.raises(windctl.ModelDomainError,
                       match=r"beta = .* the pitch must be >= -0.5 deg"):
        windctl.cp(8.0, beta)


def test_cp_below_minus_one_is_refused_only_by_windctl_cp():
    """The surface the solvers search evaluates the whole formula."""
    from windctl.model.rotor import AnalyticSurface
    assert AnalyticSurface().cp(8.0, 90.0) == pytest.approx(-3.1926, abs=1e-4)
    assert windctl.cp(8.0, 45.0) > -1
