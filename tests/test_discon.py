"""Bladed-style controller libraries (windctl.control.discon): ROSCO's compiled
controller in closed loop on NREL 5MW, against ROSCO's expected steady
states; independence of two instances; the python-control block against
the plain step loop; bad inputs.  The tests that need ROSCO skip when the
``rosco`` package is not installed; those with a small C library of their
own skip without a C compiler."""

import math
import os
import shutil
import subprocess
import warnings

import numpy as np
import pytest
import control as ct
from scipy.optimize import brentq

from windctl.control import discon
from windctl.control.discon import (ControllerLibrary, ControllerLibraryError,
                            ControllerLibraryWarning, discon_controller,
                            read_discon_in, rosco_discon_in)
from windctl.control.envelope import ENVELOPE_OUTPUTS
from windctl.studies.envelope import ENVELOPE_SIGNALS, envelope_metrics
from windctl.model.turbine import (load_turbine, aero_torque, turbine_step,
                             turbine_system)

DT = 0.05
N = 97.0                                   # NREL 5MW gearbox
J = 38677040.613 + N ** 2 * 534.116        # rotor + generator on the LSS
RATED_GEN_SPEED = 122.90967                # rad/s, ROSCO's PC_RefSpd



#: ROSCO's library: skipped without the rosco package (conftest.py)
needs_rosco = pytest.mark.rosco


# ------------------------------------------------------------- fixtures

@pytest.fixture(scope="module")
def nrel5mw():
    return load_turbine("nrel-5mw")


@pytest.fixture(scope="module")
def rosco_lib():
    pytest.importorskip("rosco")
    return discon.rosco_library_path()


@pytest.fixture(scope="module")
def infile(tmp_path_factory):
    pytest.importorskip("rosco")
    return rosco_discon_in(tmp_path_factory.mktemp("rosco"), LoggingLevel=0)


def euler_loop(c, p, v, omega, tg, beta, n):
    """ROSCO's one-mass rigid rotor (forward Euler), the library called
    once per sample with the block's structure (a demand applies from the
    next sample): (t, ω, T_g demand, β demand) per sample."""
    out = np.empty((n, 4))
    for k in range(n):
        t = k * c.dt
        new = c.step(t, omega, v, tg, beta)
        omega += c.dt / J * (float(aero_torque(omega, v, beta, p)) - tg)
        tg, beta = new
        out[k] = t, omega, tg, beta
    return out


# ------------------------------------------------------------- no library

def test_outputs_are_the_envelope_controllers():
    assert discon.DISCON_OUTPUTS == ENVELOPE_OUTPUTS


def test_record_length_covers_rosco():
    assert discon.RECORD_LENGTH >= 2000   # ROSCO reads 1001-1018, copies 2000


def test_read_discon_in_values(tmp_path):
    f = tmp_path / "DISCON.IN"
    f.write_text('! a header line\n\n'
                 '1                   ! LoggingLevel - 0: none\n'
                 '0.05                ! DT           - period [s]\n'
                 '-2.075e-02 -1.8e-2  ! PC_GS_KP     - gains\n'
                 '0    0    0         ! Ind_BldPitch - columns\n'
                 '"tcp://a!b:5555"    ! ZMQ_CommAddress - address\n'
                 '2                   ! LoggingLevel - a second entry\n')
    v = read_discon_in(f)
    assert v["LoggingLevel"] == 1 and isinstance(v["LoggingLevel"], int)
    assert v["DT"] == 0.05
    np.testing.assert_array_equal(v["PC_GS_KP"], [-2.075e-2, -1.8e-2])
    assert v["Ind_BldPitch"].dtype.kind == "i"
    assert v["ZMQ_CommAddress"] == "tcp://a!b:5555"


def test_read_discon_in_refuses(tmp_path):
    with pytest.raises(FileNotFoundError, match="DISCON.IN .*nope.IN.* does "
                       "not exist"):
        read_discon_in(tmp_path / "nope.IN")
    f = tmp_path / "a.IN"
    f.write_text("abc   ! VS_ControlMode - mode\n")
    with pytest.raises(ValueError, match="line 1: VS_ControlMode = 'abc' is "
                       "not a number"):
        read_discon_in(f)
    f.write_text("! only\n2.0\n")
    with pytest.raises(ValueError, match="line 2: '2.0' has no '! Name'"):
        read_discon_in(f)
    f.write_text("! only comments\n")
    with pytest.raises(ValueError, match="has no entry"):
        read_discon_in(f)


