"""Tests of windctl.wind: wind speed signals on a time grid."""

import csv
import math

import numpy as np
import pytest

import control as ct

from windctl import wind
from windctl.wind import (
    PAPER_FREQUENCIES, TABLE_III, LOW_WIND_SCHEDULE, HIGH_WIND_SCHEDULE,
    table_iii_amplitudes, harmonic_wind, scheduled_wind, paper_low_wind,
    paper_high_wind, constant_wind, step_wind, ramp_wind, series_wind,
    read_wind_csv, csv_wind)

OMEGA = (0.1047, 0.2674, 1.309, 3.696)


def by_hand(v_mean, amps, t):
    """The paper's equation, term by term with math.sin."""
    return v_mean * (1.0 + sum(a * math.sin(w * t)
                               for a, w in zip(amps, OMEGA)))


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows(rows)
    return path


# --- constants ---------------------------------------------------------------

def test_paper_constants():
    assert PAPER_FREQUENCIES == OMEGA
    assert TABLE_III[7.0] == (0.029, 0.286, 0.143, 0.029)
    assert TABLE_III[20.0] == (0.01, 0.1, 0.05, 0.01)
    assert sorted(TABLE_III) == [7.0, 8.0, 9.0, 16.0, 20.0]
    assert LOW_WIND_SCHEDULE == ((0.0, 7.0), (200.0, 8.0), (400.0, 9.0))
    assert HIGH_WIND_SCHEDULE == ((0.0, 16.0), (300.0, 20.0))
    assert set(wind.__all__) >= {"harmonic_wind", "csv_wind", "TABLE_III"}


@pytest.mark.parametrize("v_mean, amps", [
    (7.0, (0.029, 0.286, 0.143, 0.029)),
    (8.0, (0.025, 0.25, 0.125, 0.025)),
    (9, (0.022, 0.222, 0.111, 0.022)),
    (16.0 + 1e-12, (0.0125, 0.125, 0.0625, 0.0125)),
    (20.0, (0.01, 0.1, 0.05, 0.01)),
])
def test_table_iii_amplitudes(v_mean, amps):
    assert table_iii_amplitudes(v_mean) == amps


@pytest.mark.parametrize("v_mean", [10.0, 7.001, 0.0, -7.0])
def test_table_iii_unknown_speed(v_mean):
    with pytest.raises(ValueError, match=r"tabulated mean speeds: 7, 8, 9, "
                                         r"16, 20 m/s"):
        table_iii_amplitudes(v_mean)


# --- harmonic wind -----------------------------------------------------------

@pytest.mark.parametrize("v_mean", sorted(TABLE_III))
def test_harmonic_wind_at_zero_is_mean(v_mean):
    V = harmonic_wind([0.0, 1.0], v_mean)
    assert V[0] == v_mean


@pytest.mark.parametrize("v_mean", sorted(TABLE_III))
@pytest.mark.parametrize("t", [1.5, 37.25, 599.9])
def test_harmonic_wind_by_hand(v_mean, t):
    V = harmonic_wind([0.0, t], v_mean)
    np.testing.assert_allclose(V[1], by_hand(v_mean, TABLE_III[v_mean], t),
                               rtol=1e-13)


def test_harmonic_wind_hand_number():
    # at t = 1 s: 7 [1 + 0.029 sin(0.1047) + 0.286 sin(0.2674)
    #                   + 0.143 sin(1.309) + 0.029 sin(3.696)]
    #  = 7 [1 + 0.0030308 + 0.0755683 + 0.1381275 - 0.0152667] = 8.4102185
    np.testing.assert_allclose(harmonic_wind([0.0, 1.0], 7.0)[1],
                               8.4102185, atol=1e-6)


def test_harmonic_wind_bounds_at_7():
    t = np.linspace(0.0, 600.0, 60001)
    V = harmonic_wind(t, 7.0)
    total = sum(TABLE_III[7.0])          # 0.487
    assert np.all(V <= 7.0 * (1 + total))
    assert np.all(V >= 7.0 * (1 - total))
    # the sum is not a peak-to-peak envelope that is nearly reached
    assert V.max() > 7.0 * (1 + 0.7 * total)
    assert V.min() < 7.0 * (1 - 0.7 * total)


def test_harmonic_wind_custom_harmonics():
    t = np.array([0.0, 0.5, 2.0])
    V = harmonic_wind(t, 10.0, amplitudes=[0.1, 0.2], frequencies=[1.0, 3.0])
    expected = [10 * (1 + 0.1 * math.sin(x) + 0.2 * math.sin(3 * x))
                for x in t]
    np.testing.assert_allclose(V, expected, rtol=1e-14)
    # no harmonic at all: a constant wind, for any mean speed
    np.testing.assert_array_equal(harmonic_wind(t, 12.3, [], []), 12.3)


