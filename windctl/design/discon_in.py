"""windctl's baseline design as a controller parameter file (``DISCON.IN``).

:func:`write_discon_in` writes a DISCON.IN for any windctl turbine from
windctl's baseline design (:func:`windctl.design.baseline.baseline_control`,
tuned by :class:`~windctl.design.baseline.BaselineParams`), so that a
tuning made in windctl runs in ROSCO's compiled controller, and in every
aeroelastic code that loads it.  :func:`rosco_envelope_control` is the
controller ``"rosco"`` of the envelope runs: ROSCO's own DISCON.IN where
one fits the turbine, else the file written here (in a scratch directory
per run).

The file is ROSCO's own NREL-5MW ``DISCON.IN`` (the template,
:func:`windctl.control.discon.rosco_test_case`) with the entries of
:func:`discon_in_values` replaced: every entry for which windctl has no
value keeps the template's (ROSCO's NREL 5MW tuning).  What windctl writes
(ROSCO's units: generator shaft, radians, e = r − y; N the gearbox ratio,
η the generator efficiency):

=================================  =========================================
entries                            windctl's value
=================================  =========================================
``VS_ControlMode``                 1: K ω² with PI transitions (the baseline;
                                   2 with TSR tracking, below)
``VS_ConstPower``                  1 constant power, 0 constant torque
                                   (``BaselineParams.torque_law``)
``VS_Rgn2K``                       K / N³ (:func:`~windctl.model.steady.region2_gain`)
``VS_RefSpd``, ``PC_RefSpd``       N ω_rated
``VS_RtPwr``, ``VS_RtTq``,         P_rated, P_rated / (η N ω_rated) (the
``VS_ArSatTq``                     torque PI's upper saturation)
``VS_MaxTq``, ``VS_MinTq``         T_max / N, 0
``VS_MaxRat``                      torque rate limit / N
``VS_MinOMSpd``                    N ω_min
``VS_n``, ``VS_KP``, ``VS_KI``     1, the region-2.5 torque PI's gains
                                   (:func:`~windctl.design.baseline.torque_pi_gains`)
                                   × −1/N²
``VS_TSRopt``                      λ_opt at the fine pitch
``VS_GenEff``                      100 η (%)
``PC_GS_n``, ``PC_GS_angles``,     the pitch gain schedule
``PC_GS_KP``, ``PC_GS_KI``,        (:meth:`~windctl.design.schedule.PitchSchedule.rosco_gains`),
``PC_GS_KD``, ``PC_GS_TF``         no D term
``PC_MaxPit``, ``PC_MinPit``,      pitch_max, pitch_min, pitch_min (rad)
``PC_FinePit``
``PC_MaxRat``, ``PC_MinRat``       ± the pitch rate limit (rad/s)
``SS_Mode``, ``PS_Mode``,          0 when the option is off
``WE_Mode``                        (``BaselineParams.plain()``: the switching
                                   rule, no peak shaving); ``WE_Mode`` 0
                                   unless ``wind_estimator`` is set
``WE_Mode``, ``WE_FOPoles_N``,     with ``BaselineParams.wind_estimator``
``WE_FOPoles_v``, ``WE_FOPoles``,  ``"ekf"``: 2 and the estimator's poles
``WE_Gamma``                       (:func:`~windctl.design.baseline.estimator_poles`);
                                   ``"ii"``: 1 and ``estimator_gamma``
``VS_ControlMode``, ``VS_TSRopt``, with ``BaselineParams.torque_control``
``F_VSRefSpdCornerFreq``           ``"tsr-tracking"``: 2, the TSR and the
                                   reference filter's corner
``SS_Mode``, ``SS_VSGain``,        with ``BaselineParams.smoothing`` (default):
``SS_PCGain``, ``F_SSCornerFreq``  1, its gains and corner frequency
``PS_Mode``, ``PS_BldPitchMin_N``, with ``BaselineParams.peak_shaving``
                                   (default, on a turbine with Ct): 1,
``PS_WindSpeeds``,                 the table of
``PS_BldPitchMin``,                :func:`~windctl.design.baseline.peak_shaving_table`
``F_WECornerFreq``                 (rad) and the wind filter (``WE_Mode`` 0:
                                   ROSCO looks it up on the filtered hub wind,
                                   as the baseline)
``F_LPFType``,                      with ``BaselineParams.speed_filter``
``F_LPFCornerFreq``,               (default 1): the filter's order, corner and
``F_LPFDamping``                   damping (off: the template's)
``WE_BladeRadius``,                R, N, J (the whole drivetrain on the
``WE_GearboxRatio``, ``WE_Jtot``,  rotor shaft), ρ
``WE_RhoAir``
``PerfFileName``,                  the turbine's rotor table, written beside
``PerfTableSize``                  the DISCON.IN (:func:`~windctl.model.rotor.write_rotor_table`;
                                   the analytic surface tabulated, Ct = 0)
``DT`` (added)                     the sample period, if given: windctl's
                                   :class:`~windctl.control.discon.ControllerLibrary`
                                   refuses another; ROSCO ignores the entry
                                   (it reads the period from the record)
=================================  =========================================

A rate limit that the turbine does not have (``inf``) is written as
:data:`UNLIMITED_RATE` (ROSCO needs a number).  Kept from the template,
among others: the generator-speed low-pass filter when the baseline's is
off (``F_LPFType``, ``F_LPFCornerFreq``: ROSCO always filters),
``PC_Switch``, the set-point smoother's gains, the estimator's and peak
shaving's tables (unused with their modes 0), start-up, shutdown,
``LoggingLevel``.
"""

