"""The structural degrees of freedom of a turbine: their names, states,
signals and parameters.

A turbine (:class:`windctl.model.turbine.TurbineParams`) is one rigid mass
by default; its ``structure`` adds the drivetrain torsion, the tower's
first fore-aft mode, or both (:data:`STRUCTURES`), with the parameters of
a :class:`StructureParams`.  The dynamics are written once in
:mod:`windctl.kernels` (:func:`~windctl.kernels.struct_rates`,
:func:`~windctl.kernels.struct_step`).

Drivetrain frequency of NREL 5MW: the free–free two-mass model of its rigid
rotor (J_r = 38.68e6 kg·m²) and generator (N² J_g = 5.03e6 kg·m²) on the
report's shaft (k = 867.6e6 N·m/rad) has its torsion mode at
√(k (J_r + J_g')/(J_r J_g'))/2π = 2.22 Hz, where the report's full-system
drivetrain frequency is 0.62 Hz (NREL/TP-500-38060, Table 9-1): there the
blades' edgewise flexibility is in series with the shaft (the rotor's
inertia is mostly in the blades, which twist edgewise against the hub), so
the effective torsional stiffness is far lower.  A rigid-blade model
reproducing 0.62 Hz needs k_eff = (2π 0.62)² J_r J_g'/(J_r + J_g')
≈ 6.8e7 N·m/rad; windctl keeps the report's shaft values (its shaft load
is the shaft's) and does not offer that option.
"""

import math
from dataclasses import dataclass

from .. import kernels
from .._checks import check_positive, check_choice

__all__ = ["StructureParams", "STRUCTURES", "STRUCTURE_CODES",
           "STRUCTURE_UNITS", "PITCH_ACTUATORS",
           "structure_states", "structure_signals"]

#: The turbine's structural degrees of freedom (:attr:`TurbineParams.structure`):
#: the one rigid mass (default), the drivetrain torsion, the tower's first
#: fore-aft mode, or both.
STRUCTURES = ("rigid", "drivetrain", "tower", "full")
#: The ``kernels.SP_CODE`` of each structure.
STRUCTURE_CODES = {"rigid": 0, "drivetrain": kernels.SP_DRIVETRAIN,
                    "tower": kernels.SP_TOWER,
                    "full": kernels.SP_DRIVETRAIN | kernels.SP_TOWER}
#: The pitch actuator (:attr:`TurbineParams.pitch_actuator`): ``"ideal"``
#: (default: the rotor sees the command) or ``"second-order"``
#: (β̈ = ω_n² (β_cmd − β) − 2 ζ ω_n β̇ inside the angle and rate limits,
#: :func:`windctl.kernels.struct_rates`,
#: :func:`windctl.kernels.pitch_saturate`).
PITCH_ACTUATORS = ("ideal", "second-order")
_STATES = {"rigid": ("omega",),
           "drivetrain": ("omega", "omega_g", "twist"),
           "tower": ("omega", "x_top", "xd_top"),
           "full": ("omega", "omega_g", "twist", "x_top", "xd_top")}
_PITCH_STATES = ("beta", "beta_rate")
_PITCH_SIGNALS = ("beta_cmd", "beta_rate")
_TOWER_SIGNALS = ("omega_g", "T_lss", "x_top", "xd_top", "xdd_top",
                  "thrust", "M_tower_base")
_SIGNALS = {"rigid": (), "drivetrain": ("omega_g", "T_lss"),
            "tower": _TOWER_SIGNALS, "full": _TOWER_SIGNALS}


#: The unit of each structural signal (:func:`structure_signals`) and
#: state: ``omega_g`` is the generator speed referred to the low-speed
#: shaft (ω_g,HSS / N).
STRUCTURE_UNITS = {"omega_g": "rad/s", "twist": "rad", "T_lss": "N*m",
                   "x_top": "m", "xd_top": "m/s", "xdd_top": "m/s^2",
                   "thrust": "N", "M_tower_base": "N*m",
                   "beta_cmd": "deg", "beta_rate": "deg/s"}


def structure_states(structure, pitch_actuator="ideal"):
    """The state names of the turbine block with `structure`
    (:data:`STRUCTURES`): ``omega`` (rad/s); with the drivetrain
    ``omega_g`` (generator speed on the low-speed shaft, rad/s) and
    ``twist`` (shaft twist θ, rad); with the tower ``x_top`` (m),
    ``xd_top`` (m/s); with the second-order `pitch_actuator`
    (:data:`PITCH_ACTUATORS`) ``beta`` (deg) and ``beta_rate`` (deg/s).

    Examples
    --------
    >>> structure_states("full")
    ('omega', 'omega_g', 'twist', 'x_top', 'xd_top')
    >>> structure_states("rigid", "second-order")
    ('omega', 'beta', 'beta_rate')
    """
    states = _STATES[check_choice("structure", structure, STRUCTURES)]
    if check_choice("pitch_actuator", pitch_actuator,
                    PITCH_ACTUATORS) == "second-order":
        states += _PITCH_STATES
    return states


