"""The interconnection that solves each sample's static loop once, against
python-control's own :class:`control.InterconnectedSystem`."""

import copy

import numpy as np
import pytest
import control as ct

from windctl.sim.interconnection import Interconnection, interconnect
from windctl.sim.loops import Loop
from windctl.model.steady import operating_point
from windctl.model.turbine import load_turbine
from windctl.studies.envelope import envelope_control
from windctl.studies.scenarios import paper_ip_params, paper_pi_params

DT = 0.05
T = np.arange(401) * DT                  # 20 s


def _plain(sys):
    """The same interconnection as python-control's own class."""
    plain = copy.copy(sys)
    plain.__class__ = ct.InterconnectedSystem
    return plain


def _wind(t, mean):
    return mean + 0.8 * np.sin(0.3 * t) + 0.3 * np.sin(1.7 * t)


PAPER = load_turbine("paper-600kw")
LOW = operating_point(7.0, PAPER, envelope=False)
W0, TG0 = PAPER.omega_rated, PAPER.power_rated / PAPER.omega_rated
HIGH_START = dict(v=14.0, omega=W0, omega_ref=W0, Tg_cmd=TG0, Tg=TG0,
                  beta=8.0, Pe_meas=PAPER.generator_efficiency * TG0 * W0,
                  Pe_ref=PAPER.power_rated)


def _high():
    return Loop("high", paper_pi_params("high-wind"), PAPER,
                start=HIGH_START)


LOOPS = {
    "low-wind iP": lambda: Loop(
        "low", paper_ip_params("low-wind"),
        PAPER, start=dict(v=7.0, omega=LOW.omega, omega_ref=LOW.omega,
                          Tg_cmd=LOW.Tg, Tg=LOW.Tg, beta=0.0)),
    "high-wind PI": _high,
    "envelope baseline, NREL 5MW": lambda: Loop(
        "envelope", {"envelope": envelope_control("baseline", "nrel-5mw")},
        "nrel-5mw"),
}


@pytest.mark.parametrize("make", LOOPS.values(), ids=LOOPS.keys())
def test_same_samples_as_pythoncontrols_interconnection(make):
    loop = make()
    mean = {"low": 7.0, "high": 14.0, "envelope": 9.0}[loop.kind]
    v = _wind(T, mean)
    sys = loop.system_at(v[0])
    assert isinstance(sys, Interconnection)
    assert isinstance(sys, ct.InterconnectedSystem)
    u = v if loop.kind != "low" else np.vstack([v, np.zeros_like(v)])
    x0 = loop.initial_state(sys)
    ours = ct.input_output_response(sys, T, u, x0)
    theirs = ct.input_output_response(_plain(sys), T, u, x0)
    np.testing.assert_array_equal(ours.outputs, theirs.outputs)
    np.testing.assert_array_equal(ours.states, theirs.states)
    assert np.ptp(ours.outputs[0]) > 0.01          # the loop does move


#: block evaluations a sample: (Interconnection, python-control's class)
EVALUATIONS = {"low-wind iP": (5, 32), "high-wind PI": (11, 61),
               "envelope baseline, NREL 5MW": (3, 12)}


@pytest.mark.parametrize("name", LOOPS)
def test_each_block_is_computed_one_to_three_times_a_sample(monkeypatch, name):
    # the envelope loop's state has NaNs (unused buffers): they match too
    loop = LOOPS[name]()
    sys = loop.system_at(14.0)
    x0 = loop.initial_state(sys)
    assert name.startswith(("low", "high")) or np.isnan(x0).any()
    u = [7.0, 0.0] if loop.kind == "low" else 14.0
    calls = []
    block_out = ct.NonlinearIOSystem._out

    def counted(self, t, x, u):
        calls.append(self.name)
        return block_out(self, t, x, u)

    monkeypatch.setattr(ct.NonlinearIOSystem, "_out", counted)
    ct.input_output_response(sys, T[:50], u, x0)
    ours = {b.name: calls.count(b.name) for b in sys.syslist}
    del calls[:]
    ct.input_output_response(_plain(sys), T[:50], u, x0)
    theirs = len(calls)
    # python-control's: two solves a sample, each of several passes over
    # every block (the numbers docs/blocks.md gives)
    assert all(50 <= n <= 150 for n in ours.values()), ours
    assert sum(ours.values()) / 50 == EVALUATIONS[name][0]
    assert round(theirs / 50) == EVALUATIONS[name][1]


