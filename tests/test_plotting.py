"""Figures: lines, labels, units, legends that hide no data; saving."""

import dataclasses

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt          # noqa: E402
import control as ct                     # noqa: E402

from windctl.report.plots import (FIGURE_FORMATS, PANELS, plot_bode,  # noqa: E402
                              plot_error_distribution, plot_nyquist,
                              plot_result, plot_step, save_figure,
                              moving_mean, chatter, MOVING_MEAN_WINDOW)
from windctl.studies.scenarios import run_scenario     # noqa: E402
from windctl.design.tuning import tune_loop           # noqa: E402

SHORT = dict(duration=20.0, dt=0.1)


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def low():
    return {c: run_scenario("low-wind", c, **SHORT) for c in ("ip", "pi")}


@pytest.fixture(scope="module")
def fault():
    return {c: run_scenario("fault-bias", c, fault_time=10.0, **SHORT)
            for c in ("ip", "pi", "pi-zn")}


@pytest.fixture(scope="module")
def tuned():
    return tune_loop("torque-speed", 8.0)


def loop_response(tuned, w):
    """L(e^(jωT)) of the tuned loop (sampled analysis: discrete loop)."""
    return tuned.loop_tf(np.exp(1j * w * tuned.loop_tf.dt))


def labels(ax):
    return [ln.get_label() for ln in ax.get_lines()
            if not ln.get_label().startswith("_")]


def overlaps(a, b):
    """Do two display-space boxes overlap (more than a pixel)?"""
    return (min(a.x1, b.x1) - max(a.x0, b.x0) > 1
            and min(a.y1, b.y1) - max(a.y0, b.y0) > 1)


# --- plot_result ------------------------------------------------------

def test_plot_result_one_run_lines_and_units(low):
    ip = low["ip"]
    fig = plot_result(ip)
    axes = fig.axes
    assert len(axes) == len(PANELS) == 5
    assert labels(axes[0]) == ["V"]
    assert labels(axes[1]) == ["ω* (reference)", "ω (ip)"]
    assert labels(axes[2]) == ["P_t (ip)"]             # low wind: P_t
    # the held pitch: on a 3° scale, with a caption saying so
    assert labels(axes[3]) == ["β (ip, held)"]
    assert axes[3].get_ylim() == (-0.5, 2.5)
    assert axes[3].get_title(loc="left") == ("β held at 0° (not controlled"
                                             " in this run)")
    chatters, at, _ = chatter(ip.signal("Tg_cmd") / 1e3, 0.0, 162.0)
    assert chatters         # low wind: T_g jumps between its limits
    assert labels(axes[4]) == [
        "T_g (ip, command = applied), 5 s moving mean", "T_g command limit"]
    assert axes[4].get_title(loc="left").startswith(
        f"T_g chatters: at a limit {100 * at:.0f} % of the time")
    units = ["(m/s)", "(rad/s)", "(kW)", "(deg)", "(kN·m)"]
    for ax, unit in zip(axes, units):
        assert ax.get_ylabel().endswith(unit)
    assert axes[-1].get_xlabel() == "time t (s)"
    raw, mean = axes[4].get_lines()[:2]
    np.testing.assert_allclose(raw.get_ydata(), ip.signal("Tg") / 1e3)
    # the moving mean, by hand in the interior: 5 s = 51 samples at 0.1 s
    y, k = ip.signal("Tg") / 1e3, 25
    by_hand = np.convolve(y, np.ones(2 * k + 1) / (2 * k + 1), "valid")
    np.testing.assert_allclose(mean.get_ydata()[k:-k], by_hand)
    np.testing.assert_allclose(axes[2].get_lines()[0].get_ydata(),
                               ip.signal("Pt") / 1e3)
    assert fig._suptitle.get_text() == "low-wind: ip"