# --- scheduled and paper winds -----------------------------------------------

@pytest.mark.parametrize("func, schedule, switch", [
    (paper_low_wind, LOW_WIND_SCHEDULE, 200.0),
    (paper_low_wind, LOW_WIND_SCHEDULE, 400.0),
    (paper_high_wind, HIGH_WIND_SCHEDULE, 300.0),
])
def test_paper_wind_switches(func, schedule, switch):
    before, after = [v for s, v in schedule if s < switch][-1], \
        dict(schedule)[switch]
    eps = 1e-3
    t = np.array([0.0, switch - eps, switch, switch + 1.0])
    V = func(t)
    assert V[0] == schedule[0][1]
    # just before the switch: the old mean and its amplitudes
    np.testing.assert_allclose(
        V[1], by_hand(before, TABLE_III[before], switch - eps), rtol=1e-12)
    # at exactly the switch: the new mean already applies, global time
    np.testing.assert_allclose(
        V[2], by_hand(after, TABLE_III[after], switch), rtol=1e-12)
    np.testing.assert_allclose(
        V[3], by_hand(after, TABLE_III[after], switch + 1.0), rtol=1e-12)
    assert abs(V[2] - V[1]) > 0.1          # V jumps at the switch


def test_scheduled_wind_equals_harmonic_pieces():
    t = np.linspace(0.0, 600.0, 6001)
    V = paper_low_wind(t)
    for lo, hi, v_mean in [(0, 200, 7.0), (200, 400, 8.0), (400, 601, 9.0)]:
        seg = (t >= lo) & (t < hi)
        np.testing.assert_allclose(V[seg], harmonic_wind(t, v_mean)[seg],
                                   rtol=1e-14)


def test_paper_wind_late_start_grid():
    t = np.array([250.0, 450.0])
    np.testing.assert_allclose(paper_low_wind(t),
                               [by_hand(8.0, TABLE_III[8.0], 250.0),
                                by_hand(9.0, TABLE_III[9.0], 450.0)])


def test_scheduled_wind_amplitude_dict():
    flat = {7.0: (0.0, 0.0, 0.0, 0.0), 8.0 + 1e-12: (0.1, 0.0, 0.0, 0.0)}
    t = np.array([0.0, 100.0, 200.0, 250.0])
    V = scheduled_wind(t, ((0.0, 7.0), (200.0, 8.0)), amplitudes=flat)
    np.testing.assert_allclose(
        V, [7.0, 7.0, 8 * (1 + 0.1 * math.sin(0.1047 * 200)),
            8 * (1 + 0.1 * math.sin(0.1047 * 250))], rtol=1e-14)


def test_scheduled_wind_schedule_before_grid():
    # a schedule may start before t[0]
    t = np.array([5.0, 6.0])
    np.testing.assert_allclose(scheduled_wind(t, ((-10.0, 9.0),)),
                               harmonic_wind(t, 9.0))


# --- simple signals ----------------------------------------------------------

def test_constant_wind():
    np.testing.assert_array_equal(constant_wind([0.0, 1.0, 5.0], 11.0),
                                  [11.0, 11.0, 11.0])


def test_step_wind():
    V = step_wind([0.0, 9.99, 10.0, 20.0], 8.0, 12.0, 10.0)
    np.testing.assert_array_equal(V, [8.0, 8.0, 12.0, 12.0])


def test_ramp_wind():
    t = [0.0, 10.0, 12.5, 15.0, 20.0, 30.0]
    V = ramp_wind(t, 8.0, 12.0, 10.0, 20.0)
    np.testing.assert_allclose(V, [8.0, 8.0, 9.0, 10.0, 12.0, 12.0])
    # a falling ramp
    np.testing.assert_allclose(ramp_wind([0.0, 1.5, 3.0], 10.0, 7.0, 0.0,
                                         3.0), [10.0, 8.5, 7.0])


def test_series_wind():
    t = np.array([0.0, 0.5, 1.0, 2.5, 4.0])
    V = series_wind(t, [0.0, 1.0, 4.0], [8.0, 10.0, 7.0])
    np.testing.assert_allclose(V, [8.0, 9.0, 10.0, 8.5, 7.0])


def test_wind_drives_input_output_response():
    t = np.linspace(0.0, 10.0, 101)
    lag = ct.nlsys(lambda t, x, u, params: u - x, None,
                   inputs="V", states=1, outputs=1)
    resp = ct.input_output_response(lag, t, step_wind(t, 8.0, 10.0, 5.0),
                                    X0=8.0)
    assert resp.outputs.shape == t.shape
    assert 8.0 < resp.outputs[-1] < 10.0


