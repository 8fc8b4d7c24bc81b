"""Tests of windctl.analysis.loads: travel, duty cycle, rainflow DEL, energy.

Hand formulas (ASTM E1049-85 rainflow, Palmgren-Miner):
DEL = (Σ n_i S_i^m / N_eq)^(1/m).
"""

import sys

import numpy as np
import pytest

from windctl.analysis import loads
from windctl.analysis.loads import (WOHLER_EXPONENTS, EQUIVALENT_FREQUENCY,
                           travel_rate, direction_changes_rate,
                           rainflow_cycles, damage_equivalent_load,
                           time_at_limits, energy, cost_metrics, COST_UNITS)


def test_defaults():
    assert WOHLER_EXPONENTS == {"steel": 4.0, "composite": 10.0}
    assert EQUIVALENT_FREQUENCY == 1.0


# --- DEL ---------------------------------------------------------------------

@pytest.mark.parametrize("amp, periods, m", [(1.0, 10, 4.0), (3.5, 7, 10.0),
                                             (0.2, 50, 3.0)])
def test_del_of_cosine_is_its_range(amp, periods, m):
    """A constant-amplitude cycle: DEL = its range 2A when N_eq = n."""
    t = np.linspace(0.0, periods, 40 * periods + 1)    # peaks on samples
    y = 5.0 + amp * np.cos(2 * np.pi * t)
    ranges, counts = rainflow_cycles(y)
    np.testing.assert_allclose(ranges, 2 * amp, rtol=1e-12)
    assert counts.sum() * 1.0 == pytest.approx(periods)
    assert damage_equivalent_load(t, y, m, n_eq=periods) == pytest.approx(
        2 * amp, rel=1e-12)


def test_del_of_sine_with_its_end_half_cycles():
    """sin over n periods: 2n − 1 half cycles of 2A and two of A."""
    n, amp, m = 6, 2.0, 4.0
    t = np.linspace(0.0, n, 40 * n + 1)
    y = amp * np.sin(2 * np.pi * t)
    hand = (((2 * n - 1) * 0.5 * (2 * amp) ** m + 2 * 0.5 * amp ** m) / n) \
        ** (1 / m)
    assert damage_equivalent_load(t, y, m, n_eq=n) == pytest.approx(
        hand, rel=1e-12)


def two_level(big, small, n, k):
    """Reversals −B, then n times [B, (B − s, B) × k, −B]."""
    rev = [-big]
    for _ in range(n):
        rev += [big] + [big - small, big] * k + [-big]
    return np.array(rev, dtype=float)


@pytest.mark.parametrize("m", [1.0, 3.0, 4.0, 5.0, 8.0, 10.0, 12.0])
def test_del_scaling_with_wohler_exponent(m):
    """n cycles of range 2B carrying n k cycles of range s."""
    big, small, n, k = 3.0, 1.5, 5, 4
    y = two_level(big, small, n, k)
    t = np.arange(y.size, dtype=float)
    n_eq = 100.0
    hand = ((n * (2 * big) ** m + n * k * small ** m) / n_eq) ** (1 / m)
    assert damage_equivalent_load(t, y, m, n_eq) == pytest.approx(hand,
                                                                  rel=1e-12)


def test_del_default_n_eq_is_one_hertz():
    t = np.linspace(0.0, 20.0, 801)          # 20 s: N_eq = 20
    y = np.cos(2 * np.pi * 0.5 * t)          # 10 cycles of range 2
    assert damage_equivalent_load(t, y) == pytest.approx(
        2 * (10 / 20) ** (1 / 4), rel=1e-12)
    assert damage_equivalent_load(t, y, 10.0) == pytest.approx(
        2 * (10 / 20) ** (1 / 10), rel=1e-12)


def test_del_large_loads_at_high_exponent():
    t = np.linspace(0.0, 10.0, 401)
    y = 1e6 * np.cos(2 * np.pi * t)           # (2e6)^12 ~ 4e75: no overflow
    assert damage_equivalent_load(t, y, 12.0, n_eq=10) == pytest.approx(
        2e6, rel=1e-12)


def test_del_constant_signal_is_zero():
    assert damage_equivalent_load([0.0, 1.0, 2.0], [4.0, 4.0, 4.0]) == 0.0


def test_missing_rainflow_says_how_to_mend(monkeypatch):
    """rainflow is a core dependency: only a broken install lacks it."""
    monkeypatch.setitem(sys.modules, "rainflow", None)
    with pytest.raises(ImportError, match=r"a dependency of windctl: pip "
                                          r"install rainflow"):
        damage_equivalent_load([0.0, 1.0, 2.0], [0.0, 1.0, 0.0])
    # the rest of the module works without it
    assert travel_rate([0.0, 1.0], [0.0, 2.0]) == 2.0


