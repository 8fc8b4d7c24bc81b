"""The turbine presets ``paper-600kw`` and ``nrel-5mw``, as the keyword
arguments of :class:`windctl.model.turbine.TurbineParams`.

This module holds data only; :func:`windctl.model.turbine.load_turbine`
builds the turbine.
"""

import functools
import math
import os

from ..rotor.analytic import AnalyticSurface
from ..rotor.table import TableSurface
from ..structure import StructureParams

__all__ = ["PRESETS", "preset", "data_file", "NREL_5MW_STRUCTURE"]

_DATA = os.path.join(os.path.dirname(__file__), "data")
_RPM = 2 * math.pi / 60


def data_file(name):
    """Path of a data file shipped with windctl (``windctl/model/turbines/data``).

    Raises
    ------
    FileNotFoundError
        If there is no such file.
    """
    path = os.path.join(_DATA, name)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no data file {name!r} in {_DATA}")
    return path


def _paper_600kw():
    """The paper's 600 kW turbine: the :class:`windctl.TurbineParams`
    defaults (Table I), the analytic Cp (Table II), gearbox folded into
    J_t and K_t (N = 1, η = 1).  The paper gives no rate limits: the
    turbine's are those of its class of machine (the defaults of
    ``pitch_rate_max``, ``torque_rate_max``: 10 deg/s, 120 kN·m/s, with
    their sources in :mod:`windctl.model.turbine`).  The paper gives no
    cut-in or cut-out: 4 and 24 m/s are the ``operating-points``
    defaults."""
    return dict(
        name="paper-600kw", rotor=AnalyticSurface(), radius=21.65,
        inertia=3.89e5, power_rated=600e3, omega_rated=4.6,
        torque_max=162e3, pitch_min=0.0, pitch_max=45.0, v_cut_in=4.0,
        v_cut_out=24.0, rho=1.29, damping=400.0)


def _nrel_5mw():
    """The NREL 5 MW reference turbine (NREL/TP-500-38060 and ROSCO's
    ``NREL5MW.yaml`` / ``DISCON.IN``), with ROSCO's Cp_Ct_Cq table.

    On the rotor shaft: T_max = 97 × 47,403 N·m, torque rate 97 × 40 kN·m/s
    (ROSCO's ``DISCON.IN``: ``VS_MaxTq`` 47,403 N·m, ``VS_MaxRat``
    40,000 N·m/s on the generator shaft; NREL/TP-500-38060 Sec. 7 states
    15,000 N·m/s).  Pitch rate 0.1745 rad/s = 9.998 deg/s (``PC_MaxRat``;
    TP-500-38060: 8 deg/s).
    Minimum speed: ROSCO's VS_MinOMSpd 34.643 rad/s on the generator, i.e.
    λ_opt V_cut-in / R (TP-500-38060's 6.9 rpm would put λ = 15.2 at
    cut-in, outside the table's 2…14.5).  pitch_max = 30° is the table's
    edge (the actuator reaches 90°, the table does not).  Blade edgewise
    frequency 6.2832 rad/s (1 Hz): ROSCO's ``NREL5MW.yaml``
    (``bld_edgewise_freq`` 6.2831853), to the digits of its DISCON.IN's
    filter corner, ``F_LPFCornerFreq`` 1.5708 = a quarter of it.
    """
    n = 97.0
    j_r, j_g = 38677040.613, 534.116
    return dict(structural=StructureParams(**NREL_5MW_STRUCTURE),
        name="nrel-5mw", rotor=TableSurface(data_file("Cp_Ct_Cq.NREL5MW.txt")),
        radius=63.0, inertia=j_r + n ** 2 * j_g, generator_inertia=j_g,
        damping=0.0,
        gearbox_ratio=n, power_rated=5e6, omega_rated=1.26711,
        omega_min=34.64286 / n, torque_max=47403.0 * n,
        torque_rate_max=40e3 * n, pitch_min=0.0, pitch_max=30.0,
        pitch_rate_max=math.degrees(0.1745), v_cut_in=3.0, v_cut_out=25.0,
        v_rated=11.4, blade_edgewise_frequency=6.2832, rho=1.225,
        generator_efficiency=0.944)


#: NREL 5MW's structural parameters (:class:`~windctl.model.turbine.StructureParams`
#: keywords), from NREL/TP-500-38060 (Jonkman et al. 2009):
#:
#: * shaft: the equivalent drive-shaft torsional spring 867,637,000
#:   N·m/rad and damper 6,215,000 N·m/(rad/s) (Table 5-1, on the
#:   low-speed shaft); the generator's 534.116 kg·m² on the high-speed
#:   shaft and the gearbox 97:1 are the preset's ``generator_inertia`` and
#:   ``gearbox_ratio``;
#: * tower: first fore-aft frequency 0.324 Hz (Table 9-1, FAST's
#:   full-system value); modal mass the tower-top mass (nacelle 240,000 kg
#:   + rotor 110,000 kg, Tables 1-1 and 6-1) plus 33/140 of the tower's
#:   347,460 kg (a uniform cantilever's tip-mass equivalent), 431,903 kg;
#:   structural damping ratio 1 % (the report's ElastoDyn tower damping,
#:   section 6); hub height 90 m (Table 1-1; the tower is 87.6 m, the
#:   thrust and the lumped mass sit at the hub);
#: * pitch actuator (used only with ``pitch_actuator="second-order"``):
#:   ω_n = 3.14 rad/s (0.5 Hz), ζ = 0.707.  The report defines no pitch
#:   actuator (FAST's blade pitch follows the command); these are the
#:   values of ROSCO's NREL-5MW example DISCON.IN (``PA_CornerFreq``,
#:   ``PA_Damping``, ROSCO's Examples/Test_Cases/NREL-5MW, shipped with
#:   the ``rosco`` package; there ``PA_Mode`` = 0, off): a convention,
#:   not a measured property of the machine.
NREL_5MW_STRUCTURE = dict(
    shaft_stiffness=867637000.0, shaft_damping=6215000.0,
    tower_mass=240000.0 + 110000.0 + 33.0 / 140.0 * 347460.0,
    tower_frequency=0.324, tower_damping_ratio=0.01, hub_height=90.0,
    pitch_omega_n=3.14, pitch_damping_ratio=0.707)

_BUILDERS = {"paper-600kw": _paper_600kw, "nrel-5mw": _nrel_5mw}

#: Names of the turbine presets.
PRESETS = tuple(_BUILDERS)


@functools.lru_cache(maxsize=None)
def _preset(name):
    return _BUILDERS[name]()


def preset(name):
    """The keyword arguments of the preset turbine `name` (one of
    :data:`PRESETS`; the rotor surface is built once).

    Raises
    ------
    ValueError
        If `name` is not a preset.
    """
    if name not in _BUILDERS:
        raise ValueError(f"unknown turbine preset {name!r}; presets: "
                         + ", ".join(repr(p) for p in PRESETS))
    return dict(_preset(name))
