"""The live tuner, driven headless through its widgets' callbacks."""

from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("ipywidgets")

from windctl.studies import scenarios  # noqa: E402
from windctl.report.interactive import LiveTuner, live_tuner  # noqa: E402

SHORT = dict(duration=20.0)


def _by_hand(scenario, controller, **gains):
    """run_scenario with the gains replaced by hand: loop -> {field: v};
    realisable actuators, as every study's (the tuner is a sweep)."""
    o = scenarios.ScenarioOptions(actuators="realisable", **SHORT)
    ctrl = dict(scenarios.controller_params(scenario, controller, o))
    for loop, changes in gains.items():
        ctrl[loop] = replace(ctrl[loop], **changes)
    return scenarios.run_scenario(scenario, controller, o, controllers=ctrl,
                                  engine="fast")


@pytest.fixture
def ip_tuner():
    return LiveTuner("high-wind", "ip", **SHORT)


def test_sliders_start_at_the_preset(ip_tuner):
    t = ip_tuner
    assert list(t.sliders) == ["pitch.K_P", "pitch.alpha", "pitch.window",
                               "torque.K_P", "torque.alpha",
                               "torque.window"]
    assert t.params() == {"pitch.K_P": 4.0, "pitch.alpha": -1.0,
                          "pitch.window": 20.0, "torque.K_P": 3.0,
                          "torque.alpha": 1000.0, "torque.window": 20.0}
    assert t.sliders["pitch.alpha"].value == 1.0        # |α|, sign kept
    assert all(not s.continuous_update for s in t.sliders.values())
    preset = scenarios.run_scenario("high-wind", "ip", engine="fast",
                                    **SHORT)
    assert t.metrics == preset.metrics
    assert t.image.value[:8] == b"\x89PNG\r\n\x1a\n"


def test_moving_sliders_reruns_with_those_gains(ip_tuner):
    t = ip_tuner
    before_png, before_table = t.image.value, t.table.value
    t.sliders["pitch.K_P"].value = 2.0
    t.sliders["torque.alpha"].value = 500.0
    t.sliders["pitch.window"].value = 10.0
    expected = _by_hand("high-wind", "ip",
                        pitch=dict(K_P=2.0, window=10.0),
                        torque=dict(alpha=500.0))
    assert t.metrics == expected.metrics
    assert t.error is None
    # the figure shows the tuned run over the preset, and it changed
    omega_lines = {ln.get_label(): ln for ln in t.figure.axes[1].lines}
    np.testing.assert_array_equal(omega_lines["ω (tuned)"].get_ydata(),
                                  expected.signal("omega"))
    assert "ω (preset)" in omega_lines
    assert t.image.value != before_png
    # the table shows the new value beside the preset's
    assert t.table.value != before_table
    assert f"<td>{expected.metrics['omega_mae']:.4g}</td>" in t.table.value
    assert f"<td>{t.preset_result.metrics['omega_mae']:.4g}</td>" in \
        t.table.value


def test_the_sign_of_alpha_is_kept(ip_tuner):
    t = ip_tuner
    t.sliders["pitch.alpha"].value = 2.0
    assert t.params()["pitch.alpha"] == -2.0
    assert t.result.controllers["pitch"].alpha == -2.0


def test_reset_brings_back_the_preset(ip_tuner):
    t = ip_tuner
    t.sliders["torque.K_P"].value = 1.0
    assert t.metrics != t.preset_result.metrics
    t.reset_button.click()
    assert t.params()["torque.K_P"] == 3.0
    assert t.metrics == t.preset_result.metrics


def test_pi_tuner():
    t = live_tuner("low-wind", "pi", **SHORT)
    assert list(t.sliders) == ["torque.Kp", "torque.Ki"]
    t.sliders["torque.Kp"].value = 2e5
    t.sliders["torque.Ki"].value = 5e3
    expected = _by_hand("low-wind", "pi", torque=dict(Kp=2e5, Ki=5e3))
    assert t.metrics == expected.metrics
    assert t.metrics["pt_mean_kw"] != t.preset_result.metrics["pt_mean_kw"]


def test_a_failed_run_is_shown_and_the_last_result_kept(ip_tuner):
    t = ip_tuner
    last = t.result
    # a turbine too light for the loop: the next run leaves the domain
    t.options = replace(t.options, turbine=replace(t.options.turbine,
                                                   inertia=1e3))
    t.sliders["pitch.K_P"].value = 3.5
    assert t.error.startswith("ModelDomainError: ")
    assert "run failed" in t.status.value
    assert t.result is last


@pytest.mark.parametrize("kwargs, match", [
    (dict(scenario="gusty"), "unknown scenario"),
    (dict(engine="slow"), "unknown engine"),
])
def test_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LiveTuner(**kwargs, **SHORT)