def test_plot_result_overlay_ip_vs_pi_and_fault_line(fault):
    ip, pi, zn = fault["ip"], fault["pi"], fault["pi-zn"]
    fig = plot_result(ip, compare=[pi, zn], label="iP")
    axes = fig.axes
    assert labels(axes[0]) == ["V", "fault at 10 s"]
    assert labels(axes[1]) == ["ω* (reference)", "ω (iP)", "ω (pi)",
                               "ω (pi-zn)"]
    assert labels(axes[2]) == ["P_e (iP)", "P_rated", "P_e (pi)",
                               "P_e (pi-zn)"]
    styles = [ln.get_linestyle() for ln in axes[3].get_lines()
              if not ln.get_label().startswith("_")][:3]
    assert styles == ["-", "--", ":"]
    # the fault time is marked on every panel, at 10 s
    for ax in axes:
        x = [ln.get_xdata()[0] for ln in ax.get_lines()
             if ln.get_linestyle() == "--" and ln.get_color() == "0.3"]
        assert x == [10.0]
    assert fig._suptitle.get_text() == "fault-bias: iP vs pi, pi-zn"


def test_fault_figure_shows_command_applied_and_window():
    ip = run_scenario("fault-bias", "ip", fault_time=10.0,
                      metric_window=(2.0, 20.0), **SHORT)
    fig = plot_result(ip)
    tg = fig.axes[4]
    lines = {ln.get_label(): ln for ln in tg.get_lines()}
    np.testing.assert_allclose(lines["T_g command (ip)"].get_ydata(),
                               ip.signal("Tg_cmd") / 1e3)
    np.testing.assert_allclose(lines["T_g applied (ip)"].get_ydata(),
                               ip.signal("Tg") / 1e3)
    # applied = command − 50 kN·m from the fault on
    t = ip.signal("time")
    gap = ip.signal("Tg_cmd") - ip.signal("Tg")
    np.testing.assert_allclose(gap[t >= 10.0], 50e3)
    assert tg.get_title(loc="left").startswith(
        "fault at 10 s: T_applied = T_cmd − 50 kN·m")
    # the metric window: time outside it shaded on every panel
    lo, hi = ip.options.window
    for ax in fig.axes:
        spans = [p for p in ax.patches if p.get_alpha() == 0.12]
        x = sorted(tuple(np.round(p.get_x(), 9) for p in spans))
        assert x == [(0.0,)]
        assert spans[0].get_width() == pytest.approx(lo)
    assert ("outside the metric window [2, 20] s"
            in fig.axes[0].get_legend_handles_labels()[1])


def test_moving_mean_and_chatter_by_hand():
    t = np.arange(0.0, 10.0, 1.0)
    y = np.where(np.arange(10) % 2 == 0, 0.0, 10.0)
    mm = moving_mean(t, y, window=3.0)
    np.testing.assert_allclose(mm[1:-1], [(y[i - 1] + y[i] + y[i + 1]) / 3
                                          for i in range(1, 9)])
    # at the ends: the mean of the samples there are
    np.testing.assert_allclose([mm[0], mm[-1]], [(y[0] + y[1]) / 2,
                                                 (y[-2] + y[-1]) / 2])
    assert chatter(y, 0.0, 10.0) == (True, 1.0, 10.0)
    smooth = np.linspace(0.0, 1.0, 1000)     # Δu = 1e-3 per sample
    assert chatter(smooth, 0.0, 10.0)[0] is False
    assert MOVING_MEAN_WINDOW == 5.0


def test_plot_result_legends_hide_no_data(fault):
    fig = plot_result(fault["ip"], compare=fault["pi"])
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    boxes = [ax.get_window_extent(r) for ax in fig.axes]
    legends = [ax.get_legend().get_window_extent(r) for ax in fig.axes]
    fig_box = fig.bbox
    for leg in legends:
        assert all(not overlaps(leg, ax) for ax in boxes)
        # inside the figure: not clipped
        assert fig_box.x0 <= leg.x0 and leg.x1 <= fig_box.x1
    for i, a in enumerate(legends):
        assert all(not overlaps(a, b) for b in legends[i + 1:])