def test_block_refuses_other_objects():
    with pytest.raises(TypeError, match="controller must be a "
                       "ControllerLibrary, got str"):
        discon_controller("libdiscon.so", 1.0, 0.0, 0.0)


def test_without_rosco_says_what_to_install(monkeypatch):
    monkeypatch.setitem(__import__("sys").modules, "rosco", None)
    with pytest.raises(ModuleNotFoundError, match="the rosco package is not "
                       "installed: pip install --no-deps rosco"):
        discon.rosco_library_path()


def test_missing_library(tmp_path):
    with pytest.raises(FileNotFoundError, match="controller library .*nope"
                       r"\.so' does not exist"):
        ControllerLibrary(tmp_path / "nope.so", tmp_path / "DISCON.IN", DT)


def test_not_a_library(tmp_path):
    f = tmp_path / "libfake.so"
    f.write_text("not a library\n")
    with pytest.raises(ValueError, match="libfake.so' is not a shared "
                       "library that loads"):
        ControllerLibrary(f, f, DT)


# ------------------------------------------------------------- ROSCO

@needs_rosco
def test_read_rosco_nrel5mw():
    v = read_discon_in(os.path.join(discon.rosco_test_case(), "DISCON.IN"))
    assert v["VS_Rgn2K"] == pytest.approx(2.31055)
    assert v["PC_GS_KP"].shape == (v["PC_GS_n"],) == (30,)
    assert v["WE_BladeRadius"] == 63.0 and v["WE_GearboxRatio"] == 97.0
    assert v["PC_RefSpd"] == pytest.approx(RATED_GEN_SPEED)
    assert v["PerfFileName"] == "Cp_Ct_Cq.NREL5MW.txt"
    assert "DT" not in v           # ROSCO takes the period from the record


@needs_rosco
def test_rosco_discon_in_is_a_scratch_copy(tmp_path):
    source = os.path.join(discon.rosco_test_case(), "DISCON.IN")
    before = open(source, "rb").read()
    f = rosco_discon_in(tmp_path, LoggingLevel=0, VS_ControlMode=1)
    assert os.path.dirname(f) == str(tmp_path)
    v = read_discon_in(f)
    assert os.path.isabs(v["PerfFileName"])
    assert os.path.isfile(v["PerfFileName"])
    assert v["LoggingLevel"] == 0 and v["VS_ControlMode"] == 1
    assert v["VS_Rgn2K"] == read_discon_in(source)["VS_Rgn2K"]
    assert open(source, "rb").read() == before
    with pytest.raises(ValueError, match="no entry 'No_Such_Key'"):
        rosco_discon_in(tmp_path, No_Such_Key=1)
    with pytest.raises(ValueError, match="unknown ROSCO example 'X'; with a "
                       "DISCON.IN: .*'NREL-5MW'"):
        rosco_discon_in(tmp_path, "X")


@needs_rosco
def test_region2_torque_is_k_omega_squared(rosco_lib, infile, nrel5mw):
    """8 m/s: ROSCO's torque settles on VS_Rgn2K ω_g² (generator shaft)."""
    w0 = 7.5 * 8.0 / 63.0
    with ControllerLibrary(rosco_lib, infile, DT) as c:
        r = euler_loop(c, nrel5mw, 8.0, w0, 0.9 * 2.31055 * (N * w0) ** 2
                       * N, 0.0, 6000)
    k = read_discon_in(infile)["VS_Rgn2K"]
    wg, tg_hss = N * r[-1, 1], r[-1, 2] / N
    assert tg_hss == pytest.approx(k * wg ** 2, rel=1e-4)
    assert wg == pytest.approx(7.5 * 8.0 / 63.0 * N, rel=2e-3)  # λ_opt
    assert np.ptp(r[-1000:, 1]) < 1e-6 and np.all(r[-1000:, 3] == 0.0)


@needs_rosco
def test_region3_holds_rated_speed(rosco_lib, infile, nrel5mw):
    """18 m/s: rated generator speed, rated torque (constant power), and
    the pitch that balances the aerodynamic torque (≈ 14.8°)."""
    with ControllerLibrary(rosco_lib, infile, DT) as c:
        r = euler_loop(c, nrel5mw, 18.0, 1.2, 43093.5 * N, 10.0, 6000)
    v = read_discon_in(infile)
    w, tg, beta = r[-1, 1:]
    assert N * w == pytest.approx(RATED_GEN_SPEED, abs=1e-3)
    rated_tq = v["VS_RtPwr"] / (v["VS_GenEff"] / 100 * RATED_GEN_SPEED)
    assert tg / N == pytest.approx(rated_tq, rel=1e-5)
    beta_eq = brentq(lambda b: float(aero_torque(w, 18.0, b, nrel5mw)) - tg,
                     5.0, 25.0)
    assert beta == pytest.approx(beta_eq, abs=0.01)
    assert beta == pytest.approx(14.8, abs=0.05)
    assert np.ptp(r[-1000:, 3]) < 1e-3


