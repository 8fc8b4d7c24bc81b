"""The one-mass turbine model of Section II as a python-control block.

    J_t dω/dt = T_t(ω, V, β) − K_t ω − T_g

with T_t the aerodynamic torque of :mod:`windctl.model.aero`, T_g the generator
torque referred to the low-speed (rotor) shaft, and the gearbox folded into
J_t and K_t (``docs/units.md``: the shaft conventions).

:func:`turbine_system` returns a :class:`control.NonlinearIOSystem` with

========  =======  ==================================================
signal    unit     meaning
========  =======  ==================================================
``v``     m/s      wind speed (input)
``Tg``    N·m      generator torque applied on the rotor shaft (input)
``beta``  deg      blade pitch angle (input)
``omega`` rad/s    rotor speed (state and output)
``Pe``    W        electrical power η T_g ω (output; η = 1 by default)
``Pt``    W        aerodynamic power (output)
``Tt``    N·m      aerodynamic torque (output)
``lambda`` –       tip-speed ratio R ω / V (output)
========  =======  ==================================================

The block functions :func:`turbine_rhs`, :func:`turbine_outputs` and
:func:`turbine_step` (signature ``(t, x, u, turbine)``) check the model's
domain and call the kernels of :mod:`windctl.kernels`, which the fast
engine (:mod:`windctl.sim.fast`) calls too.

The model's domain: ω in (0, ω_max] (:attr:`TurbineParams.omega_limit`),
V > 0, β >= :data:`windctl.model.aero.BETA_MIN` (−0.5°), T_g finite.  T_g may
be negative (motoring); a run that motoring torque drives past ω_max
stops with a :class:`~windctl.ModelDomainError` instead of producing
absurd numbers.  The
parameters are bound to the block when it is built: python-control's
``params`` dictionary is not used, so that blocks never share parameters
through :func:`control.interconnect` (which merges every block's params).
"""

import functools
import math
import os
import warnings
from dataclasses import dataclass, field

import numpy as np
import control as ct

from .. import kernels
from .._checks import (check_finite, check_positive, check_choice,
                       check_mode_resolved, ModelDomainError)
from .aero import CpCoefficients, BETA_MIN, tip_speed_ratio
from .rotor import AnalyticSurface, is_rotor_surface
from .structure import (StructureParams, STRUCTURES, STRUCTURE_CODES,
                        PITCH_ACTUATORS,
                        structure_states, structure_signals)
from .turbines import PRESETS, preset, read_turbine_file

__all__ = ["TurbineParams", "load_turbine", "turbine_system", "turbine_rhs",
           "aero_state", "domain_error",
           "turbine_outputs", "turbine_step", "aero_power", "aero_torque",
           "structured_rhs", "structured_outputs", "structured_step",
           "steady_structure_state", "structure_kernel_state",
           "structure_start",
           "TURBINE_INPUTS", "TURBINE_OUTPUTS", "OVERSPEED_FACTOR",
           "PAPER_PITCH_RATE_MAX", "PAPER_TORQUE_RATE_MAX",
           "OVERSPEED_TRIP_FACTOR"]

#: Pitch-rate limit (deg/s) of the paper's 600 kW turbine, which the
#: paper does not give: 10 deg/s, the rate of NREL 5MW's pitch system in
#: ROSCO's ``DISCON.IN`` (``PC_MaxRat`` = 0.1745 rad/s; NREL/TP-500-38060
#: Sec. 7 states 8 deg/s) and the rate ECN's control algorithms allow a
#: pitch system in emergency stops (4 deg/s in normal operation).  A
#: 21.65 m blade pitches no slower than a 63 m one, so the value is on the
#: generous side for a 600 kW machine.
PAPER_PITCH_RATE_MAX = 10.0

#: Generator-torque-rate limit (N·m/s, rotor shaft) of the paper's 600 kW
#: turbine, which the paper does not give: NREL 5MW's ratio in ROSCO's
#: ``DISCON.IN``, ``VS_MaxRat`` / ``VS_RtTq`` = 40,000 / 43,094 = 0.93 of
#: the rated torque per second (NREL/TP-500-38060: 15,000 N·m/s, 0.35 per
#: second), times this turbine's rated torque P_rated / ω_rated =
#: 130.4 kN·m: 121 kN·m/s, rounded to 120 kN·m/s.
PAPER_TORQUE_RATE_MAX = 120e3

#: Default overspeed bound ω_max as a multiple of ω_rated (see
#: :class:`TurbineParams`).
OVERSPEED_FACTOR = 2.0

#: Default overspeed *safety* limit as a multiple of ω_rated (see
#: :attr:`TurbineParams.overspeed_factor`): ROSCO's (2.10) default
#: generator-speed shutdown threshold ``SD_MaxGenSpd``, 1.2 × the highest
#: scheduled generator speed, "20 % above rated"
#: (``rosco.toolbox.utilities.DISCON_dict``).  A convention of a reference
#: controller, not a number of a standard: IEC 61400-1 leaves the
#: protection system's activation speed to the design.
OVERSPEED_TRIP_FACTOR = 1.2

TURBINE_INPUTS = ("v", "Tg", "beta")
TURBINE_OUTPUTS = ("omega", "Pe", "Pt", "Tt", "lambda")