def test_plot_result_single_compare_still_works(low):
    fig = plot_result(low["ip"], compare=low["pi"])
    assert labels(fig.axes[1]) == ["ω* (reference)", "ω (ip)", "ω (pi)"]


@pytest.mark.parametrize("time_range, fault_line", [((5.0, 15.0), True),
                                                   ((12.0, 20.0), False)])
def test_plot_result_time_range(fault, time_range, fault_line):
    ip = fault["ip"]
    fig = plot_result(ip, compare=fault["pi"], time_range=time_range)
    omega = fig.axes[1].get_lines()[1]
    t = omega.get_xdata()
    assert (t[0], t[-1]) == pytest.approx(time_range)
    keep = (ip.signal("time") >= time_range[0]) & (
        ip.signal("time") <= time_range[1])
    np.testing.assert_allclose(omega.get_ydata(), ip.signal("omega")[keep])
    # the y axis scales to the part drawn (matplotlib's 5 % margins)
    lo, hi = fig.axes[1].get_ylim()
    drawn = np.concatenate([ln.get_ydata() for ln in fig.axes[1].get_lines()
                            if ln.get_label().startswith("ω")])
    assert lo <= drawn.min() and drawn.max() <= hi
    np.testing.assert_allclose(hi - lo, 1.1 * np.ptp(drawn), rtol=1e-6)
    full = plot_result(ip, compare=fault["pi"]).axes[1].get_ylim()
    assert hi - lo < full[1] - full[0]
    assert ("fault at 10 s" in labels(fig.axes[0])) == fault_line


@pytest.mark.parametrize("kwargs, match", [
    (dict(compare_label=["a", "b"]), "compare_label has 2 labels for 1"),
    (dict(time_range=(10.0, 5.0)), "t_start < t_end"),
    (dict(time_range=(50.0, 60.0)), "no samples of the ip run"),
])
def test_plot_result_bad_input(low, kwargs, match):
    with pytest.raises(ValueError, match=match):
        plot_result(low["ip"], compare=low["pi"], **kwargs)


def test_plot_result_refuses_what_is_not_a_run(low):
    with pytest.raises(TypeError, match=r"result must be a ScenarioResult, "
                                        r"got 'x' \(str\)"):
        plot_result("x")
    with pytest.raises(TypeError, match="compare must be a ScenarioResult"):
        plot_result(low["ip"], compare=["y"])


# --- plot_error_distribution ---------------------------------------

def test_error_histograms_of_speed(low):
    fig = plot_error_distribution([low["ip"], low["pi"]])
    ax = fig.axes[0]
    assert ax.get_xlabel() == "error ω − ω* (rad/s)"
    assert ax.get_ylabel() == "probability density (1/(rad/s))"
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert len(ax.patches) == 2           # one step histogram per run
    for text, res in zip(texts, (low["ip"], low["pi"])):
        m = res.metrics
        assert text == (f"{res.controller}: MAE {m['omega_mae']:.3g}, "
                        f"std {m['omega_std']:.3g} rad/s")
    assert texts[-1] == "zero error"


@pytest.mark.parametrize("signal", ["omega", "Pe"])
def test_error_histogram_legend_hides_no_data(fault, signal):
    fig = plot_error_distribution(list(fault.values()), signal)
    ax = fig.axes[0]
    fig.canvas.draw()
    box = ax.get_legend().get_window_extent(fig.canvas.get_renderer())
    for artist in [*ax.patches, *ax.get_lines()]:
        xy = artist.get_transform().transform(artist.get_path().vertices)
        inside = ((xy[:, 0] > box.x0) & (xy[:, 0] < box.x1)
                  & (xy[:, 1] > box.y0) & (xy[:, 1] < box.y1))
        assert not inside.any(), artist


