"""Turbine specifications, presets and TOML turbine files."""

import dataclasses
import math
import shutil

import numpy as np
import pytest

import windctl
from windctl.model.rotor import AnalyticSurface, TableSurface
from windctl.model.turbine import TurbineParams, load_turbine
from windctl.model.turbines import PRESETS, data_file, TURBINE_FILE_KEYS

# ROSCO's NREL-5MW DISCON.IN (ROSCO 2.10.1 tuning): WE_Jtot, VS_ArSatTq,
# VS_RefSpd, VS_MaxTq (HSS)
ROSCO_JTOT = 43702538.05700
ROSCO_RATED_TORQUE_HSS = 4.30935e4
ROSCO_REFSPD_HSS = 122.90967


def test_presets():
    assert PRESETS == ("paper-600kw", "nrel-5mw")
    assert load_turbine("nrel-5mw") is load_turbine("nrel-5mw")   # cached
    assert isinstance(load_turbine("paper-600kw").surface, AnalyticSurface)
    assert isinstance(load_turbine("nrel-5mw").rotor, TableSurface)
    t = load_turbine("nrel-5mw")
    assert load_turbine(t) is t


def test_paper_preset_is_todays_turbine_params():
    p = load_turbine("paper-600kw")
    assert p == windctl.TurbineParams()
    assert p.rotor is None and p.kernel_params()[1] == 0   # CP_ANALYTIC
    q = load_turbine("nrel-5mw")
    assert q.rotor is load_turbine("nrel-5mw").rotor
    assert (q.gearbox_ratio, q.generator_efficiency) == (97.0, 0.944)
    np.testing.assert_allclose(q.inertia, ROSCO_JTOT, rtol=1e-9)


def test_nrel_5mw_figures():
    t = load_turbine("nrel-5mw")
    # J = J_r + N² J_g, computed here from the README figures
    np.testing.assert_allclose(t.inertia, 38677040.613 + 97 ** 2 * 534.116,
                               rtol=1e-15)
    np.testing.assert_allclose(t.inertia, ROSCO_JTOT, rtol=1e-9)
    np.testing.assert_allclose(t.to_generator_speed(t.omega_rated),
                               ROSCO_REFSPD_HSS, rtol=1e-6)
    # 12.1 rpm
    np.testing.assert_allclose(t.omega_rated, 12.1 * 2 * math.pi / 60,
                               rtol=1e-5)
    np.testing.assert_allclose(t.to_generator_torque(t.torque_rated),
                               ROSCO_RATED_TORQUE_HSS, rtol=1e-5)
    np.testing.assert_allclose(t.to_generator_torque(t.torque_max), 47403.0)
    np.testing.assert_allclose(t.to_generator_torque(t.torque_rate_max),
                               40e3)
    np.testing.assert_allclose(math.radians(t.pitch_rate_max), 0.1745)
    assert (t.v_cut_in, t.v_rated, t.v_cut_out) == (3.0, 11.4, 25.0)
    assert t.generator_efficiency == 0.944 and t.rho == 1.225
    assert t.radius == 63.0 and t.power_rated == 5e6
    assert t.rotor.beta_range[0] <= t.pitch_min < t.pitch_max \
        <= t.rotor.beta_range[1]


@pytest.mark.parametrize("value", [1.3, np.array([0.5, 2.0])])
def test_shaft_helpers_round_trip(value):
    t = load_turbine("nrel-5mw")
    np.testing.assert_allclose(t.to_rotor_speed(t.to_generator_speed(value)),
                               value, rtol=1e-15)
    np.testing.assert_allclose(t.to_rotor_torque(t.to_generator_torque(value)),
                               value, rtol=1e-15)
    # power is the same on both shafts
    np.testing.assert_allclose(
        t.to_generator_speed(value) * t.to_generator_torque(2 * value),
        value * 2 * value, rtol=1e-15)
    assert np.ndim(t.to_generator_speed(value)) == np.ndim(value)