@dataclass(frozen=True)
class TurbineParams:
    """Parameters of the one-mass turbine (SI units, pitch in degrees).

    Defaults are the paper's 600 kW turbine (Table I).

    Parameters
    ----------
    inertia : float
        Combined inertia J_t on the rotor shaft (kg·m²), default 3.89e5.
    damping : float
        Damping K_t (N·m·s/rad), default 400.
    rho : float
        Air density (kg/m³), default 1.29.
    radius : float
        Blade radius R (m), default 21.65.
    torque_max : float
        Maximum generator torque (N·m), default 162e3.
    power_rated : float
        Rated electrical power P_rated (W), default 600e3.
    omega_rated : float
        Rated rotor speed (rad/s), the speed reference above rated wind.
        The paper does not state it; the default 4.6 rad/s is the value
        that its text fits (β ≈ 21° at 16 m/s, ≈ 29° at 20 m/s,
        T_g ≈ 130 kN·m).
    pitch_min, pitch_max : float
        Pitch range (deg), default 0 and 45; pitch_min >= −0.5
        (:data:`windctl.model.aero.BETA_MIN`, the Cp surface's physical domain).
    cp : CpCoefficients
        The coefficients of the analytic Cp(λ, β) surface (Table II),
        used when `rotor` is None.
    omega_max : float or None
        Overspeed bound (rad/s) of the model's domain: a simulation that
        reaches ω > ω_max stops with a ModelDomainError.  Default None:
        :data:`OVERSPEED_FACTOR` × ω_rated (9.2 rad/s), twice the highest
        speed the loops aim at, and below the free-wheeling speed
        λ₀ V / R (λ₀ = 15.24, where Cp(λ, 0°) = 0) at every wind above
        13.1 m/s — so a run that motoring torque (T_g < 0, allowed) or a
        lost torque drives away stops, instead of reaching ω = 5e3 rad/s
        with P_e = −5e11 W.  Must exceed ω_rated.
    rotor : RotorSurface or None
        Another rotor surface (:mod:`windctl.model.rotor`), e.g. a
        :class:`~windctl.model.rotor.TableSurface`; default None: the analytic
        surface of `cp` (an :class:`~windctl.model.rotor.AnalyticSurface` given
        here is stored as its coefficients).  A table is evaluated in the
        simulations by its bicubic patches (``hermite_patches()``), and
        its λ and β ranges are the model's domain.
    generator_efficiency : float
        η in (0, 1]: the electrical power is P_e = η T_g ω (default 1, the
        paper's P_e = T_g ω).
    gearbox_ratio : float
        N = ω_g / ω ≥ 1 (default 1).  Signals stay on the rotor shaft;
        :meth:`to_generator_speed` and friends convert.
    omega_min : float
        Minimum rotor speed (rad/s) of region 1.5, default 0 (none).
    torque_rate_max : float
        Largest generator-torque rate on the rotor shaft (N·m/s), > 0 or
        inf (none).  Default :data:`PAPER_TORQUE_RATE_MAX` (120 kN·m/s),
        the value of the paper turbine's class of machine (the paper gives
        none).  Enforced by the envelope controllers, and by the paper's
        controllers in the ``"realisable"`` actuator reading
        (:attr:`windctl.studies.scenarios.ScenarioOptions.actuators`).
    pitch_rate_max : float
        Largest pitch rate (deg/s), > 0 or inf (none).  Default
        :data:`PAPER_PITCH_RATE_MAX` (10 deg/s), the value of the paper
        turbine's class of machine; enforced as `torque_rate_max`.
    v_cut_in, v_cut_out : float
        Cut-in and cut-out wind speeds (m/s), default 4 and 24 (the
        ``paper-600kw`` preset; the paper gives none).
    name : str
        The turbine's name, default ``"paper-600kw"`` (not compared: two
        turbines with the same parameters are equal).
    generator_inertia : float
        The generator's inertia J_g on the high-speed shaft (kg·m²),
        default 0: the part N² J_g of `inertia` that sits on the generator
        side (:attr:`rotor_inertia` is the rest).
    v_rated : float or None
        The published rated wind speed (m/s): the steady state computes
        its own (:func:`windctl.model.steady.rated_wind_speed`); the
        baseline's ROSCO grids use this one, as ROSCO's toolbox does.
    blade_edgewise_frequency : float or None
        The blades' first edgewise natural frequency (rad/s), or None (not
        stated).  The baseline's generator-speed filter is set at a
        quarter of it, as ROSCO's toolbox sets ``F_LPFCornerFreq``.
    overspeed_factor : float
        The overspeed safety limit :attr:`omega_overspeed` as a multiple
        of ω_rated, default :data:`OVERSPEED_TRIP_FACTOR` (1.2, ROSCO's
        shutdown threshold).  Unlike `omega_max`, it does not stop a run:
        a run above it is a safety event, counted by
        :func:`windctl.analysis.metrics.overspeed_metrics`.  Must be > 1
        and leave the limit <= :attr:`omega_limit`.
    structure : str
        The structural degrees of freedom (:data:`STRUCTURES`): default
        ``"rigid"``, the one-mass model above; ``"drivetrain"``: the
        rotor (J_r = :attr:`rotor_inertia`, with K_t) and the generator
        (N² J_g) joined by the shaft's stiffness and damping; ``"tower"``:
        the tower's first fore-aft mode, driven by the thrust
        ½ ρ π R² C_t V_rel² (C_t from the rotor table) with the relative
        wind V_rel = V − ẋ in the thrust and the torque alike;
        ``"full"``: both.  The controllers then measure the generator
        speed ω_g (on the low-speed shaft), as a real turbine's.
    structural : StructureParams or None
        The structural parameters (default None: none given); a structure
        other than rigid needs its own.
    pitch_actuator : str
        The pitch actuator (:data:`PITCH_ACTUATORS`): default ``"ideal"``,
        the rotor sees the pitch command; ``"second-order"``:
        β̈ = ω_n² (β_cmd − β) − 2 ζ ω_n β̇ (ω_n, ζ: the `structural`
        ``pitch_omega_n``, ``pitch_damping_ratio``), its state projected
        after each RK4 step onto |β̇| <= `pitch_rate_max` and β in
        [`pitch_min`, `pitch_max`], a rate out of a stop set to 0
        (:func:`windctl.kernels.pitch_saturate`).  The loops' ``beta`` is
        then the actuator's angle, ``beta_cmd`` the controller's command.

    Generator-side helpers: the gearbox maps ω_g = N ω and T_g,hss = T_g/N
    (:meth:`to_generator_speed`, :meth:`to_rotor_speed`,
    :meth:`to_generator_torque`, :meth:`to_rotor_torque`).
    :func:`load_turbine` gives the presets and turbine files.

    Raises
    ------
    ValueError
        If a parameter is not finite and positive, the pitch range is
        empty or leaves the surface's domain (below −0.5° for the analytic
        surface), omega_max <= omega_rated, overspeed_factor <= 1 or
        above omega_limit / omega_rated, or the structure or the pitch
        actuator lacks its parameters (the tower: a Ct table).
    TypeError
        If `rotor` is not a rotor surface the kernels can evaluate.

    Examples
    --------
    >>> p = windctl.TurbineParams(inertia=4e5)
    >>> p.radius
    21.65
    """

    inertia: float = 3.89e5
    damping: float = 400.0
    rho: float = 1.29
    radius: float = 21.65
    torque_max: float = 162e3
    power_rated: float = 600e3
    omega_rated: float = 4.6
    pitch_min: float = 0.0
    pitch_max: float = 45.0
    cp: CpCoefficients = field(default_factory=CpCoefficients)
    omega_max: float = None
    rotor: object = None
    generator_efficiency: float = 1.0
    gearbox_ratio: float = 1.0
    omega_min: float = 0.0
    torque_rate_max: float = PAPER_TORQUE_RATE_MAX
    pitch_rate_max: float = PAPER_PITCH_RATE_MAX
    v_cut_in: float = 4.0
    v_cut_out: float = 24.0
    name: str = field(default="paper-600kw", compare=False)
    generator_inertia: float = 0.0
    v_rated: float = None
    blade_edgewise_frequency: float = None
    overspeed_factor: float = OVERSPEED_TRIP_FACTOR
    structure: str = "rigid"
    structural: StructureParams = None
    pitch_actuator: str = "ideal"

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name must be a non-empty string, got "
                             f"{self.name!r}")
        if isinstance(self.rotor, AnalyticSurface):
            object.__setattr__(self, "cp", self.rotor.coeffs)
            object.__setattr__(self, "rotor", None)
        if self.rotor is not None and not (
                is_rotor_surface(self.rotor)
                and hasattr(self.rotor, "hermite_patches")):
            raise TypeError(
                "rotor must be None, an AnalyticSurface or a rotor surface "
                "with hermite_patches() (e.g. windctl.model.rotor.TableSurface), "
                f"got {type(self.rotor).__name__}")
        for name in ("inertia", "rho", "radius", "torque_max",
                     "power_rated", "omega_rated"):
            object.__setattr__(self, name,
                               check_positive(name, getattr(self, name)))
        object.__setattr__(self, "damping", check_positive(
            "damping", self.damping, allow_zero=True))
        for name in ("generator_efficiency", "gearbox_ratio", "v_cut_in",
                     "v_cut_out", "torque_rate_max", "pitch_rate_max"):
            value = getattr(self, name)
            if not (isinstance(value, float) and value == np.inf):
                value = check_positive(name, value)
            object.__setattr__(self, name, float(value))
        object.__setattr__(self, "omega_min", check_positive(
            "omega_min", self.omega_min, allow_zero=True))
        object.__setattr__(self, "generator_inertia", check_positive(
            "generator_inertia", self.generator_inertia, allow_zero=True))
        for name in ("v_rated", "blade_edgewise_frequency"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name,
                                   check_positive(name, getattr(self, name)))
        if self.generator_efficiency > 1:
            raise ValueError(f"generator_efficiency must be in (0, 1], got "
                             f"{self.generator_efficiency!r}")
        if self.gearbox_ratio < 1:
            raise ValueError(f"gearbox_ratio must be >= 1, got "
                             f"{self.gearbox_ratio!r}")
        if self.gearbox_ratio ** 2 * self.generator_inertia >= self.inertia:
            raise ValueError(
                f"the generator's inertia N^2 J_g = "
                f"{self.gearbox_ratio ** 2 * self.generator_inertia:g} "
                f"kg*m^2 must be < inertia ({self.inertia:g} kg*m^2)")
        if self.omega_min >= self.omega_rated:
            raise ValueError(f"omega_min ({self.omega_min!r}) must be < "
                             f"omega_rated ({self.omega_rated!r})")
        if self.v_cut_in >= self.v_cut_out:
            raise ValueError(f"v_cut_in ({self.v_cut_in!r}) must be < "
                             f"v_cut_out ({self.v_cut_out!r})")
        if self.rotor is None:
            b_lo, b_hi, rule = BETA_MIN, np.inf, (
                "the Cp surface's physical domain; it is singular at -1 "
                "deg")
        else:
            b_lo, b_hi = (float(b) for b in self.rotor.beta_range)
            rule = "the rotor surface's beta range"
        for name in ("pitch_min", "pitch_max"):
            value = getattr(self, name)
            if isinstance(value, (str, bool)):
                raise ValueError(f"{name} must be a number, got {value!r}")
            value = float(check_finite(name, value))
            if value < b_lo:
                raise ValueError(
                    f"{name} must be >= {b_lo:g} deg ({rule}), got "
                    f"{value!r}")
            if value > b_hi:
                raise ValueError(
                    f"{name} must be <= {b_hi:g} deg ({rule}), got "
                    f"{value!r}")
            object.__setattr__(self, name, value)
        if self.pitch_min >= self.pitch_max:
            raise ValueError(
                f"pitch_min ({self.pitch_min}) must be < pitch_max "
                f"({self.pitch_max})")
        if not isinstance(self.cp, CpCoefficients):
            raise TypeError("cp must be a CpCoefficients")
        if self.omega_max is not None:
            w = check_positive("omega_max", self.omega_max)
            if w <= self.omega_rated:
                raise ValueError(f"omega_max ({w!r}) must be > omega_rated "
                                 f"({self.omega_rated!r})")
            object.__setattr__(self, "omega_max", w)
        k = check_positive("overspeed_factor", self.overspeed_factor)
        if k <= 1.0 or k * self.omega_rated > self.omega_limit * (1 + 1e-12):
            raise ValueError(
                f"overspeed_factor ({k!r}) must be > 1 and at most "
                f"omega_limit / omega_rated = "
                f"{self.omega_limit / self.omega_rated:g} (the safety limit "
                "lies inside the model's domain)")
        object.__setattr__(self, "overspeed_factor", float(k))
        # the float arrays of the kernels (not fields: no repr, no eq)
        if self.rotor is None:
            lam_lo, lam_hi = 0.0, np.inf
            kind, coeffs = kernels.CP_ANALYTIC, self.cp.as_array()
        else:
            lam_lo, lam_hi = (float(x) for x in self.rotor.lambda_range)
            kind, coeffs = kernels.CP_TABLE, _packed(self.rotor)
        object.__setattr__(self, "_kernel_params", np.array(
            [self.inertia, self.damping, self.rho, self.radius, b_lo,
             self.omega_limit, lam_lo, lam_hi, b_hi,
             self.generator_efficiency]))
        object.__setattr__(self, "_cp_kind", kind)
        object.__setattr__(self, "_cp_coeffs", coeffs)
        self._check_structure()

    @property
    def structured(self):
        """True when the turbine block carries more than the rigid ω: a
        structure other than rigid or the second-order pitch actuator."""
        return self.structure != "rigid" \
            or self.pitch_actuator != "ideal"

    def _check_structure(self):
        check_choice("structure", self.structure, STRUCTURES)
        check_choice("pitch_actuator", self.pitch_actuator, PITCH_ACTUATORS)
        if self.structural is not None and not isinstance(
                self.structural, StructureParams):
            raise TypeError("structural must be a StructureParams or None, "
                            f"got {type(self.structural).__name__}")
        sp = np.zeros(kernels.SP_SIZE)
        ct_coeffs = np.zeros(2)
        s = self.structural
        if self.structure in ("tower", "full") and (
                self.rotor is None or not hasattr(self.rotor, "ct")):
            raise ValueError(
                f"structure {self.structure!r}: a Ct table missing where "
                "thrust is needed (the tower's thrust 1/2 rho pi R^2 Ct "
                "V^2 needs a rotor table with Ct; this turbine has the "
                "analytic Cp surface)")
        if self.structure != "rigid":
            missing = (StructureParams() if s is None else s).missing(
                self.structure)
            if missing:
                raise ValueError(
                    f"structure {self.structure!r} needs the structural "
                    f"parameters {', '.join(missing)} (TurbineParams."
                    "structural, or the turbine file's [drivetrain] and "
                    "[tower] sections)")
            if self.structure in ("tower", "full"):
                if s.tower_damping == 0:
                    warnings.warn(
                        f"turbine {self.name!r}: tower_damping = 0, the "
                        "tower mode has only its aerodynamic damping",
                        stacklevel=4)
                ct_coeffs = _packed(self.rotor, "ct")
            if self.structure in ("drivetrain", "full") \
                    and self.generator_inertia == 0:
                raise ValueError(
                    f"structure {self.structure!r} needs generator_inertia "
                    "> 0 (the generator side of the shaft), got 0")
            sp[kernels.SP_CODE] = STRUCTURE_CODES[self.structure]
        if self.pitch_actuator != "ideal":
            missing = (StructureParams() if s is None else s).missing_pitch(
                self.pitch_actuator)
            if missing:
                raise ValueError(
                    f"pitch_actuator {self.pitch_actuator!r} needs "
                    f"{', '.join(missing)} (TurbineParams.structural, or "
                    "the turbine file's [pitch_actuator] section)")
            sp[kernels.SP_CODE] += kernels.SP_PITCH
        sp[kernels.SP_PMIN] = self.pitch_min
        sp[kernels.SP_PMAX] = self.pitch_max
        sp[kernels.SP_PRATE] = self.pitch_rate_max
        sp[kernels.SP_JR] = self.rotor_inertia
        sp[kernels.SP_JG] = self.gearbox_ratio ** 2 * self.generator_inertia
        if s is not None:
            for slot, name in ((kernels.SP_KS, "shaft_stiffness"),
                               (kernels.SP_CS, "shaft_damping"),
                               (kernels.SP_MT, "tower_mass"),
                               (kernels.SP_KT, "tower_stiffness"),
                               (kernels.SP_CT, "tower_damping"),
                               (kernels.SP_HUB, "hub_height"),
                               (kernels.SP_PWN, "pitch_omega_n"),
                               (kernels.SP_PZETA, "pitch_damping_ratio")):
                value = getattr(s, name)
                sp[slot] = math.nan if value is None else value
        sp.flags.writeable = False
        # read-only as the packed table: one type for the compiled kernels
        # (numba compiles a kernel again for a writable array)
        ct_coeffs.flags.writeable = False
        object.__setattr__(self, "_structure_params", sp)
        object.__setattr__(self, "_ct_coeffs", ct_coeffs)

    def __setstate__(self, state):
        # unpickled (in a process pool's worker): the packed arrays
        # read-only again, as built (pickle drops the flag, and numba
        # would compile every kernel again for writable arrays)
        for key in ("_cp_coeffs", "_structure_params", "_ct_coeffs"):
            if isinstance(state.get(key), np.ndarray):
                state[key].flags.writeable = False
        self.__dict__.update(state)

    def structure_params(self):
        """``(sp, ct_coeffs)``: the structure's arguments of the kernels
        (:data:`windctl.kernels.SP_FIELDS`; the packed Ct table, or a
        dummy without the tower)."""
        return self._structure_params, self._ct_coeffs

    def structural_frequencies(self):
        """The closed-form undamped frequencies (Hz) of the structure's
        modes, ``{name: f}``: the free–free two-mass drivetrain
        √(k (J_r + J_g')/(J_r J_g'))/2π with J_g' = N² J_g, and the tower
        √(k/m)/2π (no aerodynamics; :func:`windctl.model.linear.modes`
        gives the linearised modes with the aerodynamic damping), and the
        second-order pitch actuator's ω_n/2π (``"pitch actuator"``).

        Examples
        --------
        >>> import dataclasses
        >>> t = dataclasses.replace(load_turbine("nrel-5mw"), structure="full")
        >>> f = t.structural_frequencies()
        >>> round(f["drivetrain"], 3), round(f["tower"], 3)
        (2.223, 0.324)
        """
        out = {}
        s = self.structural
        if self.structure in ("drivetrain", "full"):
            jr = self.rotor_inertia
            jg = self.gearbox_ratio ** 2 * self.generator_inertia
            out["drivetrain"] = math.sqrt(
                s.shaft_stiffness * (jr + jg) / (jr * jg)) / (2 * math.pi)
        if self.structure in ("tower", "full"):
            out["tower"] = math.sqrt(s.tower_stiffness / s.tower_mass) \
                / (2 * math.pi)
        if self.pitch_actuator == "second-order":
            out["pitch actuator"] = s.pitch_omega_n / (2 * math.pi)
        return out

    def check_step(self, h):
        """Check that the integration step `h` (s) resolves every
        structural mode (:func:`windctl._checks.check_mode_resolved`)."""
        for mode, f in self.structural_frequencies().items():
            check_mode_resolved(mode, f, h)

    def check_wind(self, v, what="V"):
        """Return the wind speed `v` (m/s, a float) after checking it lies
        in the turbine's operating envelope [v_cut_in, v_cut_out].

        Check the *mean* winds a user asks for (a run's, a load case's, a
        tuning or operating point's), not every sample of a simulated
        wind, which may dip below cut-in or rise above cut-out.

        Parameters
        ----------
        v : float
        what : str
            The name of the wind speed for the message (``"wind_mean"``,
            ``"--wind"``).

        Raises
        ------
        ValueError
            If `v` is below cut-in or above cut-out; the message names the
            envelope.

        Examples
        --------
        >>> windctl.TurbineParams().check_wind(30)
        Traceback (most recent call last):
        ...
        ValueError: V = 30 m/s is above the turbine's cut-out 24 m/s (operating envelope [4, 24] m/s)
        """
        v = check_positive(what, v)
        lo, hi = self.v_cut_in, self.v_cut_out
        tol = 1e-9 * hi                  # a grid's end to round-off
        if lo - tol <= v <= hi + tol:
            return v
        side, bound = (("below", "cut-in"), lo) if v < lo \
            else (("above", "cut-out"), hi)
        raise ValueError(
            f"{what} = {v:g} m/s is {side[0]} the turbine's {side[1]} "
            f"{bound:g} m/s (operating envelope [{lo:g}, {hi:g}] m/s)")

    @property
    def omega_limit(self):
        """The overspeed bound in force (rad/s): ``omega_max`` or
        :data:`OVERSPEED_FACTOR` × ``omega_rated``."""
        return (OVERSPEED_FACTOR * self.omega_rated if self.omega_max is None
                else self.omega_max)

    @property
    def omega_overspeed(self):
        """The overspeed safety limit (rad/s): ``overspeed_factor`` ×
        ``omega_rated``.

        Examples
        --------
        >>> round(windctl.TurbineParams().omega_overspeed, 6)
        5.52
        """
        return self.overspeed_factor * self.omega_rated

    def kernel_params(self):
        """``(tp, cp_kind, cp_coeffs)``: the arguments of the turbine
        kernels of :mod:`windctl.kernels`."""
        return self._kernel_params, self._cp_kind, self._cp_coeffs

    @property
    def surface(self):
        """The rotor surface in force: `rotor`, or the
        :class:`~windctl.model.rotor.AnalyticSurface` of `cp`."""
        if self.rotor is not None:
            return self.rotor
        return AnalyticSurface(self.cp)

    @property
    def beta_limits(self):
        """The model's pitch domain (deg): the surface's β range (the
        analytic surface: [−0.5, inf))."""
        tp = self._kernel_params
        return float(tp[kernels.TP_BETA_MIN]), float(tp[kernels.TP_BETA_MAX])

    @property
    def torque_rated(self):
        """Generator torque at rated power and speed, P_rated/(η ω_rated)
        on the rotor shaft (N·m)."""
        return self.power_rated / (self.generator_efficiency
                                   * self.omega_rated)

    def to_generator_speed(self, omega):
        """Rotor speed (rad/s) → generator speed N ω (rad/s).

        Examples
        --------
        >>> p = windctl.TurbineParams(gearbox_ratio=97.0)
        >>> p.to_generator_speed(1.2671), p.to_rotor_speed(97.0)
        (122.9087, 1.0)
        """
        return self.gearbox_ratio * np.asarray(omega, dtype=float) \
            if np.ndim(omega) else self.gearbox_ratio * float(omega)

    def to_rotor_speed(self, omega_g):
        """Generator speed (rad/s) → rotor speed ω_g / N (rad/s)."""
        return np.asarray(omega_g, dtype=float) / self.gearbox_ratio \
            if np.ndim(omega_g) else float(omega_g) / self.gearbox_ratio

    def to_generator_torque(self, torque):
        """Torque on the rotor shaft (N·m) → on the generator shaft T/N."""
        return np.asarray(torque, dtype=float) / self.gearbox_ratio \
            if np.ndim(torque) else float(torque) / self.gearbox_ratio

    def to_rotor_torque(self, torque_g):
        """Torque on the generator shaft (N·m) → on the rotor shaft N T."""
        return self.gearbox_ratio * np.asarray(torque_g, dtype=float) \
            if np.ndim(torque_g) else self.gearbox_ratio * float(torque_g)

    @property
    def rotor_inertia(self):
        """The rotor's inertia on the low-speed shaft, J − N² J_g (kg·m²)."""
        return self.inertia - self.gearbox_ratio ** 2 * self.generator_inertia

    @property
    def swept_area(self):
        """Rotor swept area π R² (m²)."""
        return np.pi * self.radius ** 2