import math
import os
from dataclasses import dataclass, field

import numpy as np

from ..control.discon import (DisconControl, edit_discon_in, read_discon_in,
                              rosco_control, rosco_example_for,
                              rosco_library_path, rosco_test_case)
from ..model.rotor import write_rotor_table
from ..model.steady import optimal_tip_speed_ratio
from ..model.turbine import load_turbine
from .baseline import (BaselineParams, baseline_control,
                       estimator_rotor_table)

__all__ = ["UNLIMITED_RATE", "TEMPLATE", "ANALYTIC_TSR", "ANALYTIC_PITCH_STEP",
           "discon_in_values", "write_discon_in", "DisconInWriter",
           "rosco_envelope_control", "turbine_file_from_discon_in"]

#: A rate limit (N·m/s, rad/s) that the turbine does not have, as written.
UNLIMITED_RATE = 1e9

#: ROSCO's example whose DISCON.IN is the default template.
TEMPLATE = "NREL-5MW"

#: λ grid of the tabulated analytic surface (no table of its own).
ANALYTIC_TSR = np.round(np.arange(1.0, 20.0 + 1e-9, 0.25), 10)
#: Pitch step (deg) of the tabulated analytic surface, pitch_min to
#: pitch_max (at most 90°).
ANALYTIC_PITCH_STEP = 1.0

#: Entry added after ``DT_Out`` when a sample period is given.
_DT_ENTRY = ("sample period [s] (windctl's; ROSCO reads it from the "
             "record)", "DT_Out")


def _rate(value, scale=1.0):
    return UNLIMITED_RATE if math.isinf(value) else value * scale


def _table_name(p):
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in p.name)
    return f"Cp_Ct_Cq.{safe}.txt"


def _rotor_table(p):
    """The turbine's rotor table, or its analytic surface tabulated on
    :data:`ANALYTIC_TSR` and :data:`ANALYTIC_PITCH_STEP`
    (:func:`~windctl.design.baseline.estimator_rotor_table`)."""
    return estimator_rotor_table(p, ANALYTIC_TSR, ANALYTIC_PITCH_STEP)