_OK = dict(name="t", rotor=AnalyticSurface(), radius=20.0,
           inertia=1e5, power_rated=5e5, omega_rated=4.0,
           torque_max=2e5, pitch_min=0.0, pitch_max=40.0, v_cut_in=4.0,
           v_cut_out=25.0)


@pytest.mark.parametrize("change, exc, match", [
    (dict(radius=-1.0), ValueError, "radius must be positive, got -1.0"),
    (dict(rotor=1.0), TypeError, "rotor must be None, an AnalyticSurface or a rotor surface"),
    (dict(name=""), ValueError, "name must be a non-empty string"),
    (dict(generator_efficiency=1.2), ValueError,
     r"generator_efficiency must be in \(0, 1\], got 1.2"),
    (dict(gearbox_ratio=0.5), ValueError, "gearbox_ratio must be >= 1"),
    (dict(omega_min=4.0), ValueError,
     r"omega_min \(4.0\) must be < omega_rated \(4.0\)"),
    (dict(pitch_min=10.0, pitch_max=5.0), ValueError,
     r"pitch_min \(10.0\) must be < pitch_max \(5.0\)"),
    (dict(pitch_min=-1.0), ValueError,
     r"pitch_min must be >= -0.5 deg \(the Cp surface's physical domain; it "
     r"is singular at -1 deg\), got -1.0"),
    (dict(v_cut_in=30.0), ValueError,
     r"v_cut_in \(30.0\) must be < v_cut_out \(25.0\)"),
    (dict(pitch_rate_max=0.0), ValueError,
     r"pitch_rate_max must be positive, got 0.0"),
    (dict(torque_rate_max=float("nan")), ValueError,
     "torque_rate_max must be finite, got nan"),
    (dict(damping=-1.0), ValueError, "damping must be non-negative"),
])
def test_spec_checks_its_arguments(change, exc, match):
    TurbineParams(**_OK)
    with pytest.raises(exc, match=match):
        TurbineParams(**{**_OK, **change})


def test_pitch_range_must_lie_in_the_table():
    t = load_turbine("nrel-5mw")
    with pytest.raises(ValueError, match=r"pitch_max must be <= 30 deg \(the "
                                         r"rotor surface's beta range\), "
                                         r"got 45.0"):
        dataclasses.replace(t, pitch_max=45.0)


def test_load_turbine_errors(tmp_path):
    with pytest.raises(ValueError, match="unknown turbine 'nrel-6mw': not a "
                                         "preset"):
        load_turbine("nrel-6mw")
    with pytest.raises(ValueError, match="turbine file .*missing.toml.* "
                                         "does not exist"):
        load_turbine(str(tmp_path / "missing.toml"))
    with pytest.raises(TypeError, match="turbine must be a TurbineParams, a preset name"):
        load_turbine(5)


_TOML = """\
name = "my-5mw"
cp_table = "tables/Cp_Ct_Cq.NREL5MW.txt"
radius = 63.0
rotor_inertia = 38677040.613
generator_inertia = 534.116
gearbox_ratio = 97
power_rated = 5e6
generator_efficiency = 0.944
omega_rated = 1.26711
omega_min = 0.5
torque_max = 4598091.0
torque_rate_max = 3880000.0
pitch_min = 0.0
pitch_max = 30.0
pitch_rate_max = 10.0
v_cut_in = 3.0
v_cut_out = 25.0
"""


@pytest.fixture
def toml_dir(tmp_path):
    (tmp_path / "tables").mkdir()
    shutil.copy(data_file("Cp_Ct_Cq.NREL5MW.txt"), tmp_path / "tables")
    return tmp_path


def _write(toml_dir, text, name="turbine.toml"):
    path = toml_dir / name
    path.write_text(text)
    return str(path)