def _packed(rotor, key="cp"):
    """The packed bicubic patches of a tabulated surface's `key` (``"cp"``
    or ``"ct"``; computed once per surface object)."""
    attr = "_windctl_packed" if key == "cp" else f"_windctl_packed_{key}"
    packed = getattr(rotor, attr, None)
    if packed is None:
        packed = kernels.pack_table(*(rotor.hermite_patches() if key == "cp"
                                      else rotor.hermite_patches(key)))
        try:
            setattr(rotor, attr, packed)
        except AttributeError:           # frozen or slotted surface
            pass
    return packed


@functools.lru_cache(maxsize=None)
def _preset_turbine(name):
    return TurbineParams(**preset(name))


def load_turbine(turbine=None):
    """The turbine: a preset by name, from a TOML file, or as given.

    Parameters
    ----------
    turbine : TurbineParams or str or os.PathLike, optional
        A :class:`TurbineParams` (returned as is), a preset name
        (:data:`windctl.model.turbines.PRESETS`) or the path of a ``.toml``
        turbine file (:func:`windctl.model.turbines.read_turbine_file`);
        default None: the paper's turbine, ``TurbineParams()``.

    Returns
    -------
    turbine : TurbineParams

    Raises
    ------
    ValueError
        If `turbine` is neither a preset nor an existing ``.toml`` file, or
        the file is malformed (the message names the file).
    TypeError
        If `turbine` is of another type.

    Examples
    --------
    >>> load_turbine("nrel-5mw").gearbox_ratio
    97.0
    >>> load_turbine("nrel-6mw")
    Traceback (most recent call last):
    ...
    ValueError: unknown turbine 'nrel-6mw': not a preset ('paper-600kw', 'nrel-5mw') nor a .toml file
    """
    if turbine is None:
        return TurbineParams()
    if isinstance(turbine, TurbineParams):
        return turbine
    if not isinstance(turbine, (str, os.PathLike)):
        raise TypeError("turbine must be a TurbineParams, a preset name or a "
                        f".toml path, got {type(turbine).__name__}")
    if isinstance(turbine, str) and turbine in PRESETS:
        return _preset_turbine(turbine)
    path = os.fspath(turbine)
    if path.lower().endswith(".toml"):
        if not os.path.isfile(path):
            raise ValueError(f"turbine file {path!r} does not exist")
        try:
            return TurbineParams(**read_turbine_file(path))
        except (ValueError, TypeError) as err:
            if str(err).startswith(path):
                raise
            raise ValueError(f"{path}: {err}") from None
    raise ValueError(f"unknown turbine {path!r}: not a preset ("
                     + ", ".join(repr(p) for p in PRESETS)
                     + ") nor a .toml file")