def discon_in_values(turbine, params=None):
    """The DISCON.IN entries that windctl's baseline design gives (see the
    module), in ROSCO's units, without ``PerfFileName`` (the table's
    file) and ``DT``.

    Parameters
    ----------
    turbine : TurbineParams or str
    params : BaselineParams, optional
        The baseline's tuning; default ``BaselineParams()``.

    Returns
    -------
    values : dict
        {entry: int, float or ndarray}.

    Raises
    ------
    TypeError
        If `params` is not a :class:`BaselineParams`.

    Examples
    --------
    >>> v = discon_in_values("nrel-5mw")
    >>> round(v["VS_Rgn2K"], 5), round(v["PC_RefSpd"], 4), v["VS_ControlMode"]
    (2.31055, 122.9097, 1)
    """
    p = load_turbine(turbine)
    b = BaselineParams() if params is None else params
    c = baseline_control(p, b)
    n = p.gearbox_ratio
    sched = c.notes["schedule"]
    kp, ki = sched.rosco_gains()
    tkp, tki = c.torque_gains
    rated_tq = p.torque_rated / n
    table = _rotor_table(p)
    values = {
        "VS_ControlMode": 1,
        "VS_ConstPower": int(b.torque_law == "constant-power"),
        "SS_Mode": 0, "WE_Mode": 0, "PS_Mode": 0,
        "PC_GS_n": int(sched.beta.size),
        "PC_GS_angles": np.radians(sched.beta),
        "PC_GS_KP": np.asarray(kp, dtype=float),
        "PC_GS_KI": np.asarray(ki, dtype=float),
        "PC_GS_KD": np.zeros(sched.beta.size),
        "PC_GS_TF": np.zeros(sched.beta.size),
        "PC_MaxPit": math.radians(p.pitch_max),
        "PC_MinPit": math.radians(p.pitch_min),
        "PC_MaxRat": _rate(p.pitch_rate_max, math.pi / 180),
        "PC_MinRat": -_rate(p.pitch_rate_max, math.pi / 180),
        "PC_RefSpd": n * p.omega_rated,
        "PC_FinePit": math.radians(p.pitch_min),
        "VS_GenEff": 100.0 * p.generator_efficiency,
        "VS_ArSatTq": rated_tq,
        "VS_MaxRat": _rate(p.torque_rate_max, 1.0 / n),
        "VS_MaxTq": p.torque_max / n,
        "VS_MinTq": 0.0,
        "VS_MinOMSpd": n * p.omega_min,
        "VS_Rgn2K": c.K / n ** 3,
        "VS_RtPwr": p.power_rated,
        "VS_RtTq": rated_tq,
        "VS_RefSpd": n * p.omega_rated,
        "VS_n": 1,
        "VS_KP": -tkp / n ** 2,
        "VS_KI": -tki / n ** 2,
        "VS_TSRopt": optimal_tip_speed_ratio(None, p)[0],
        "WE_BladeRadius": p.radius,
        "WE_GearboxRatio": n,
        "WE_Jtot": p.inertia,
        "WE_RhoAir": p.rho,
        "PerfTableSize": np.array([table.pitch.size, table.tsr.size]),
    }
    values.update(_rosco_options(b, c))
    return values


def _rosco_options(b, c):
    """The entries of the baseline's ROSCO options that are on."""
    out = {}
    order, corner, damping = b.speed_filter_of(c.turbine)
    if order:
        out.update(F_LPFType=order, F_LPFCornerFreq=corner,
                   F_LPFDamping=(damping if order == 2 else 0.0))
    if b.smoothing:
        out.update(SS_Mode=1, SS_VSGain=b.smoothing_vs_gain,
                   SS_PCGain=b.smoothing_pc_gain,
                   F_SSCornerFreq=b.smoothing_corner)
    if c.min_pitch_table is not None:
        v, beta = c.min_pitch_table
        out.update(PS_Mode=1, PS_BldPitchMin_N=int(v.size),
                   PS_WindSpeeds=np.asarray(v, dtype=float),
                   PS_BldPitchMin=np.radians(beta),
                   F_WECornerFreq=b.wind_filter_corner)
    e = c.wind_estimator
    if e is not None:
        out.update(WE_Mode=1 if e.method == "ii" else 2,
                   WE_Gamma=e.gamma, WE_FOPoles_N=int(e.poles.size),
                   WE_FOPoles_v=e.poles_v, WE_FOPoles=e.poles,
                   F_WECornerFreq=b.wind_filter_corner)
    if c.tsr_tracking:
        out.update(VS_ControlMode=2, VS_TSRopt=c.lam_opt,
                   F_VSRefSpdCornerFreq=c.reference_corner)
    return out


def _template_path(template):
    if template is None:
        return os.path.join(rosco_test_case(TEMPLATE), "DISCON.IN")
    path = os.path.abspath(os.fspath(template))
    if not os.path.isfile(path):
        raise FileNotFoundError(f"template DISCON.IN {path!r} does not exist")
    return path


def _write(p, values, table, path, template, dt, changes):
    """Write the table beside `path`, then the DISCON.IN."""
    path = os.path.abspath(os.fspath(path))
    folder = os.path.dirname(path)
    if not os.path.isdir(folder):
        raise ValueError(f"the folder of {path!r} does not exist")
    table_file = os.path.join(folder, _table_name(p))
    write_rotor_table(table, table_file)
    entries = dict(values, PerfFileName=os.path.basename(table_file))
    entries.update(changes)
    new = {}
    if dt is not None:
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a finite number > 0, got {dt!r}")
        new["DT"] = (dt,) + _DT_ENTRY
    return edit_discon_in(template, path, entries, new)