def _algebraic(gain):
    """y = gain u + 1 with u = y: an algebraic loop, solved by y = 1 for
    gain 0 (one pass) and never reached exactly for gain 0.5."""
    block = ct.nlsys(None, lambda t, x, u, params: gain * u + 1.0,
                     inputs="u", outputs="y", dt=0.1, name="block")
    fed = dict(connections=[["block.u", "block.y"]], inplist=[],
               outlist=["block.y"], inputs=[], outputs=["y"])
    return interconnect([block], **fed), ct.interconnect([block], **fed)


def test_an_algebraic_loop_is_reported_as_pythoncontrol_reports_it():
    ours, theirs = _algebraic(0.5)
    for sys in (ours, theirs):
        with pytest.raises(RuntimeError, match="algebraic loop detected"):
            ct.input_output_response(sys, [0.0, 0.1])
    ours, theirs = _algebraic(0.0)
    np.testing.assert_array_equal(
        ct.input_output_response(ours, [0.0, 0.1]).outputs,
        ct.input_output_response(theirs, [0.0, 0.1]).outputs)


def _gain_then_sum():
    """z(k+1) = z(k) + 2 u(k) as (Interconnection, python-control's)."""
    gain = ct.nlsys(None, lambda t, x, u, params: 2 * u, inputs="u",
                    outputs="y", dt=0.1, name="gain")
    integ = ct.nlsys(lambda t, x, u, params: x + u, None, inputs="y",
                     outputs="z", states=1, dt=0.1, name="sum")
    io = dict(inputs="u", outputs="z")
    return (interconnect([gain, integ], **io),
            ct.interconnect([gain, integ], **io))


def test_a_nan_input_fails_as_in_pythoncontrol():
    # python-control's passes never see NaN equal itself
    for sys in _gain_then_sum():
        with pytest.raises(RuntimeError, match="algebraic loop detected"):
            ct.input_output_response(sys, [0.0, 0.1], np.nan)


def test_new_parameters_are_not_answered_from_the_last_run():
    gain = ct.nlsys(None, lambda t, x, u, params: params.get("k", 2.0) * u,
                    inputs="u", outputs="y", dt=0.1, name="gain",
                    params={"k": 2.0})
    double = ct.nlsys(None, lambda t, x, u, params: 2 * u, inputs="y",
                      outputs="z", dt=0.1, name="double")
    sys = interconnect([gain, double], inputs="u", outputs="z")
    # the first run ends at t = 0 with u = 1; the second starts there
    first = ct.input_output_response(sys, [-0.1, 0.0], 1.0)
    second = ct.input_output_response(sys, np.array([0.0, 0.1]), 1.0,
                                      params={"k": 3.0})
    np.testing.assert_array_equal(first.outputs, [4.0, 4.0])
    np.testing.assert_array_equal(second.outputs, [6.0, 6.0])


def test_a_linear_interconnection_stays_pythoncontrols():
    g = ct.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], dt=0.1, inputs="u",
              outputs="y", name="g")
    h = ct.ss([], [], [], [[2.0]], dt=0.1, inputs="y", outputs="z",
              name="h")
    sys = interconnect([g, h], inputs="u", outputs="z")
    assert type(sys) is ct.LinearICSystem


@pytest.mark.parametrize("syslist, match", [
    (5, "syslist must be a non-empty list of python-control systems, got 5"),
    ([], "syslist must be a non-empty list .* got \\[\\]"),
    (None, "syslist must be a non-empty list .* got None"),
    (["turbine"], r"syslist\[0\] must be a InputOutputSystem, got 'turbine'"),
])
def test_bad_block_lists_are_refused(syslist, match):
    with pytest.raises(TypeError, match=match):
        interconnect(syslist)


def test_a_connection_map_changed_in_place_is_followed():
    ours, theirs = _gain_then_sum()
    T = np.array([0.0, 0.1, 0.2])
    np.testing.assert_array_equal(
        ct.input_output_response(ours, T, 1.0).outputs, [0.0, 2.0, 4.0])
    for sys in (ours, theirs):                  # sum.y = -1 x gain.y
        cmap = sys.connect_map
        cmap[cmap != 0] = -1.0
        sys.set_connect_map(cmap)
    np.testing.assert_array_equal(
        ct.input_output_response(ours, T, 1.0).outputs,
        ct.input_output_response(theirs, T, 1.0).outputs)
    np.testing.assert_array_equal(
        ct.input_output_response(ours, T, 1.0).outputs, [0.0, -2.0, -4.0])