_DOMAIN_RULES = {
    kernels.DOM_OMEGA: ("omega", "the rotor speed must be > 0 rad/s"),
    kernels.DOM_WIND: ("v", "the wind speed must be > 0 m/s"),
    kernels.DOM_PITCH: ("beta", f"the pitch must be >= {BETA_MIN} deg (the Cp "
                           "surface's physical domain)"),
    kernels.DOM_TORQUE: ("Tg", "the generator torque must be finite"),
}


def domain_error(code, t, value, turbine, block="turbine"):
    """The :class:`ModelDomainError` of a ``kernels.DOM_*`` code and the
    offending value (:func:`windctl.kernels.domain_value`)."""
    if code == kernels.DOM_OVERSPEED:
        return ModelDomainError(
            "omega", float(value), f"overspeed: the rotor speed must be <= "
            f"omega_max = {turbine.omega_limit:g} rad/s (TurbineParams."
            "omega_max)", t, block=block)
    if code == kernels.DOM_LAMBDA:
        lo, hi = turbine.rotor.lambda_range
        return ModelDomainError(
            "lambda", float(value) * turbine.radius,
            f"the rotor table covers lambda in [{lo:g}, {hi:g}]", t,
            block=block)
    if (code == kernels.DOM_PITCH and turbine.rotor is not None) \
            or code == kernels.DOM_PITCH_MAX:
        lo, hi = turbine.beta_limits
        return ModelDomainError(
            "beta", float(value), f"the rotor table covers beta in "
            f"[{lo:g}, {hi:g}] deg", t, block=block)
    signal, rule = _DOMAIN_RULES[code]
    return ModelDomainError(signal, float(value), rule, t, block=block)