def test_error_histogram_is_a_density_and_window(fault):
    ip = fault["ip"]
    fig = plot_error_distribution({"iP": ip}, "Pe", window=(10.0, 20.0),
                                  bins=40)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "error P_e − P_rated (kW)"
    assert ax.get_ylabel() == "probability density (1/kW)"
    assert "t in [10, 20] s" in ax.get_title()
    after = ip.metrics["after"]
    assert ax.get_legend().get_texts()[0].get_text() == (
        f"iP: MAE {after['pe_mae_kw']:.3g}, std {after['pe_std_kw']:.3g} kW")
    # the step outline of a density encloses unit area
    x, y = ax.patches[0].get_xy().T
    area = np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x))
    np.testing.assert_allclose(area, 1.0, rtol=1e-9)


def test_error_box_plots(fault):
    runs = [fault["ip"], fault["pi"], fault["pi-zn"]]
    fig = plot_error_distribution(runs, "omega", kind="box")
    ax = fig.axes[0]
    assert ax.get_ylabel() == "error ω − ω* (rad/s)"
    assert [t.get_text() for t in ax.get_xticklabels()] == ["ip", "pi",
                                                             "pi-zn"]
    medians = [ln for ln in ax.get_lines() if ln.get_color() == "C1"]
    assert len(medians) == 3
    for ln, res in zip(medians, runs):
        e = res.signal("omega") - res.omega_ref
        np.testing.assert_allclose(ln.get_ydata()[0], np.median(e))
    assert "median" in [t.get_text() for t in ax.get_legend().get_texts()]


@pytest.mark.parametrize("kwargs, match", [
    (dict(signal="Pe"), "no reference in the low-wind scenario"),
    (dict(signal="Tg"), "unknown signal 'Tg'"),
    (dict(kind="violin"), "unknown kind 'violin'"),
    (dict(window=(30.0, 40.0)), "no samples of the run in the window"),
    (dict(labels=["a", "b"]), "2 labels for 1 results"),
])
def test_error_distribution_bad_input(low, kwargs, match):
    with pytest.raises(ValueError, match=match):
        plot_error_distribution(low["ip"], **kwargs)


# --- Bode, Nyquist, step ------------------------------------------

def test_bode_of_a_tuned_loop(tuned):
    fig = plot_bode(tuned)
    mag, phase = fig.axes
    names = ["L: torque-speed PI, 8 m/s", "T: torque-speed PI, 8 m/s"]
    assert labels(mag) == names and labels(phase) == names
    assert mag.get_ylabel() == "magnitude |G(jω)| (–)"
    assert phase.get_ylabel() == "phase (deg)"
    assert phase.get_xlabel() == "frequency ω (rad/s)"
    assert f"Gm = {tuned.gain_margin:.2f}" in mag.get_title()   # of L only
    assert mag.get_title().count("Gm") == 1
    line = mag.get_lines()[0]
    w, m = line.get_xdata(), line.get_ydata()
    np.testing.assert_allclose(m, np.abs(loop_response(tuned, w)),
                               rtol=1e-9)
    # both curves share one frequency range
    t_line = next(ln for ln in mag.get_lines() if ln.get_label() == names[1])
    assert t_line.get_xdata()[0] == w[0] and t_line.get_xdata()[-1] == w[-1]


def test_bode_of_several_loops_and_a_plant(tuned):
    other = tune_loop("pitch-speed", 16.0)
    fig = plot_bode([tuned, other], closed_loop=False, labels=["a", "b"])
    assert labels(fig.axes[0]) == ["L: a", "L: b"]
    styles = [ln.get_linestyle() for ln in fig.axes[0].get_lines()
              if ln.get_label().startswith("L:")]
    assert styles == ["-", "--"]
    fig = plot_bode(tuned.plant, magnitude_unit="rad/s per N·m")
    assert fig.axes[0].get_ylabel().endswith("(rad/s per N·m)")
    assert "Gm" not in fig.axes[0].get_title()     # no margins of a plant