# --- CSV ---------------------------------------------------------------------

def test_csv_round_trip(tmp_path):
    times = np.linspace(0.0, 600.0, 61)
    speeds = harmonic_wind(times, 8.0)
    path = write_csv(tmp_path / "wind.csv",
                     [["time", "v"]] + [[repr(float(a)), repr(float(b))]
                                        for a, b in zip(times, speeds)])
    got_t, got_v = read_wind_csv(path)
    np.testing.assert_array_equal(got_t, times)
    np.testing.assert_array_equal(got_v, speeds)
    t = np.linspace(0.0, 600.0, 6001)
    np.testing.assert_array_equal(csv_wind(t, path),
                                  series_wind(t, times, speeds))


def test_csv_named_columns_blank_lines(tmp_path):
    path = tmp_path / "w.csv"
    path.write_text("speed, extra ,seconds\n9.0,x,0\n\n10.0,y, 2\n")
    times, speeds = read_wind_csv(path, time_column="seconds",
                                  speed_column="speed")
    np.testing.assert_array_equal(times, [0.0, 2.0])
    np.testing.assert_array_equal(speeds, [9.0, 10.0])
    np.testing.assert_allclose(
        csv_wind([0.0, 1.0], path, "seconds", "speed"), [9.0, 9.5])


@pytest.mark.parametrize("text, match", [
    ("time,speed\n0,8\n1,9\n",
     r"w\.csv: no column 'v' in the header; columns found: 'time', 'speed'"),
    ("time,v\n0,8\n1,\n",
     r"w\.csv, line 3 \(data row 2\): empty or missing field in column 'v'"),
    ("time,v\n0,8\n1\n",
     r"line 3 \(data row 2\): empty or missing field in column 'v'"),
    ("time,v\n0,8\n1,fast\n",
     r"line 3 \(data row 2\): column 'v': 'fast' is not a finite number"),
    ("time,v\n0,8\nnan,9\n",
     r"line 3 \(data row 2\): column 'time': 'nan' is not a finite number"),
    ("time,v\n0,8\n",
     r"w\.csv: at least 2 data rows are needed, got 1"),
    ("time,v\n0,8\n2,9\n2,10\n",
     r"line 4 \(data row 3\): column 'time' must strictly increase"),
    ("", r"w\.csv: a header row naming the columns is required"),
])
def test_csv_bad_file(tmp_path, text, match):
    path = tmp_path / "w.csv"
    path.write_text(text)
    with pytest.raises(ValueError, match=match):
        read_wind_csv(path)
    with pytest.raises(ValueError, match=match):
        csv_wind([0.0, 1.0], path)


# --- bad inputs --------------------------------------------------------------

T = np.array([0.0, 1.0, 2.0])