def _check_signals(t, omega, v, tg, beta, turbine):
    """Domain checks for one evaluation inside a simulation (floats)."""
    code = kernels.turbine_domain(omega, v, tg, beta,
                                  turbine.kernel_params()[0])
    if code != kernels.DOM_OK:
        raise domain_error(code, t, kernels.domain_value(code, omega, v, tg,
                                                         beta), turbine)


def aero_state(omega, v, beta, p):
    """(λ, T_t, P_t) without checks (:func:`windctl.kernels.turbine_aero`,
    broadcast over arrays)."""
    if np.ndim(omega) == 0 and np.ndim(v) == 0 and np.ndim(beta) == 0:
        return kernels.turbine_aero(float(omega), float(v), float(beta),
                               *p.kernel_params())
    o, w, b = np.broadcast_arrays(*(np.asarray(a, dtype=float)
                                    for a in (omega, v, beta)))
    out = np.empty((3, o.size))
    # the same kernel, compiled when numba is there (a steady state scans
    # hundreds of pitches; plain Python takes ~10 µs a point on a table)
    flavour = kernels.compiled() if kernels.numba_available() else kernels
    flavour.turbine_aero_many(o.ravel(), w.ravel(), b.ravel(),
                              *p.kernel_params(), out)
    return tuple(row.reshape(o.shape) for row in out)