def write_discon_in(turbine, path, params=None, template=None, dt=None,
                    **changes):
    """Write a DISCON.IN for a windctl turbine from windctl's baseline
    design, and its rotor table beside it.

    Parameters
    ----------
    turbine : TurbineParams or str
    path : str or path-like
        The DISCON.IN to write (its folder must exist).  The rotor table
        is written into the same folder as ``Cp_Ct_Cq.<turbine>.txt``
        (ROSCO's format; an analytic surface is tabulated on
        :data:`ANALYTIC_TSR`), named by ``PerfFileName`` relative to the
        DISCON.IN.
    params : BaselineParams, optional
        The baseline's tuning; default ``BaselineParams()``.
    template : str or path-like, optional
        The DISCON.IN whose other entries are kept; default ROSCO's
        NREL-5MW example (needs the ``rosco`` package).
    dt : float, optional
        Sample period (s), written as a ``DT`` entry (ROSCO ignores it,
        windctl's :class:`~windctl.control.discon.ControllerLibrary`
        checks it); default None: no ``DT``, a file for any sample period
        (the design is continuous-time).
    **changes
        Further entries of the template replaced last (e.g.
        ``LoggingLevel=0``).

    Returns
    -------
    path : str
        The DISCON.IN (absolute).

    Raises
    ------
    ModuleNotFoundError
        Without `template`, if ``rosco`` is not installed.
    FileNotFoundError
        If `template` does not exist.
    ValueError
        If the folder of `path` does not exist, `path` is the template, an
        entry is not in the template, a value is not finite, or dt is not
        a finite number > 0.
    TypeError
        If `params` is not a :class:`BaselineParams`.

    Examples
    --------
    >>> import tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> f = write_discon_in("nrel-5mw", os.path.join(tmp.name, "DISCON.IN"))
    ...                                                  # doctest: +SKIP
    >>> read_discon_in(f)["PerfFileName"]                # doctest: +SKIP
    'Cp_Ct_Cq.nrel-5mw.txt'
    >>> tmp.cleanup()
    """
    p = load_turbine(turbine)
    template = _template_path(template)
    return _write(p, discon_in_values(p, params), _rotor_table(p), path,
                  template, dt, changes)


@dataclass(frozen=True, eq=False)
class DisconInWriter:
    """Writes windctl's DISCON.IN for one turbine and tuning, designed
    once: the `writer` of a :class:`~windctl.control.discon.DisconControl`
    (``writer(directory, dt)`` writes ``DISCON.IN`` and the rotor table
    into `directory` and returns the DISCON.IN's path).

    Parameters
    ----------
    turbine : TurbineParams or str
    params : BaselineParams, optional
    template : str or path-like, optional
        As :func:`write_discon_in`.
    changes : dict
        Entries replaced last (e.g. ``{"LoggingLevel": 0}``).
    """

    turbine: object
    params: BaselineParams = None
    template: str = None
    changes: dict = field(default_factory=dict)

    def __post_init__(self):
        p = load_turbine(self.turbine)
        object.__setattr__(self, "turbine", p)
        object.__setattr__(self, "template", _template_path(self.template))
        object.__setattr__(self, "changes", dict(self.changes))
        object.__setattr__(self, "_values", discon_in_values(p, self.params))
        object.__setattr__(self, "_table", _rotor_table(p))
        template = read_discon_in(self.template)
        unknown = sorted(set(self.changes) - set(template))
        if unknown:
            raise ValueError(f"no entry {unknown[0]!r} in {self.template!r}")

    def __call__(self, directory, dt=None):
        return _write(self.turbine, self._values, self._table,
                      os.path.join(os.fspath(directory), "DISCON.IN"),
                      self.template, dt, self.changes)

    def __repr__(self):
        return f"DisconInWriter({self.turbine.name!r})"