# --- travel, duty cycle ------------------------------------------------------

def test_duty_cycle_of_a_ramp():
    """0 -> 10 deg at 2 deg/s from t = 5 s, then held: 10 deg over 20 s."""
    t = np.arange(0.0, 20.0 + 1e-9, 0.05)
    u = np.clip(2.0 * (t - 5.0), 0.0, 10.0)
    assert travel_rate(t, u) == pytest.approx(10.0 / 20.0, rel=1e-12)
    assert direction_changes_rate(t, u) == 0.0


def test_duty_cycle_of_a_triangle():
    """Triangle of amplitude 3, period 4 s, over 40 s: 10 periods."""
    t = np.arange(0.0, 40.0 + 1e-9, 0.1)
    u = 3.0 * (2 / np.pi) * np.arcsin(np.sin(2 * np.pi * t / 4.0))
    # travel per period: 4 × amplitude
    assert travel_rate(t, u) == pytest.approx(10 * 4 * 3.0 / 40.0, rel=1e-9)
    # two reversals per period, 20 in all (the end is not a reversal)
    assert direction_changes_rate(t, u) == pytest.approx(20 / 40.0)


def test_time_at_limits():
    t = np.arange(0.0, 10.0 + 1e-9, 0.5)       # 20 intervals of 0.5 s
    u = np.where(t < 3.0, 0.0, np.where(t >= 8.0, 45.0, 10.0))
    # at 0 on [0, 3) (6 samples), at 45 from 8 s (samples 8.0 .. 9.5: 4)
    assert time_at_limits(t, u, 0.0, 45.0) == pytest.approx(5.0)


def test_energy():
    t = np.linspace(0.0, 600.0, 12001)
    assert energy(t, np.full_like(t, 6e5)) == pytest.approx(3.6e8, rel=1e-12)
    assert energy(t, 1e3 * t) == pytest.approx(1e3 * 600 ** 2 / 2, rel=1e-12)


def test_cost_metrics_keys_and_values():
    t = np.arange(0.0, 100.0 + 1e-9, 0.05)
    tg = 1.2e5 + 1e4 * np.cos(2 * np.pi * 0.5 * t)
    beta = np.clip(2.0 * (t - 5.0), 0.0, 10.0)
    pe = np.full_like(t, 5e5)
    m = cost_metrics(t, tg, beta, pe, (0.0, 162e3), (0.0, 45.0))
    assert set(m) == set(COST_UNITS)
    assert m["Tg_del"] == pytest.approx(2e4 * (50 / 100) ** 0.25, rel=1e-12)
    assert m["beta_travel_rate"] == pytest.approx(0.1, rel=1e-12)
    # beta = 0 at the 101 samples t = 0 .. 5 s, each held 0.05 s
    assert m["beta_time_at_limits"] == pytest.approx(101 * 0.05)
    assert m["energy"] == pytest.approx(5e7, rel=1e-12)


# --- bad inputs --------------------------------------------------------------

T3 = [0.0, 1.0, 2.0]


@pytest.mark.parametrize("call, match", [
    (lambda: damage_equivalent_load(T3, [1.0, 2.0, 1.0], m=0),
     r"m must be positive"),
    (lambda: damage_equivalent_load(T3, [1.0, 2.0, 1.0], m=float("nan")),
     r"m must be finite"),
    (lambda: damage_equivalent_load(T3, [1.0, 2.0, 1.0], n_eq=-1),
     r"n_eq must be positive"),
    (lambda: damage_equivalent_load(T3, [1.0, 2.0]),
     r"y must have the shape of t \(3,\), got \(2,\)"),
    (lambda: damage_equivalent_load(T3, [1.0, np.nan, 2.0]),
     r"y must be finite"),
    (lambda: rainflow_cycles([1.0]), r"at least 2 samples"),
    (lambda: travel_rate([0.0, 0.0], [1.0, 2.0]), r"t must strictly "
                                                  r"increase"),
    (lambda: time_at_limits([0.0, 1.0, 3.0], [0, 1, 2], 0, 2),
     r"needs a uniform time grid"),
    (lambda: energy(T3, [1.0, 2.0, np.inf]), r"p must be finite"),
])
def test_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_all():
    assert set(loads.__all__) >= {"damage_equivalent_load", "travel_rate",
                                  "cost_metrics"}