def aero_power(omega, v, beta, turbine=None):
    """Aerodynamic power P_t = ½ ρ π R² Cp(λ, β) V³ (W).

    Parameters
    ----------
    omega : array_like
        Rotor speed (rad/s), > 0.
    v : array_like
        Wind speed (m/s), > 0.
    beta : array_like
        Pitch angle (deg), >= −0.5.
    turbine : TurbineParams, optional
        Turbine parameters; default the paper's 600 kW turbine.

    Returns
    -------
    Pt : ndarray or float
        Aerodynamic power in W.

    Raises
    ------
    ValueError
        If an input is outside the model's domain or not finite.

    Examples
    --------
    >>> round(windctl.aero_power(4.0, 10.0, 0.0) / 1e3, 1)    # kW
    468.4
    """
    out = _aero_checked(omega, v, beta, turbine)[2]
    return out if np.ndim(out) else float(out)


def aero_torque(omega, v, beta, turbine=None):
    """Aerodynamic torque T_t = P_t / ω = ½ ρ π R³ V² Cp(λ, β)/λ (N·m).

    Parameters and errors as :func:`aero_power`.

    Returns
    -------
    Tt : ndarray or float
        Aerodynamic torque on the low-speed shaft in N·m.
    """
    out = _aero_checked(omega, v, beta, turbine)[1]
    return out if np.ndim(out) else float(out)