@needs_rosco
def test_two_instances_share_no_state(rosco_lib, infile, nrel5mw):
    """Interleaved in one process, two controllers give what each gives
    alone (ROSCO keeps its state in Fortran SAVE variables)."""
    n = 400
    alone = []
    for v, w0, b0 in ((8.0, 0.95, 0.0), (18.0, 1.25, 14.0)):
        with ControllerLibrary(rosco_lib, infile, DT) as c:
            alone.append(euler_loop(c, nrel5mw, v, w0, 2e6, b0, n))
    a = ControllerLibrary(rosco_lib, infile, DT)
    b = ControllerLibrary(rosco_lib, infile, DT)
    state = [[0.95, 2e6, 0.0], [1.25, 2e6, 14.0]]
    both = np.empty((2, n, 4))
    for k in range(n):
        for i, (c, v) in enumerate(((a, 8.0), (b, 18.0))):
            w, tg, beta = state[i]
            new = c.step(k * DT, w, v, tg, beta)
            w += DT / J * (float(aero_torque(w, v, beta, nrel5mw)) - tg)
            state[i] = [w, *new]
            both[i, k] = k * DT, w, *new
    a.close()
    b.close()
    np.testing.assert_array_equal(both[0], alone[0])
    np.testing.assert_array_equal(both[1], alone[1])


def _plain_loop(c, p, T, v, w0, tg0, b0):
    """The block's sample structure by hand, on windctl's RK4 plant."""
    w, tg, beta = w0, tg0, b0
    out = np.empty((3, T.size))
    for k, t in enumerate(T):
        out[:, k] = w, tg, beta
        new = c.step(t, w, v[k], tg, beta)
        w = float(turbine_step(t, [w], [v[k], tg, beta], p, c.dt)[0])
        tg, beta = new
    return out


@needs_rosco
def test_block_reproduces_the_step_loop(rosco_lib, infile, nrel5mw):
    T = DT * np.arange(1201)
    v = np.where(T < 20.0, 10.0, 14.0)
    w0, tg0, b0 = 1.15, 3.4e6, 0.0
    with ControllerLibrary(rosco_lib, infile, DT) as c:
        plain = _plain_loop(c, nrel5mw, T, v, w0, tg0, b0)
    c = ControllerLibrary(rosco_lib, infile, DT)
    ctrl = discon_controller(c, w0, tg0, b0)
    assert ctrl.dt == DT and ctrl.output_labels == list(ENVELOPE_OUTPUTS)
    loop = ct.interconnect([turbine_system(nrel5mw, dt=DT), ctrl],
                           inputs=["v"], outputs=list(ENVELOPE_SIGNALS))
    x0 = np.concatenate([[w0], ctrl.windctl_x0])
    runs = [ct.input_output_response(loop, T, v, X0=x0) for _ in range(2)]
    c.close()
    for resp in runs:                  # a second run starts a fresh copy
        out = np.array([resp.outputs[s] for s in ("omega", "Tg", "beta")])
        np.testing.assert_allclose(out, plain, rtol=1e-12, atol=0)
    mode = resp.outputs["mode"]
    assert mode[0] == 0.0 and mode[-1] == 1.0
    assert np.all(resp.outputs["omega_ref"] == RATED_GEN_SPEED / N)
    signals = {s: resp.outputs[s] for s in ENVELOPE_SIGNALS}
    m = envelope_metrics(T, v, signals, nrel5mw)     # windctl's metrics run
    assert m["time_region"]["3"] > 0 and 0 < m["energy_mwh"] < 5e6 * 60 / 3.6e9


@needs_rosco
def test_missing_discon_in(rosco_lib, tmp_path):
    with pytest.raises(FileNotFoundError, match="DISCON.IN .*nope.IN' does "
                       "not exist"):
        ControllerLibrary(rosco_lib, tmp_path / "nope.IN", DT)


@needs_rosco
def test_no_discon_function(rosco_lib):
    libs = os.path.join(os.path.dirname(os.path.dirname(rosco_lib)), "..",
                        "rosco.libs")
    other = [os.path.join(libs, f) for f in sorted(os.listdir(libs))
             if f.startswith("libquadmath")]
    if not other:
        pytest.skip("no libquadmath beside rosco")
    with pytest.raises(ValueError, match="libquadmath.* has no DISCON "
                       "function: not a Bladed-style controller"):
        ControllerLibrary(other[0], other[0], DT)


