"""Turbine files (TOML): a user's turbine without code.

A turbine file names its Cp table (path relative to the file) and gives
the turbine's parameters, SI units on the rotor shaft and pitch in
degrees::

    name = "my-5mw"                  # optional, default: the file's stem
    cp_table = "Cp_Ct_Cq.my5mw.txt"  # ROSCO Cp_Ct_Cq text format
    radius = 63.0                    # m
    rotor_inertia = 38677040.6       # kg m^2, low-speed shaft
    power_rated = 5e6                # W, electrical
    omega_rated = 1.26711            # rad/s, rotor
    torque_max = 4598091.0           # N m, rotor shaft (= N x HSS torque)
    pitch_min = 0.0                  # deg, fine pitch
    pitch_max = 30.0                 # deg
    v_cut_in = 3.0                   # m/s
    v_cut_out = 25.0                 # m/s
    # optional: rho, generator_inertia (HSS), gearbox_ratio, damping,
    # generator_efficiency, omega_min, torque_rate_max (rotor shaft),
    # pitch_rate_max (deg/s), v_rated, overspeed_factor (the overspeed
    # safety limit / omega_rated, default TurbineParams's 1.2),
    # blade_edgewise_frequency (rad/s: the baseline's speed filter at a
    # quarter of it, as ROSCO's toolbox), structure
    # ("rigid", default, "drivetrain", "tower" or "full")

    [drivetrain]                     # optional section, low-speed shaft
    stiffness = 867637000.0          # N m/rad
    damping = 6215000.0              # N m s/rad

    [tower]                          # optional section, 1st fore-aft mode
    mass = 431901.3                  # kg, modal
    frequency = 0.324                # Hz (or stiffness, N/m)
    damping_ratio = 0.01             # - (or damping, N s/m)
    hub_height = 90.0                # m

    [pitch_actuator]                 # optional section, 2nd-order actuator
    model = "second-order"           # optional: "ideal" (default) or
                                     # "second-order" (the turbine's default)
    omega_n = 3.14                   # rad/s, natural frequency
    damping_ratio = 0.707            # -

The sections give :class:`windctl.model.structure.StructureParams`
(``shaft_*``, ``tower_*``, ``hub_height``, ``pitch_*``); a structure needs
its own.  The ``[pitch_actuator]``'s ``model`` is the turbine's
:attr:`~windctl.model.turbine.TurbineParams.pitch_actuator` (without it
the actuator's parameters are kept for ``--pitch-actuator second-order``).

Unknown keys, missing keys and bad values are refused with a
``ValueError`` naming the file and the key.
"""

import os
from ..rotor.table import TableSurface
from ..structure import StructureParams

__all__ = ["read_turbine_file", "TURBINE_FILE_KEYS", "FILE_DEFAULTS",
           "SECTION_KEYS"]

_REQUIRED = ("cp_table", "radius", "rotor_inertia", "power_rated",
             "omega_rated", "torque_max", "pitch_min", "pitch_max",
             "v_cut_in", "v_cut_out")
#: Defaults of the optional keys of a turbine file.
FILE_DEFAULTS = {"rho": 1.225, "generator_inertia": 0.0,
                 "gearbox_ratio": 1.0, "damping": 0.0,
                 "generator_efficiency": 1.0, "omega_min": 0.0,
                 "torque_rate_max": float("inf"),
                 "pitch_rate_max": float("inf"), "v_rated": None}
# optional keys without a file default: TurbineParams's own applies
_OPTIONAL = ("overspeed_factor", "blade_edgewise_frequency")
_NUMERIC = _REQUIRED[1:] + tuple(FILE_DEFAULTS) + _OPTIONAL
#: Keys of the optional sections of a turbine file, and their
#: :class:`~windctl.model.structure.StructureParams` field.
SECTION_KEYS = {
    "drivetrain": {"stiffness": "shaft_stiffness",
                   "damping": "shaft_damping"},
    "tower": {"mass": "tower_mass", "stiffness": "tower_stiffness",
              "frequency": "tower_frequency", "damping": "tower_damping",
              "damping_ratio": "tower_damping_ratio",
              "hub_height": "hub_height"},
    "pitch_actuator": {"omega_n": "pitch_omega_n",
                       "damping_ratio": "pitch_damping_ratio"},
}
#: Keys a turbine file may hold.
TURBINE_FILE_KEYS = ("name", "cp_table", "structure") + _NUMERIC \
    + tuple(SECTION_KEYS)