@pytest.mark.parametrize("call, match", [
    (lambda: harmonic_wind([0.0, 2.0, 1.0], 7.0), r"t must strictly increase"),
    (lambda: harmonic_wind([0.0, 1.0, 1.0], 7.0), r"t must strictly increase"),
    (lambda: harmonic_wind([0.0, np.nan, 2.0], 7.0), r"t must be finite"),
    (lambda: harmonic_wind([0.0], 7.0), r"at least two points"),
    (lambda: harmonic_wind(np.zeros((2, 2)), 7.0), r"1-D time grid"),
    (lambda: constant_wind([0.0, np.inf], 7.0), r"t must be finite"),
    (lambda: harmonic_wind(T, 0.0), r"v_mean must be positive"),
    (lambda: harmonic_wind(T, -7.0), r"v_mean must be positive"),
    (lambda: harmonic_wind(T, np.nan), r"v_mean must be finite"),
    (lambda: harmonic_wind(T, 7.5), r"tabulated mean speeds"),
    (lambda: harmonic_wind(T, 7.0, amplitudes=(0.1, 0.2, 0.3)),
     r"same length, got 3 amplitudes and 4 frequencies"),
    (lambda: harmonic_wind(T, 7.0, (0.1,), frequencies=(1.0, 2.0)),
     r"same length, got 1 amplitudes and 2 frequencies"),
    (lambda: harmonic_wind(T, 7.0, (0.1, np.nan, 0, 0)),
     r"amplitudes must be finite"),
    (lambda: harmonic_wind(T, 7.0, frequencies=(1, 2, np.inf, 4)),
     r"frequencies must be finite"),
    (lambda: scheduled_wind(T + 1.0, ((2.0, 7.0), (3.0, 8.0))),
     r"schedule starts at 2 s, after the first time of the grid t\[0\] = 1 s"),
    (lambda: scheduled_wind(T, ((0.0, 7.0), (0.0, 8.0))),
     r"schedule start times must strictly increase"),
    (lambda: scheduled_wind(T, ((0.0, 7.0), (1.0, -8.0))),
     r"schedule\[1\] v_mean must be positive"),
    (lambda: scheduled_wind(T, ((0.0, 7.5),)), r"tabulated mean speeds"),
    (lambda: scheduled_wind(T, (0.0, 7.0)),
     r"sequence of \(t_start, v_mean\) pairs"),
    (lambda: scheduled_wind(T, ((0.0, 7.0), (1.0, 8.0)),
                            amplitudes={7.0: (0, 0, 0, 0)}),
     r"no amplitudes in the dict for v_mean = 8 m/s"),
    (lambda: scheduled_wind(T, ((0.0, 7.0),), amplitudes=(0, 0, 0, 0)),
     r"amplitudes must be None or a dict"),
    (lambda: paper_low_wind([-1.0, 0.0, 1.0]), r"t\[0\] = -1 s"),
    (lambda: paper_high_wind([-0.5, 1.0]), r"t\[0\] = -0.5 s"),
    (lambda: constant_wind(T, 0.0), r"v must be positive"),
    (lambda: step_wind(T, 8.0, -1.0, 1.0), r"v1 must be positive"),
    (lambda: step_wind(T, 8.0, 9.0, np.nan), r"t_step must be finite"),
    (lambda: ramp_wind(T, 8.0, 9.0, 2.0, 2.0), r"t_end must be > t_start"),
    (lambda: ramp_wind(T, 8.0, 9.0, 2.0, 1.0), r"t_end must be > t_start"),
    (lambda: series_wind(T, [0.5, 1.0, 2.0], [8, 9, 10]),
     r"does not cover the start of the grid: times\[0\] = 0\.5 s > "
     r"t\[0\] = 0 s"),
    (lambda: series_wind(T, [0.0, 1.0, 1.5], [8, 9, 10]),
     r"does not cover the end of the grid: times\[-1\] = 1\.5 s < "
     r"t\[-1\] = 2 s"),
    (lambda: series_wind(T, [0.0, 2.0], [8, 9, 10]),
     r"same length, got 2 times and 3 speeds"),
    (lambda: series_wind(T, [0.0, 2.0, 1.0], [8, 9, 10]),
     r"times must strictly increase"),
    (lambda: series_wind(T, [0.0, 1.0, 2.0], [8, np.nan, 10]),
     r"speeds must be finite"),
])
def test_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# --- wind speed must stay positive -------------------------------------------

def test_negative_harmonic_wind_names_time():
    # 1 + 1.5 sin(t) <= 0 first for sin(t) <= -2/3, t >= pi + asin(2/3)
    t = np.round(np.arange(0.0, 10.0, 0.1), 10)
    assert math.pi + math.asin(2 / 3) == pytest.approx(3.8713, abs=1e-4)
    with pytest.raises(ValueError, match=r"V = -?[0-9.e-]+ at t = 3\.9 s .*"
                                         r"must be > 0"):
        harmonic_wind(t, 8.0, amplitudes=(1.5,), frequencies=(1.0,))


def test_amplitudes_summing_above_one():
    # the four paper harmonics at amplitude 0.4 each; they sum to 1.6 > 1
    t = np.linspace(0.0, 600.0, 60001)
    with pytest.raises(ValueError, match=r"at t = [0-9.]+ s is outside the "
                                         r"model's domain"):
        harmonic_wind(t, 8.0, amplitudes=(0.4, 0.4, 0.4, 0.4))


def test_negative_scheduled_wind_names_time():
    amps = {7.0: (0.0, 0.0, 0.0, 0.0), 8.0: (0.0, 0.0, 0.0, 2.0)}
    t = np.array([0.0, 100.0, 199.9, 200.0, 200.5])
    # 8 [1 + 2 sin(3.696 t)] is <= 0 at t = 200 s (and > 0 at 200.5 s);
    # before the switch the 7 m/s segment is flat
    assert 1 + 2 * math.sin(3.696 * 200.0) <= 0
    assert 1 + 2 * math.sin(3.696 * 200.5) > 0
    with pytest.raises(ValueError, match=r"at t = 200 s"):
        scheduled_wind(t, ((0.0, 7.0), (200.0, 8.0)), amplitudes=amps)


def test_nonpositive_series_speed_names_time():
    with pytest.raises(ValueError, match=r"speeds = 0\.0 at t = 1 s"):
        series_wind(T, [0.0, 1.0, 2.0], [8.0, 0.0, 9.0])