@needs_rosco
def test_discon_in_refused_by_the_library(rosco_lib, tmp_path):
    f = rosco_discon_in(tmp_path, LoggingLevel=0, VS_ControlMode="abc")
    text = open(f).read().replace('"abc"', "abc")
    open(f, "w").write(text)
    with pytest.raises(ControllerLibraryError, match=r"libdiscon.so' failed "
                       r"in the call at t = 0 s \(status 0\): ROSCO:"
                       r"SetParameters:.*fatal error occurred when parsing"):
        ControllerLibrary(rosco_lib, f, DT, gearbox_ratio=N)
    c = ControllerLibrary(rosco_lib, f, DT, gearbox_ratio=N, probe=False)
    with pytest.raises(ControllerLibraryError, match="fatal error"):
        c.step(0.0, 1.0, 8.0, 2e6, 0.0)
    with pytest.raises(ControllerLibraryError, match="it has failed"):
        c.step(0.05, 1.0, 8.0, 2e6, 0.0)
    c.close()


@needs_rosco
def test_sample_period_differs_from_discon_in(rosco_lib, tmp_path):
    f = rosco_discon_in(tmp_path, LoggingLevel=0)
    with open(f, "a") as fh:
        fh.write("0.01                ! DT - sample period [s]\n")
    with pytest.raises(ValueError, match=r"dt = 0.05 s differs from DT = "
                       r"0.01 s of DISCON.IN .*: they must be equal"):
        ControllerLibrary(rosco_lib, f, 0.05)
    ControllerLibrary(rosco_lib, f, 0.01).close()
    with pytest.raises(ValueError, match="dt must be positive, got -0.05"):
        ControllerLibrary(rosco_lib, f, -0.05)


@needs_rosco
def test_missing_performance_table(rosco_lib, tmp_path):
    f = rosco_discon_in(tmp_path, PerfFileName="nothere.txt")
    with pytest.raises(FileNotFoundError, match="PerfFileName = 'nothere.txt' "
                       "of DISCON.IN .* does not exist"):
        ControllerLibrary(rosco_lib, f, DT)


@needs_rosco
def test_record_layout(rosco_lib, infile):
    c = ControllerLibrary(rosco_lib, infile, DT, generator_efficiency=0.9)
    c.step(0.0, 1.2, 11.0, 4e6, 2.0)
    r = c.record
    assert (r[0], r[1], r[2]) == (0.0, 0.0, np.float32(DT))
    assert r[3] == r[32] == r[33] == np.float32(math.radians(2.0))
    assert r[19] == np.float32(N * 1.2) and r[20] == np.float32(1.2)
    assert r[22] == np.float32(4e6 / N) and r[26] == 11.0
    assert r[13] == np.float32(4.8e6) and r[14] == np.float32(0.9 * 4.8e6)
    assert r[60] == 3 and r[48] == discon.MESSAGE_LENGTH
    assert r[49] == len(c.infile.encode()) + 1
    c.step(0.05, 1.2, 11.0, 4e6, 2.0, extra={23: 0.1})
    assert c.record[0] == 1.0 and c.record[23] == np.float32(0.1)
    assert c.record[59] == np.float32(1.2 * DT)          # azimuth
    with pytest.raises(ValueError, match="t = 0.05 s must be later"):
        c.step(0.05, 1.2, 11.0, 4e6, 2.0)
    with pytest.raises(ValueError, match="v = nan at t = 0.1 s: the "
                       "measurements must be finite"):
        c.step(0.1, 1.2, float("nan"), 4e6, 2.0)
    c.finish(0.1, 1.2, 11.0, 4e6, 2.0)
    assert c.record[0] == -1.0
    with pytest.raises(ControllerLibraryError, match="it has finished"):
        c.step(0.15, 1.2, 11.0, 4e6, 2.0)
    directory = c._state["directory"]
    c.close()
    assert not os.path.exists(directory)


# ------------------------------------------------------------- a C library