def test_toml_turbine(toml_dir, monkeypatch):
    path = _write(toml_dir, _TOML)
    monkeypatch.chdir(toml_dir.parent)        # the table is found from the file
    t = load_turbine(path)
    ref = load_turbine("nrel-5mw")
    assert t.name == "my-5mw" and t.gearbox_ratio == 97.0
    assert t.omega_min == 0.5 and t.pitch_rate_max == 10.0
    assert t.rho == 1.225 and t.v_rated is None       # defaults
    assert t.overspeed_factor == 1.2
    t3 = load_turbine(_write(toml_dir, _TOML + "overspeed_factor = 1.15\n",
                             "os.toml"))
    np.testing.assert_allclose(t3.omega_overspeed, 1.15 * 1.26711,
                               rtol=1e-15)
    np.testing.assert_allclose(t.inertia, ref.inertia, rtol=1e-15)
    assert t.rotor.table == ref.rotor.table
    # name defaults to the file's stem
    t2 = load_turbine(_write(toml_dir, _TOML.replace(
        'name = "my-5mw"\n', ""), "stem.toml"))
    assert t2.name == "stem"


@pytest.mark.parametrize("edit, match", [
    (lambda s: s + "radiuss = 3.0\n", "unknown key 'radiuss'; allowed: name"),
    (lambda s: s.replace("radius = 63.0\n", ""), "missing key 'radius'"),
    (lambda s: s.replace('cp_table = "tables/Cp_Ct_Cq.NREL5MW.txt"\n', ""),
     "missing key 'cp_table'"),
    (lambda s: s.replace("radius = 63.0", "radius = -63.0"),
     "radius must be positive, got -63.0"),
    (lambda s: s.replace("radius = 63.0", 'radius = "63"'),
     "radius must be a number, got '63'"),
    (lambda s: s.replace("radius = 63.0", "radius = true"),
     "radius must be a number, got True"),
    (lambda s: s.replace("omega_min = 0.5", "omega_min = 2.0"),
     r"omega_min \(2.0\) must be < omega_rated"),
    (lambda s: s.replace('name = "my-5mw"', "name = 5"),
     "name must be a non-empty string, got 5"),
    (lambda s: s + "radius = 5\n", "not valid TOML"),
    (lambda s: s + "overspeed_factor = 0.9\n",
     r"overspeed_factor \(0.9\) must be > 1"),
])
def test_toml_errors(toml_dir, edit, match):
    path = _write(toml_dir, edit(_TOML))
    with pytest.raises(ValueError, match=match) as err:
        load_turbine(path)
    assert str(err.value).startswith(path)


def test_toml_with_a_bad_table(toml_dir):
    path = _write(toml_dir, _TOML.replace("tables/Cp_Ct_Cq.NREL5MW.txt",
                                          "none.txt"))
    with pytest.raises(ValueError, match=r"none\.txt: cannot read the "
                                         "rotor-performance file"):
        load_turbine(path)
    (toml_dir / "empty.txt").write_text("")
    path = _write(toml_dir, _TOML.replace("tables/Cp_Ct_Cq.NREL5MW.txt",
                                          "empty.txt"))
    with pytest.raises(ValueError, match=r"empty\.txt: the file is empty"):
        load_turbine(path)


def test_toml_keys_are_the_turbine_fields():
    names = {f.name for f in dataclasses.fields(TurbineParams)}
    # the file gives the rotor's own inertia and a table instead of a
    # total inertia, analytic coefficients and an overspeed bound, and the
    # structural parameters in its [drivetrain] and [tower] sections
    assert set(TURBINE_FILE_KEYS) == (
        names - {"rotor", "inertia", "cp", "omega_max", "structural"}) \
        | {"cp_table", "rotor_inertia", "drivetrain", "tower"}


def test_package_data_is_declared():
    """The table ships inside the package (pyproject package-data)."""
    import os
    tomllib = pytest.importorskip("tomllib")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    with open(os.path.join(root, "pyproject.toml"), "rb") as f:
        conf = tomllib.load(f)
    globs = conf["tool"]["setuptools"]["package-data"]["windctl.model.turbines"]
    assert "data/*.txt" in globs
    path = data_file("Cp_Ct_Cq.NREL5MW.txt")
    assert os.path.dirname(path).endswith(os.path.join("turbines", "data"))
    assert os.path.isfile(os.path.join(os.path.dirname(path),
                                       "LICENSE-ROSCO.txt"))
    with pytest.raises(FileNotFoundError, match="no data file 'x.txt'"):
        data_file("x.txt")