def _aero_checked(omega, v, beta, turbine):
    p = load_turbine(turbine)
    lam = tip_speed_ratio(omega, v, p.radius)
    p.surface.cp(lam, beta)                   # the surface's domain checks
    return aero_state(omega, v, beta, p)


def turbine_rhs(t, x, u, turbine):
    """dω/dt of the one-mass model (pure block function).

    Parameters
    ----------
    t : float
        Time (s), used only in error messages.
    x : array_like
        State ``[omega]`` (rad/s).
    u : array_like
        Inputs ``[v, Tg, beta]`` (m/s, N·m, deg).
    turbine : TurbineParams
        Turbine parameters.

    Returns
    -------
    xdot : ndarray
        ``[domega/dt]`` in rad/s².

    Raises
    ------
    ModelDomainError
        If ω ≤ 0, ω > ω_max, V ≤ 0, β < −0.5° or T_g is not finite (names
        t and the signal).
    """
    omega, (v, tg, beta) = float(x[0]), (float(a) for a in u)
    _check_signals(t, omega, v, tg, beta, turbine)
    return np.array([kernels.turbine_rhs(omega, v, tg, beta,
                                    *turbine.kernel_params())])


def turbine_outputs(t, x, u, turbine):
    """Outputs ``[omega, Pe, Pt, Tt, lambda]`` (pure block function).

    Same arguments and errors as :func:`turbine_rhs`.
    """
    omega, (v, tg, beta) = float(x[0]), (float(a) for a in u)
    _check_signals(t, omega, v, tg, beta, turbine)
    lam, tt, pt = kernels.turbine_aero(omega, v, beta,
                                       *turbine.kernel_params())
    return np.array([omega, turbine.generator_efficiency * tg * omega, pt,
                     tt, lam])


def turbine_step(t, x, u, turbine, dt, substeps=1):
    """State after one sample period with the inputs held (zero-order hold).

    Integrates the ODE over ``dt`` with ``substeps`` steps of the classical
    4th-order Runge–Kutta method (:func:`windctl.kernels.turbine_step`):
    the global error is O((dt/substeps)⁴).  At dt = 0.05 s one step is
    within 1e-9 rad/s of a tight-tolerance solver over 600 s of the
    paper's winds (``tests/test_turbine.py``).

    Parameters
    ----------
    t : float
        Time at the start of the sample (s).
    x, u, turbine
        As :func:`turbine_rhs`.
    dt : float
        Sample period (s).
    substeps : int
        Number of RK4 steps per sample.

    Returns
    -------
    x_next : ndarray
        ``[omega]`` at t + dt.

    Raises
    ------
    ModelDomainError
        If an RK4 stage leaves the model's domain (names its time).
    """
    omega, (v, tg, beta) = float(x[0]), (float(a) for a in u)
    y, code, value, offset = kernels.turbine_step(
        omega, v, tg, beta, float(dt), int(substeps),
        *turbine.kernel_params())
    if code != kernels.DOM_OK:
        raise domain_error(code, t + offset, value, turbine)
    return np.array([y])


def structure_kernel_state(x, turbine):
    """The kernels' state (``kernels.XS_FIELDS``) of the block's state `x`
    (:func:`~windctl.model.structure.structure_states`)."""
    s = np.zeros(kernels.XS_SIZE)
    names = structure_states(turbine.structure, turbine.pitch_actuator)
    for name, value in zip(names, x):
        s[kernels.XS_FIELDS.index(name)] = float(value)
    if "omega_g" not in names:
        s[kernels.XS_OMEGA_G] = s[kernels.XS_OMEGA]
    return s


def _block_state(s, turbine):
    return np.array([s[kernels.XS_FIELDS.index(n)]
                     for n in structure_states(turbine.structure,
                                               turbine.pitch_actuator)])


def _check_struct(t, s, v, tg, beta, turbine):
    sp = turbine.structure_params()[0]
    code = kernels.struct_domain(s, v, tg, beta, turbine.kernel_params()[0],
                                  sp)
    if code != kernels.DOM_OK:
        raise domain_error(code, t, kernels.struct_domain_value(
            code, s, v, tg, beta, sp), turbine)


def structured_rhs(t, x, u, turbine):
    """The state derivative of the structured turbine block (pure block
    function, :func:`windctl.kernels.struct_rates`): `x` in the order of
    :func:`~windctl.model.structure.structure_states`; errors as
    :func:`turbine_rhs` (with the relative wind V − ẋ)."""
    v, tg, beta = (float(a) for a in u)
    s = structure_kernel_state(x, turbine)
    _check_struct(t, s, v, tg, beta, turbine)
    ds = np.zeros(kernels.XS_SIZE)
    kernels.struct_rates(s, v, tg, beta, *turbine.kernel_params(),
                         *turbine.structure_params(), ds)
    return _block_state(ds, turbine)


def structured_outputs(t, x, u, turbine):
    """Outputs of the structured turbine block: :data:`TURBINE_OUTPUTS`
    (``omega`` the rotor's, P_e = η T_g ω_g) then
    :func:`~windctl.model.structure.structure_signals`."""
    v, tg, beta = (float(a) for a in u)
    s = structure_kernel_state(x, turbine)
    _check_struct(t, s, v, tg, beta, turbine)
    tp, kind, coeffs = turbine.kernel_params()
    sp, ctc = turbine.structure_params()
    lam, tt, pt, t_lss, thrust, xdd, _, _ = kernels.struct_outputs(
        s, v, tg, beta, tp, kind, coeffs, sp, ctc)
    sout = np.zeros((kernels.N_SROWS, 1))
    kernels.struct_store(sout, 0, s, t_lss, thrust, xdd, tp, sp, beta)
    extra = [sout[kernels.SROW_SIGNALS.index(n), 0]
             for n in structure_signals(turbine.structure)]
    if turbine.pitch_actuator != "ideal":
        extra += [kernels.struct_pitch(s, beta, sp),
                  s[kernels.XS_BETA_RATE]]
    return np.array([s[kernels.XS_OMEGA], turbine.generator_efficiency * tg
                     * s[kernels.XS_OMEGA_G], pt, tt, lam] + extra)