def rosco_envelope_control(turbine, infile=None, params=None, write=None,
                           **changes):
    """The controller ``"rosco"`` of the envelope runs: ROSCO's compiled
    controller with ROSCO's own DISCON.IN where one fits the turbine
    (:func:`windctl.control.discon.rosco_control`), else with the one
    windctl writes from its baseline design (:func:`write_discon_in`, in
    a scratch directory per run).

    Parameters
    ----------
    turbine : TurbineParams or str
    infile : str or path-like, optional
        A DISCON.IN to use as it is (:func:`rosco_control`).
    params : BaselineParams, optional
        The tuning of the written file (implies ``write=True``).
    write : bool, optional
        True: windctl's file even where ROSCO ships one; False: ROSCO's
        only; default None: ROSCO's if one fits (and `params` is None),
        else windctl's.
    **changes
        Entries replaced in the file (``LoggingLevel`` is 0 unless given).

    Returns
    -------
    control : DisconControl

    Raises
    ------
    ModuleNotFoundError
        If ``rosco`` is not installed.
    ValueError
        If `infile` comes with `params` or ``write=True``, or with
        ``write=False`` no DISCON.IN of ROSCO's fits the turbine.

    Examples
    --------
    >>> rosco_envelope_control("paper-600kw").writer    # doctest: +SKIP
    DisconInWriter('paper-600kw')
    """
    p = load_turbine(turbine)
    if infile is not None:
        if params is not None or write:
            raise ValueError("infile is used as it is: params and "
                             "write=True apply to windctl's own DISCON.IN")
        return rosco_control(p, infile=infile, **changes)
    if params is not None:
        if write is False:
            raise ValueError("params tune windctl's own DISCON.IN: not "
                             "with write=False")
        write = True
    if write is None:
        try:
            rosco_example_for(p)
            write = False
        except ValueError:
            write = True
    if not write:
        return rosco_control(p, **changes)
    changes.setdefault("LoggingLevel", 0)
    return DisconControl(p, rosco_library_path(),
                         writer=DisconInWriter(p, params, changes=changes))


def turbine_file_from_discon_in(infile, path, name=None, pitch_max=30.0,
                                v_cut_in=3.0, v_cut_out=25.0):
    """Write a windctl turbine file (TOML) from a ROSCO ``DISCON.IN`` and
    the Cp table it names: the way back of :func:`write_discon_in`.

    The file's entries, on the rotor shaft in SI (pitch in degrees):
    ``WE_BladeRadius``, ``WE_Jtot`` (rotor inertia), ``WE_GearboxRatio``
    N, ``VS_RtPwr``, ``PC_RefSpd`` / N (ω_rated), ``VS_MinOMSpd`` / N,
    ``VS_MaxTq`` N, ``VS_MaxRat`` N, ``PC_MaxRat`` (deg/s), ``WE_RhoAir``,
    ``VS_GenEff``; ``PerfFileName`` is the Cp table (an absolute path).
    A DISCON.IN has no envelope nor pitch range: they are the arguments.

    Parameters
    ----------
    infile : str or os.PathLike
        The DISCON.IN.
    path : str or os.PathLike
        The ``.toml`` file to write.
    name : str, optional
        The turbine's name (default: the file's stem).
    pitch_max, v_cut_in, v_cut_out : float
        Largest pitch (deg) and the operating envelope (m/s); default 30,
        3 and 25 (the largest pitch of ROSCO's Cp tables, IEC's usual
        envelope).

    Returns
    -------
    path : str
        The file written (load it with
        :func:`windctl.model.turbine.load_turbine`).

    Raises
    ------
    ValueError
        If the DISCON.IN lacks one of the entries above.
    """
    infile = os.fspath(infile)
    v = read_discon_in(infile)
    keys = ("PerfFileName", "WE_BladeRadius", "WE_Jtot", "WE_GearboxRatio",
            "VS_RtPwr", "PC_RefSpd", "VS_MinOMSpd", "VS_MaxTq", "VS_MaxRat",
            "PC_MaxRat", "WE_RhoAir", "VS_GenEff")
    missing = [k for k in keys if k not in v]
    if missing:
        raise ValueError(f"DISCON.IN {infile!r} has no {missing[0]} (a "
                         "turbine file needs " + ", ".join(keys) + ")")
    n = float(v["WE_GearboxRatio"])
    table = os.path.normpath(os.path.join(os.path.dirname(
        os.path.abspath(infile)), v["PerfFileName"]))
    lines = ([f'name = "{name}"'] if name else []) + [
        f'cp_table = "{table}"'.replace("\\", "/"),
        f"radius = {v['WE_BladeRadius']}", f"rotor_inertia = {v['WE_Jtot']}",
        f"gearbox_ratio = {n}", f"power_rated = {v['VS_RtPwr']}",
        f"omega_rated = {v['PC_RefSpd'] / n}",
        f"omega_min = {v['VS_MinOMSpd'] / n}",
        f"torque_max = {v['VS_MaxTq'] * n}",
        f"torque_rate_max = {v['VS_MaxRat'] * n}",
        f"pitch_rate_max = {math.degrees(v['PC_MaxRat'])}",
        "pitch_min = 0.0", f"pitch_max = {float(pitch_max)}",
        f"v_cut_in = {float(v_cut_in)}", f"v_cut_out = {float(v_cut_out)}",
        f"rho = {v['WE_RhoAir']}",
        f"generator_efficiency = {v['VS_GenEff'] / 100}", ""]
    path = os.fspath(path)
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines))
    return path