def structure_signals(structure, pitch_actuator="ideal"):
    """A loop's signals beyond its rigid ones with `structure`: none
    (rigid); ``omega_g`` (rad/s, on the low-speed shaft), ``T_lss`` (N·m)
    with the drivetrain; and with the tower ``x_top`` (m), ``xd_top``
    (m/s), ``xdd_top`` (m/s²), ``thrust`` (N), ``M_tower_base`` (N·m) as
    well; with the second-order `pitch_actuator` the controller's command
    ``beta_cmd`` (deg) and the actuator's rate ``beta_rate`` (deg/s)
    (``beta`` is then the actuator's angle, the one the rotor sees).

    Examples
    --------
    >>> structure_signals("drivetrain")
    ('omega_g', 'T_lss')
    >>> structure_signals("rigid", "second-order")
    ('beta_cmd', 'beta_rate')
    """
    signals = _SIGNALS[check_choice("structure", structure, STRUCTURES)]
    if check_choice("pitch_actuator", pitch_actuator,
                    PITCH_ACTUATORS) == "second-order":
        signals += _PITCH_SIGNALS
    return signals


@dataclass(frozen=True)
class StructureParams:
    """The structural parameters of a turbine (SI units), each optional:
    a structure needs only its own (:attr:`TurbineParams.structure`).

    Parameters
    ----------
    shaft_stiffness : float or None
        Drivetrain torsional stiffness k on the low-speed shaft (N·m/rad).
    shaft_damping : float or None
        Drivetrain torsional damping c on the low-speed shaft
        (N·m·s/rad), > 0.
    tower_mass : float or None
        Modal mass m of the tower's first fore-aft mode (kg).
    tower_stiffness : float or None
        Modal stiffness k of that mode (N/m); or give `tower_frequency`.
    tower_frequency : float or None
        The mode's frequency f (Hz): sets k = m (2π f)² when
        `tower_stiffness` is None.
    tower_damping : float or None
        Modal damping c (N·s/m), ≥ 0 (0 is allowed with a warning: the
        mode then has only the aerodynamic damping); or give
        `tower_damping_ratio`.
    tower_damping_ratio : float or None
        Structural damping ratio ζ: sets c = 2 ζ √(k m) when
        `tower_damping` is None.
    hub_height : float or None
        Height H (m) of the thrust and of the lumped tower-top mass above
        the tower base: the tower-base fore-aft moment is
        M = H (F − m ẍ) = H (k x + c ẋ).
    pitch_omega_n : float or None
        Natural frequency ω_n of the second-order pitch actuator (rad/s),
        > 0 (:attr:`TurbineParams.pitch_actuator`).
    pitch_damping_ratio : float or None
        Its damping ratio ζ, > 0.

    Raises
    ------
    ValueError
        If a value is zero (but a tower damping), negative or not finite.

    Examples
    --------
    >>> s = StructureParams(tower_mass=4e5, tower_frequency=0.5)
    >>> round(s.tower_stiffness / 1e6, 3)       # m (2 pi f)^2, MN/m
    3.948
    """

    shaft_stiffness: float = None
    shaft_damping: float = None
    tower_mass: float = None
    tower_stiffness: float = None
    tower_frequency: float = None
    tower_damping: float = None
    tower_damping_ratio: float = None
    hub_height: float = None
    pitch_omega_n: float = None
    pitch_damping_ratio: float = None

    def __post_init__(self):
        for name in ("shaft_stiffness", "shaft_damping", "tower_mass",
                     "tower_stiffness", "tower_frequency", "hub_height",
                     "pitch_omega_n", "pitch_damping_ratio"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, check_positive(name, value))
        for name in ("tower_damping", "tower_damping_ratio"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, check_positive(
                    name, value, allow_zero=True))
        if self.tower_stiffness is None and self.tower_frequency is not None:
            if self.tower_mass is None:
                raise ValueError("tower_frequency needs tower_mass (k = m "
                                 "(2 pi f)^2)")
            object.__setattr__(self, "tower_stiffness", self.tower_mass * (
                2 * math.pi * self.tower_frequency) ** 2)
        elif self.tower_frequency is not None:
            raise ValueError("give tower_stiffness or tower_frequency, not "
                             "both")
        if self.tower_damping is None \
                and self.tower_damping_ratio is not None:
            if self.tower_mass is None or self.tower_stiffness is None:
                raise ValueError("tower_damping_ratio needs tower_mass and "
                                 "the tower's stiffness (c = 2 zeta "
                                 "sqrt(k m))")
            object.__setattr__(self, "tower_damping", 2 * (
                self.tower_damping_ratio
                * math.sqrt(self.tower_stiffness * self.tower_mass)))
        elif self.tower_damping_ratio is not None:
            raise ValueError("give tower_damping or tower_damping_ratio, "
                             "not both")
        object.__setattr__(self, "tower_frequency", None)
        object.__setattr__(self, "tower_damping_ratio", None)

    def missing(self, structure):
        """The names of the parameters that `structure` needs and that are
        not given (a tuple, empty when it can be built)."""
        need = ()
        if structure in ("drivetrain", "full"):
            need += ("shaft_stiffness", "shaft_damping")
        if structure in ("tower", "full"):
            need += ("tower_mass", "tower_stiffness", "tower_damping",
                     "hub_height")
        return tuple(n for n in need if getattr(self, n) is None)

    def missing_pitch(self, pitch_actuator):
        """The names of the parameters that `pitch_actuator`
        (:data:`PITCH_ACTUATORS`) needs and that are not given."""
        need = ("pitch_omega_n", "pitch_damping_ratio") \
            if pitch_actuator == "second-order" else ()
        return tuple(n for n in need if getattr(self, n) is None)