def test_nyquist_passes_at_one_over_ms_from_minus_one(tuned):
    fig = plot_nyquist(tuned)
    assert len(fig.axes) == 2
    full, zoom = fig.axes
    for ax in fig.axes:
        assert ax.get_xlabel() == "real part Re L(jω) (–)"
        assert ax.get_ylabel() == "imaginary part Im L(jω) (–)"
    assert labels(zoom) == ["L: torque-speed PI, 8 m/s"]
    assert zoom.get_xlim() == (-2.5, 2.5)
    curve = zoom.get_lines()[0]
    z = curve.get_xdata() + 1j * curve.get_ydata()
    w = np.logspace(-1, np.log10(np.pi / tuned.loop_tf.dt), 20001)
    ms = np.max(np.abs(1.0 / (1.0 + loop_response(tuned, w))))
    np.testing.assert_allclose(np.min(np.abs(z + 1.0)), 1.0 / ms, rtol=0.02)
    assert len(plot_nyquist(tuned, zoom=None).axes) == 1


def test_step_of_the_closed_loop(tuned):
    fig = plot_step(tuned)
    ax = fig.axes[0]
    assert ax.get_ylabel() == "response to a unit step y/r (–)"
    assert ax.get_xlabel() == "time t (s)"
    (name,) = [lab for lab in labels(ax) if lab != "reference r"]
    assert name == (f"torque-speed PI, 8 m/s: overshoot "
                    f"{tuned.overshoot:.0f} %, settling "
                    f"{tuned.settling_time:.3g} s")
    y = ax.get_lines()[0].get_ydata()
    np.testing.assert_allclose(y[-1], 1.0, atol=1e-3)     # integral action
    np.testing.assert_allclose(100 * (y.max() - 1), tuned.overshoot,
                               atol=1.0)


def test_step_of_a_given_system_and_unstable_loop(tuned):
    fig = plot_step(ct.tf([2.0], [1.0, 1.0], name="G"), unit="rad/s per N·m",
                    t_final=10.0)
    ax = fig.axes[0]
    assert labels(ax) == ["G"]
    assert ax.get_ylabel() == "response to a unit step y/u (rad/s per N·m)"
    np.testing.assert_allclose(ax.get_lines()[0].get_ydata()[-1],
                               2 * (1 - np.exp(-10.0)), rtol=1e-6)
    with pytest.raises(ValueError, match="unstable"):
        plot_step(dataclasses.replace(tuned, stable=False))


def test_linear_plots_reject_other_objects():
    with pytest.raises(TypeError, match="TuningResult or control.LTI"):
        plot_bode("torque-speed")
    with pytest.raises(ValueError, match="only SISO"):
        plot_nyquist(ct.rss(2, 2, 2))


# --- saving ---------------------------------------------------------

@pytest.mark.parametrize("name, magic", [("fig.png", b"\x89PNG"),
                                         ("fig.pdf", b"%PDF"),
                                         ("sub/FIG.PNG", b"\x89PNG")])
def test_save_figure_by_extension(tmp_path, name, magic):
    path = tmp_path / name
    fig, ax = plt.subplots()
    ax.plot([0.0, 1.0], [1.0, 0.0])
    out = save_figure(fig, path)
    plt.close(fig)
    assert out == str(path)
    assert path.read_bytes()[:len(magic)] == magic


def test_save_control_plot_and_bad_extension(tuned, tmp_path):
    cplt = ct.bode_plot(tuned.loop_tf)
    path = save_figure(cplt, tmp_path / "bode.pdf")
    assert open(path, "rb").read(4) == b"%PDF"
    with pytest.raises(ValueError, match=r"must be \.png or \.pdf"):
        save_figure(cplt, tmp_path / "bode.svg")
    with pytest.raises(TypeError, match="matplotlib Figure"):
        save_figure("not a figure", tmp_path / "x.png")
    assert set(FIGURE_FORMATS) == {".png", ".pdf"}