def _toml():
    try:
        import tomllib
    except ModuleNotFoundError:          # Python 3.10
        try:
            import tomli as tomllib
        except ModuleNotFoundError:
            raise ImportError("reading turbine files on Python 3.10 needs "
                              "tomli: pip install tomli") from None
    return tomllib


def read_turbine_file(path):
    """Read a turbine from a TOML file.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.toml`` file.

    Returns
    -------
    kwargs : dict
        The keyword arguments of :class:`windctl.model.turbine.TurbineParams`
        (``inertia`` = ``rotor_inertia`` + N² ``generator_inertia``), with a
        :class:`windctl.model.rotor.TableSurface` of the named table and
        the turbine's ``name`` (default: the file's stem).

    Raises
    ------
    ValueError
        If the file cannot be read or is not valid TOML, a key is unknown
        or missing, a value has the wrong type or is out of range (the
        message names the file and the key), or the Cp table is malformed
        (:class:`windctl.model.rotor.RotorTableError`).
    """
    tomllib = _toml()
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except OSError as err:
        raise ValueError(f"{path}: cannot read the turbine file "
                         f"({err.strerror})") from None
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"{path}: not valid TOML ({err})") from None
    unknown = sorted(set(data) - set(TURBINE_FILE_KEYS))
    if unknown:
        raise ValueError(f"{path}: unknown key {unknown[0]!r}; allowed: "
                         + ", ".join(TURBINE_FILE_KEYS))
    missing = [k for k in _REQUIRED if k not in data]
    if missing:
        raise ValueError(f"{path}: missing key {missing[0]!r} (required: "
                         + ", ".join(_REQUIRED) + ")")
    for key in _NUMERIC:
        if key in data and (isinstance(data[key], bool) or not isinstance(
                data[key], (int, float))):
            raise ValueError(f"{path}: {key} must be a number, got "
                             f"{data[key]!r}")
    structural = {}
    pitch_actuator = "ideal"
    for section, keys in SECTION_KEYS.items():
        if section not in data:
            continue
        values = data.pop(section)
        if not isinstance(values, dict):
            raise ValueError(f"{path}: {section} must be a section "
                             f"([{section}]), got {values!r}")
        if section == "pitch_actuator":
            values = dict(values)
            pitch_actuator = values.pop("model", "ideal")
        for key, value in values.items():
            if key not in keys:
                raise ValueError(
                    f"{path}: unknown key {key!r} in [{section}]; allowed: "
                    + ", ".join(keys))
            if isinstance(value, bool) or not isinstance(value,
                                                         (int, float)):
                raise ValueError(f"{path}: [{section}] {key} must be a "
                                 f"number, got {value!r}")
            structural[keys[key]] = float(value)
    structure = data.pop("structure", "rigid")
    try:
        structural = StructureParams(**structural) if structural else None
    except ValueError as err:
        raise ValueError(f"{path}: {err}") from None
    for key in ("name", "cp_table"):
        if key in data and (not isinstance(data[key], str)
                            or not data[key]):
            raise ValueError(f"{path}: {key} must be a non-empty string, "
                             f"got {data[key]!r}")
    table = os.path.join(os.path.dirname(os.path.abspath(path)),
                         data.pop("cp_table"))
    name = data.pop("name", os.path.splitext(os.path.basename(path))[0])
    kwargs = dict(FILE_DEFAULTS)
    kwargs.update({k: float(v) for k, v in data.items()})
    j_r = kwargs.pop("rotor_inertia")
    if not j_r > 0:
        raise ValueError(f"{path}: rotor_inertia must be > 0, got {j_r!r}")
    j_g = kwargs["generator_inertia"]
    if not j_g >= 0:
        raise ValueError(f"{path}: generator_inertia must be >= 0, got "
                         f"{j_g!r}")
    kwargs["inertia"] = j_r + kwargs["gearbox_ratio"] ** 2 * j_g
    kwargs.update(name=name, rotor=TableSurface(table))
    kwargs.update(structure=structure, structural=structural,
                  pitch_actuator=pitch_actuator)
    return kwargs