def structured_step(t, x, u, turbine, dt, substeps=1):
    """State of the structured turbine block after one sample with the
    inputs held (:func:`windctl.kernels.struct_step`, RK4 as
    :func:`turbine_step`)."""
    v, tg, beta = (float(a) for a in u)
    s = structure_kernel_state(x, turbine)
    code, value, offset = kernels.struct_step(
        s, v, tg, beta, float(dt), int(substeps), *turbine.kernel_params(),
        *turbine.structure_params(), np.zeros((5, kernels.XS_SIZE)))
    if code != kernels.DOM_OK:
        raise domain_error(code, t + offset, value, turbine)
    return _block_state(s, turbine)


def steady_structure_state(turbine, omega, v, tg, beta):
    """The structured block's state at a steady point (ω, V, T_g, β):
    ω_g = ω, shaft twist T_g/k, tower x = F/k_t at rest (ẋ = 0), the
    pitch actuator at β at rest.

    Returns
    -------
    x : ndarray
        In the order of :func:`~windctl.model.structure.structure_states`.
    """
    s = np.zeros(kernels.XS_SIZE)
    s[kernels.XS_OMEGA] = s[kernels.XS_OMEGA_G] = float(omega)
    s[kernels.XS_BETA] = float(beta)
    st = turbine.structural
    if turbine.structure in ("drivetrain", "full"):
        s[kernels.XS_TWIST] = float(tg) / st.shaft_stiffness
    if turbine.structure in ("tower", "full"):
        tp, kind, coeffs = turbine.kernel_params()
        sp, ctc = turbine.structure_params()
        thrust = kernels.struct_outputs(s, float(v), float(tg), float(beta),
                                        tp, kind, coeffs, sp, ctc)[4]
        s[kernels.XS_X] = thrust / st.tower_stiffness
    return _block_state(s, turbine)


def structure_start(turbine, signals):
    """The structured block's state at t = 0 from a loop's initial
    signals (:func:`windctl.sim.loops.initial_state`): ω = ω_g =
    ``signals["omega"]``, the shaft twisted by T_g (``Tg``, else
    ``Tg_cmd``), the tower deflected by the thrust at ``v`` and ``beta``
    (else ``pitch_min``), at rest (:func:`steady_structure_state`).

    Raises
    ------
    KeyError
        If ``omega``, ``v`` or a torque is missing.
    """
    tg = signals["Tg"] if "Tg" in signals else signals["Tg_cmd"]
    return steady_structure_state(turbine, float(signals["omega"]),
                                  float(signals["v"]), float(tg),
                                  float(signals.get("beta",
                                                    turbine.pitch_min)))


def turbine_system(turbine=None, dt=0, substeps=1, name="turbine"):
    """The one-mass turbine as a :class:`control.NonlinearIOSystem`.

    Parameters
    ----------
    turbine : TurbineParams, optional
        Turbine parameters; default the paper's 600 kW turbine.
    dt : float, optional
        0 (default) for the continuous-time block; Ts > 0 for a sampled
        block whose update integrates the ODE over one sample with the
        inputs held (RK4, see :func:`turbine_step`).  Use the sampled
        block in loops with discrete-time controllers (python-control
        cannot mix the two time bases in one interconnection).
    substeps : int, optional
        RK4 steps per sample of the sampled block (default 1).
    name : str, optional
        System name (default ``"turbine"``).

    Returns
    -------
    sys : control.NonlinearIOSystem
        Inputs ``v`` (m/s), ``Tg`` (N·m), ``beta`` (deg); state ``omega``
        (rad/s); outputs ``omega`` (rad/s), ``Pe`` (W), ``Pt`` (W),
        ``Tt`` (N·m), ``lambda``.

    Raises
    ------
    ValueError
        If dt < 0 or substeps is not a positive integer.

    Examples
    --------
    >>> import control as ct, numpy as np
    >>> sys = windctl.turbine_system()
    >>> T = np.linspace(0, 10, 101)
    >>> U = [np.full_like(T, 8.0), np.full_like(T, 50e3), np.zeros_like(T)]
    >>> resp = ct.input_output_response(sys, T, U, X0=[3.0])
    >>> float(resp.outputs[0, -1]) > 3.0     # 50 kN·m is below T_t
    True
    """
    p = load_turbine(turbine)
    dt = check_positive("dt", dt, allow_zero=True)
    if isinstance(substeps, bool) or not isinstance(substeps, int) \
            or substeps < 1:
        raise ValueError(
            f"substeps must be a positive integer, got {substeps!r}")

    outputs, rhs, step = ((structured_outputs, structured_rhs,
                           structured_step) if p.structured
                          else (turbine_outputs, turbine_rhs, turbine_step))

    def outfcn(t, x, u, params):
        return outputs(t, x, u, p)

    if dt == 0:
        def updfcn(t, x, u, params):
            return rhs(t, x, u, p)
    else:
        def updfcn(t, x, u, params):
            return step(t, x, u, p, dt, substeps)

    if p.structured:
        if dt > 0:
            p.check_step(dt / substeps)
        inputs, extra = list(TURBINE_INPUTS), []
        if p.pitch_actuator != "ideal":     # β the actuator's, β_cmd in
            inputs[-1], extra = "beta_cmd", ["beta", "beta_rate"]
        sys = ct.nlsys(updfcn, outfcn, inputs=inputs,
                       states=list(structure_states(p.structure,
                                                    p.pitch_actuator)),
                       outputs=list(TURBINE_OUTPUTS)
                       + list(structure_signals(p.structure)) + extra,
                       dt=dt, name=name)
        sys.windctl_initial_state = functools.partial(structure_start, p)
        return sys
    return ct.nlsys(updfcn, outfcn, inputs=list(TURBINE_INPUTS),
                    states=["omega"], outputs=list(TURBINE_OUTPUTS),
                    dt=dt, name=name)