_FAKE = r"""
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
static int calls = 0, mode = 0;
void DISCON(float *r, int *fail, const char *infile, const char *outname,
            char *msg) {
    if (r[0] == 0) {
        FILE *f = fopen(infile, "r");
        if (!f || fscanf(f, "%d", &mode) != 1) mode = -1;
        if (f) fclose(f);
    }
    calls++;
    *fail = 0;
    if ((int)strlen(infile) + 1 != (int)r[49]
            || (int)strlen(outname) + 1 != (int)r[50]) {
        *fail = -1; strcpy(msg, "bad string lengths"); return;
    }
    if (mode == 2 && r[0] == 0) exit(3);
    if (mode == 1) { *fail = 1; strcpy(msg, "just a warning"); }
    if (mode == 3 && r[1] >= 1.0f) { *fail = -1; strcpy(msg, "gave up"); }
    r[46] = (float)calls;                /* torque demand: the call count */
    r[44] = r[3] + 0.001f;
}
"""


@pytest.fixture(scope="module")
def fake_lib(tmp_path_factory):
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler")
    d = tmp_path_factory.mktemp("fake")
    (d / "fake.c").write_text(_FAKE)
    lib = d / "libfake.so"
    subprocess.run([cc, "-shared", "-fPIC", "-o", str(lib),
                    str(d / "fake.c")], check=True)
    return lib


def _mode_file(tmp_path, mode):
    f = tmp_path / f"mode{mode}.IN"
    f.write_text(f"{mode}\n")
    return f


def test_fake_library_state_per_instance(fake_lib, tmp_path):
    f = _mode_file(tmp_path, 0)
    a = ControllerLibrary(fake_lib, f, DT, gearbox_ratio=1.0, probe=False)
    b = ControllerLibrary(fake_lib, f, DT, gearbox_ratio=1.0, probe=False)
    assert [a.step(0.0, 1, 8, 0, 0)[0], a.step(DT, 1, 8, 0, 0)[0],
            b.step(0.0, 1, 8, 0, 0)[0]] == [1.0, 2.0, 1.0]
    a.reset()
    assert a.step(0.0, 1, 8, 0, 0)[0] == 1.0
    a.close()
    b.close()


def test_fake_library_warning(fake_lib, tmp_path):
    c = ControllerLibrary(fake_lib, _mode_file(tmp_path, 1), DT,
                          gearbox_ratio=2.0)
    with pytest.warns(ControllerLibraryWarning, match="at t = 0 s: just a "
                      "warning"):
        tg, beta = c.step(0.0, 1, 8, 0, 3.0)
        c.close()                        # the last call warns again
    assert tg == 2.0 and beta == pytest.approx(3.0 + math.degrees(1e-3))


def test_fake_library_abort_is_an_exception(fake_lib, tmp_path):
    with pytest.raises(ControllerLibraryError, match=r"its first call ended "
                       r"the process \(exit code 3\)"):
        ControllerLibrary(fake_lib, _mode_file(tmp_path, 2), DT,
                          gearbox_ratio=1.0)


def test_fake_library_fails_mid_run(fake_lib, tmp_path):
    c = ControllerLibrary(fake_lib, _mode_file(tmp_path, 3), DT,
                          gearbox_ratio=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for k in range(20):
            c.step(k * DT, 1, 8, 0, 0)
    with pytest.raises(ControllerLibraryError, match=r"libfake.so' failed in "
                       r"the call at t = 1 s \(status 1\): gave up"):
        c.step(1.0, 1, 8, 0, 0)
    c.close()


def test_block_failure_mid_run(fake_lib, tmp_path, nrel5mw):
    c = ControllerLibrary(fake_lib, _mode_file(tmp_path, 3), DT,
                          gearbox_ratio=1e6)
    ctrl = discon_controller(c, 1.0, 1e6, 0.0)
    loop = ct.interconnect([turbine_system(nrel5mw, dt=DT), ctrl],
                           inputs=["v"], outputs=list(ENVELOPE_SIGNALS))
    T = DT * np.arange(41)
    with pytest.raises(ControllerLibraryError, match=r"at t = 1 s \(status "
                       r"1\): gave up"):
        ct.input_output_response(loop, T, 10.0, X0=[1.0, 1e6, 0.0])
    c.close()


def test_gearbox_ratio_needed(fake_lib, tmp_path):
    with pytest.raises(ValueError, match="gearbox_ratio is not given and "
                       "DISCON.IN .* has no WE_GearboxRatio"):
        ControllerLibrary(fake_lib, _mode_file(tmp_path, 0), DT)


def test_closed_instance_removes_its_copy(fake_lib, tmp_path):
    c = ControllerLibrary(fake_lib, _mode_file(tmp_path, 0), DT,
                          gearbox_ratio=1.0, probe=False)
    directory = c._state["directory"]
    assert os.listdir(directory) == ["libfake.so"]
    del c
    import gc
    gc.collect()
    assert not os.path.exists(directory)
