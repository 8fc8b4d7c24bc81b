"""The block math of windctl on plain floats and float arrays.

This is the ground floor of windctl: every formula of the sampled loops is
written here once, in the subset of Python that numba compiles, and
imports nothing of windctl.  Two users call the same functions:

* the python-control blocks (:mod:`windctl.model.turbine`,
  :mod:`windctl.control`, :mod:`windctl.control.faults`,
  :mod:`windctl.control.sensors`, :mod:`windctl.control.references`), which call them as
  plain Python;
* the fast engine (:mod:`windctl.sim.fast`), which runs :func:`run_loop`
  compiled by numba when it is installed (``pip install "windctl[fast]"``)
  and the environment variable ``WINDCTL_NO_NUMBA`` is not set, and as
  plain Python otherwise — same code, same numbers to round-off.

The compiled flavour is a second copy of this module,
``windctl._kernels_jit`` (:func:`compiled`), in which :func:`kernel` is
``numba.njit(cache=True)``: kernels call each other by their global
names, so the copy is compiled as a whole and cached on disk.  In the
plain module :func:`kernel` is the identity (it sets ``py_func`` as numba
does).

Conventions: SI units (N·m, W, rad/s, m/s), pitch in degrees. Parameters
travel as float arrays whose layouts are tuples of slot names
(``TP_FIELDS``: turbine, ``IP_FIELDS``, ``PI_FIELDS``, ``EP_FIELDS``:
controllers; ``IS_FIELDS``, ``ES_FIELDS``: controller states), filled by
name by :func:`pack` / :func:`pack_params`; the kernels read them through
the index constants (``TP_*``, ``IP_*``, …) derived from those tuples.
Kernels never raise: a domain violation or a non-finite value is returned
as an integer code that the Python caller turns into a
:class:`windctl.ModelDomainError` naming the block, the signal and the
time.

Rotor surfaces
--------------
:func:`rotor_cp` dispatches on a surface kind (``CP_ANALYTIC``: the
paper's formula, coefficients ``c1…c6, x1, x2``; ``CP_TABLE``: a
tabulated surface as per-cell bicubic patches packed in one float array
by :func:`pack_table`), so the turbine step takes ``(kind, coeffs)`` for
either surface.  The turbine parameter array carries the surface's λ and
β range, checked at every evaluation (:func:`turbine_domain`): a table is
never extrapolated.
"""

import importlib.util
import math
import numbers
import os
import sys

import numpy as np

__all__ = ["kernel", "compiled", "numba_available", "cp_analytic",
           "cp_analytic_gradient", "bicubic_eval_point", "pack_table",
           "cp_table", "rotor_cp", "optimal_pitch", "turbine_aero",
           "turbine_aero_many",
           "turbine_rhs",
           "turbine_domain",
           "domain_value",
           "turbine_step", "struct_rates", "struct_outputs", "struct_step",
           "struct_domain", "struct_domain_value", "struct_store",
           "struct_pitch", "pitch_saturate",
           "limit", "ip_estimate", "ip_law",
           "ip_sliding_sums", "ip_sliding_push", "ip_sliding_estimate",
           "pi_law", "pi_integral", "torque_fault", "power_measurement",
           "speed_reference", "filtered_reference", "run_loop",
           "interp_clamped", "limit_rate_last", "pi_saturated",
           "env_output", "env_update", "env_filtered", "low_pass_first",
           "low_pass_second", "smoothing_shift", "interp_bilinear",
           "estimator_cp", "ekf_wind_step", "ii_wind_step",
           "env_wind_estimate",
           "run_envelope", "pack", "pack_params", "plant_step"]

_JIT_NAME = "windctl._kernels_jit"

if __name__ == _JIT_NAME:           # the compiled copy (see compiled())
    import numba
    kernel = numba.njit(cache=True)
else:
    def kernel(func):
        """Identity decorator of the plain module (the compiled copy uses
        ``numba.njit(cache=True)``); sets ``func.py_func = func``."""
        func.py_func = func
        return func

# --- surface kinds ------------------------------------------------------
CP_ANALYTIC = 0
CP_TABLE = 1                  # bicubic patches (pack_table)

# --- parameter-array layouts ------------------------------------------
# Each float array a kernel takes is described by ONE tuple of slot names
# (``*_FIELDS``); the index constants are looked up in it by name and the
# size is its length, so a slot cannot drift from its name.  :func:`pack`
# and :func:`pack_params` fill an array of a layout by name (from keyword
# values or an object's attributes).  The constants stay plain int
# globals: numba freezes them at compile time.

# --- turbine parameter array (TurbineParams.kernel_params) -------------
TP_FIELDS = ("inertia", "damping", "rho", "radius", "beta_min",
             "omega_limit", "lambda_min", "lambda_max", "beta_max",
             "generator_efficiency")
TP_INERTIA = TP_FIELDS.index("inertia")
TP_DAMPING = TP_FIELDS.index("damping")
TP_RHO = TP_FIELDS.index("rho")
TP_RADIUS = TP_FIELDS.index("radius")
TP_BETA_MIN = TP_FIELDS.index("beta_min")        # the surface's β range
TP_OMEGA_MAX = TP_FIELDS.index("omega_limit")    # the overspeed bound
TP_LAM_MIN = TP_FIELDS.index("lambda_min")       # the surface's λ range
TP_LAM_MAX = TP_FIELDS.index("lambda_max")
TP_BETA_MAX = TP_FIELDS.index("beta_max")
TP_EFFICIENCY = TP_FIELDS.index("generator_efficiency")
TP_SIZE = len(TP_FIELDS)

# --- domain codes (turbine_domain) ------------------------------------
(DOM_OK, DOM_OMEGA, DOM_OVERSPEED, DOM_WIND, DOM_PITCH, DOM_TORQUE,
 DOM_LAMBDA, DOM_PITCH_MAX) = range(8)

# --- structural degrees of freedom (TurbineParams.structure_params) -----
# code: 0 rigid, bit 1 the drivetrain torsion, bit 2 the tower fore-aft
# mode (3 both); rotor_inertia J_r and generator_inertia N² J_g on the
# low-speed shaft (kg·m²); shaft k (N·m/rad) and c (N·m·s/rad); tower
# modal mass (kg), k (N/m), c (N·s/m); hub_height H (m) of the thrust;
# bit 4 the second-order pitch actuator: its natural frequency ω_n
# (rad/s), damping ratio ζ, angle range [pitch_min, pitch_max] (deg) and
# rate bound pitch_rate_max (deg/s, inf: none)
SP_FIELDS = ("code", "rotor_inertia", "generator_inertia", "shaft_stiffness",
             "shaft_damping", "tower_mass", "tower_stiffness",
             "tower_damping", "hub_height", "pitch_omega_n", "pitch_zeta",
             "pitch_min", "pitch_max", "pitch_rate_max")
SP_CODE = SP_FIELDS.index("code")
SP_JR = SP_FIELDS.index("rotor_inertia")
SP_JG = SP_FIELDS.index("generator_inertia")
SP_KS = SP_FIELDS.index("shaft_stiffness")
SP_CS = SP_FIELDS.index("shaft_damping")
SP_MT = SP_FIELDS.index("tower_mass")
SP_KT = SP_FIELDS.index("tower_stiffness")
SP_CT = SP_FIELDS.index("tower_damping")
SP_HUB = SP_FIELDS.index("hub_height")
SP_PWN = SP_FIELDS.index("pitch_omega_n")
SP_PZETA = SP_FIELDS.index("pitch_zeta")
SP_PMIN = SP_FIELDS.index("pitch_min")
SP_PMAX = SP_FIELDS.index("pitch_max")
SP_PRATE = SP_FIELDS.index("pitch_rate_max")
SP_SIZE = len(SP_FIELDS)
SP_DRIVETRAIN = 1
SP_TOWER = 2
SP_PITCH = 4
# --- the structured turbine's state (one layout for every structure) ---
XS_FIELDS = ("omega", "omega_g", "twist", "x_top", "xd_top", "beta",
             "beta_rate")
XS_OMEGA = XS_FIELDS.index("omega")
XS_OMEGA_G = XS_FIELDS.index("omega_g")
XS_TWIST = XS_FIELDS.index("twist")
XS_X = XS_FIELDS.index("x_top")
XS_XD = XS_FIELDS.index("xd_top")
XS_BETA = XS_FIELDS.index("beta")
XS_BETA_RATE = XS_FIELDS.index("beta_rate")
XS_SIZE = len(XS_FIELDS)
# --- the structured turbine's extra outputs ----------------------------
SROW_SIGNALS = ("omega_g", "T_lss", "x_top", "xd_top", "xdd_top", "thrust",
                "M_tower_base", "beta_cmd", "beta_rate")
SROW_OMEGA_G = SROW_SIGNALS.index("omega_g")
SROW_TLSS = SROW_SIGNALS.index("T_lss")
SROW_X = SROW_SIGNALS.index("x_top")
SROW_XD = SROW_SIGNALS.index("xd_top")
SROW_XDD = SROW_SIGNALS.index("xdd_top")
SROW_THRUST = SROW_SIGNALS.index("thrust")
SROW_MTB = SROW_SIGNALS.index("M_tower_base")
SROW_BETA_CMD = SROW_SIGNALS.index("beta_cmd")
SROW_BETA_RATE = SROW_SIGNALS.index("beta_rate")
N_SROWS = len(SROW_SIGNALS)

# --- iP parameter array (windctl.control.ip.ip_kernel_arrays) ----------
# names of IPParams' fields where the slot is one; max_step = rate_limit dt,
# estimator_code an EST_* code, n the window in samples, sliding 1.0 for
# the O(1) estimator (0.0: the direct weighted sums)
IP_FIELDS = ("K_P", "alpha", "dt", "u_min", "u_max", "max_step",
             "reference_derivative", "estimator_code", "n", "sliding")
IP_KP = IP_FIELDS.index("K_P")
IP_ALPHA = IP_FIELDS.index("alpha")
IP_DT = IP_FIELDS.index("dt")
IP_UMIN = IP_FIELDS.index("u_min")
IP_UMAX = IP_FIELDS.index("u_max")
IP_MAXSTEP = IP_FIELDS.index("max_step")
IP_REFDERIV = IP_FIELDS.index("reference_derivative")
IP_EST = IP_FIELDS.index("estimator_code")
IP_N = IP_FIELDS.index("n")
IP_SLIDING = IP_FIELDS.index("sliding")
IP_SIZE = len(IP_FIELDS)
EST_ALGEBRAIC, EST_MEAN = 0, 1
# iP state: ring-buffer head, y*_{k-1}, the sliding sums Sy0, Sy1, Su0,
# Su1, Su2 (contiguous: ip_sliding_sums fills st[IS_SY0:IS_SU2 + 1]),
# pushes since the last re-synchronisation
IS_FIELDS = ("head", "y_ref", "sy0", "sy1", "su0", "su1", "su2", "count")
IS_HEAD = IS_FIELDS.index("head")
IS_YREF = IS_FIELDS.index("y_ref")
IS_SY0 = IS_FIELDS.index("sy0")
IS_SY1 = IS_FIELDS.index("sy1")
IS_SU0 = IS_FIELDS.index("su0")
IS_SU1 = IS_FIELDS.index("su1")
IS_SU2 = IS_FIELDS.index("su2")
IS_COUNT = IS_FIELDS.index("count")
IS_SIZE = len(IS_FIELDS)

# --- PI parameter array (windctl.control.pi.pi_kernel_arrays) ----------
# names of PIParams' fields where the slot is one; max_step = rate_limit
# dt, anti_windup_code an AW_* code, tracking_time NaN when not used
PI_FIELDS = ("Kp", "Ki", "dt", "u_min", "u_max", "max_step",
             "anti_windup_code", "tracking_time")
PI_KP = PI_FIELDS.index("Kp")
PI_KI = PI_FIELDS.index("Ki")
PI_DT = PI_FIELDS.index("dt")
PI_UMIN = PI_FIELDS.index("u_min")
PI_UMAX = PI_FIELDS.index("u_max")
PI_MAXSTEP = PI_FIELDS.index("max_step")
PI_AW = PI_FIELDS.index("anti_windup_code")
PI_TT = PI_FIELDS.index("tracking_time")
PI_SIZE = len(PI_FIELDS)
AW_CLAMPING, AW_BACK, AW_NONE = 0, 1, 2

# --- controller kinds, fault kinds, loop kinds -----------------------
CTRL_IP, CTRL_PI, CTRL_EXT = 0, 1, 2     # CTRL_EXT: a law given as an input
FAULT_NONE, FAULT_EFFICIENCY, FAULT_BIAS = 0, 1, 2
LOOP_LOW, LOOP_HIGH = 0, 1

# --- rows of run_loop's output array: the loops' signal names ---------
ROW_SIGNALS = ("omega", "omega_ref", "Pe", "Pe_meas", "Pe_ref", "Pt",
               "Tg_cmd", "Tg", "beta", "Tt", "lambda", "pitch_F",
               "torque_F")
ROW_OMEGA = ROW_SIGNALS.index("omega")
ROW_OMEGA_REF = ROW_SIGNALS.index("omega_ref")
ROW_PE = ROW_SIGNALS.index("Pe")
ROW_PE_MEAS = ROW_SIGNALS.index("Pe_meas")
ROW_PE_REF = ROW_SIGNALS.index("Pe_ref")
ROW_PT = ROW_SIGNALS.index("Pt")
ROW_TG_CMD = ROW_SIGNALS.index("Tg_cmd")
ROW_TG = ROW_SIGNALS.index("Tg")
ROW_BETA = ROW_SIGNALS.index("beta")
ROW_TT = ROW_SIGNALS.index("Tt")
ROW_LAMBDA = ROW_SIGNALS.index("lambda")
ROW_PITCH_F = ROW_SIGNALS.index("pitch_F")
ROW_TORQUE_F = ROW_SIGNALS.index("torque_F")
N_ROWS = len(ROW_SIGNALS)

# --- blocks and signals named by run_loop's error report ------------
(BLK_NONE, BLK_REFERENCE, BLK_PITCH, BLK_TORQUE, BLK_ACTUATOR, BLK_SENSOR,
 BLK_TURBINE) = range(7)


# =====================================================================
# Packing parameter arrays by name (plain Python, not kernels)
# =====================================================================

def _slot_value(layout, name, value, source):
    """One slot's float: a number, a bool (0.0/1.0) or None (NaN: not
    given)."""
    if value is None:
        return math.nan
    if isinstance(value, (bool, np.bool_, numbers.Real)):
        return float(value)
    raise TypeError(f"slot {name!r} of the layout {layout!r} must be a "
                    f"number, a bool or None, got {type(value).__name__} "
                    f"{value!r} from {source}")


def _check_keywords(layout, values):
    unknown = [k for k in values if k not in layout]
    if unknown:
        raise TypeError(f"{unknown[0]!r} is not a slot of the layout "
                        f"{layout!r}")


def pack(layout, **values):
    """A float array of `layout` (a ``*_FIELDS`` tuple) from its slots by
    name.

    Parameters
    ----------
    layout : tuple of str
        The slot names, in order (e.g. :data:`IP_FIELDS`).
    **values : float, bool or None
        One value per slot (bools as 0.0/1.0, None as NaN).

    Returns
    -------
    array : ndarray
        Fresh, writable, ``len(layout)`` floats.

    Raises
    ------
    TypeError
        If a slot is missing (the message names it), a keyword is not a
        slot, or a value is not a number.

    Examples
    --------
    >>> pack(PI_FIELDS, Kp=1.0, Ki=2.0, dt=0.05, u_min=0.0, u_max=None,
    ...      max_step=1.0, anti_windup_code=0, tracking_time=1.0).tolist()
    [1.0, 2.0, 0.05, 0.0, nan, 1.0, 0.0, 1.0]
    """
    _check_keywords(layout, values)
    missing = [k for k in layout if k not in values]
    if missing:
        raise TypeError(f"missing slot {missing[0]!r} of the layout "
                        f"{layout!r}")
    return np.array([_slot_value(layout, k, values[k], "the keywords")
                     for k in layout], dtype=float)


def pack_params(obj, layout, **extra):
    """A float array of `layout` from the attributes of `obj` by name.

    Each slot is the attribute of that name of `obj` (a dataclass field
    or a property; attributes not in the layout are ignored), or the
    keyword of that name for a slot that is not an attribute (a derived
    value: a code, a per-sample step).  A keyword may not shadow an
    attribute: each slot has one source.

    Parameters
    ----------
    obj : object
        E.g. an :class:`~windctl.control.IPParams`.
    layout : tuple of str
        The slot names (e.g. :data:`IP_FIELDS`).
    **extra : float, bool or None
        The slots that are not attributes of `obj`.

    Returns
    -------
    array : ndarray
        As :func:`pack`.

    Raises
    ------
    TypeError
        If a slot is neither an attribute of `obj` nor a keyword (the
        message names it), a keyword is not a slot or shadows an
        attribute, or a value is not a number (a string field needs its
        code as a keyword slot of another name).

    Examples
    --------
    >>> from windctl.control import PIParams
    >>> pack_params(PIParams(Kp=2.0, Ki=0.5), PI_FIELDS, dt=0.1,
    ...             max_step=math.inf, anti_windup_code=AW_CLAMPING).tolist()
    [2.0, 0.5, 0.1, -inf, inf, inf, 0.0, nan]
    """
    _check_keywords(layout, extra)
    kind = type(obj).__name__
    shadowed = [k for k in extra if hasattr(obj, k)]
    if shadowed:
        raise TypeError(f"slot {shadowed[0]!r} is an attribute of {kind}: "
                        f"give it by the object, not as a keyword")
    values = []
    for k in layout:
        if k in extra:
            values.append(_slot_value(layout, k, extra[k], "the keywords"))
        elif hasattr(obj, k):
            values.append(_slot_value(layout, k, getattr(obj, k),
                                      f"{kind}.{k}"))
        else:
            raise TypeError(f"missing slot {k!r} of the layout {layout!r}: "
                            f"not an attribute of {kind} and not given as "
                            f"a keyword")
    return np.array(values, dtype=float)


# =====================================================================
# Rotor and turbine
# =====================================================================

@kernel
def cp_analytic(lam, beta, c):
    """The paper's Cp(λ, β) (β in deg) on floats; ``c = [c1..c6, x1, x2]``.

    Uses :func:`math.exp` (the C library's, which numba calls too) rather
    than :func:`numpy.exp` (numpy's own, which differs from it by an ulp
    on ≈ 5 % of arguments), and float exponents (``x ** 3.0``: the C
    library's ``pow`` in both), so that compiled and plain runs agree to
    the bit.
    """
    inv_li = 1.0 / (lam + c[6] * beta) - c[7] / (beta ** 3.0 + 1.0)
    return (c[0] * (c[1] * inv_li - c[2] * beta - c[3])
            * math.exp(-c[4] * inv_li) + c[5] * lam)


@kernel
def cp_analytic_gradient(lam, beta, c):
    """(∂Cp/∂λ, ∂Cp/∂β per degree) of :func:`cp_analytic`, by hand.

    With x = 1/λi = 1/(λ + x1 β) − x2/(β³ + 1) and
    Cp = c1 (c2 x − c3 β − c4) e^(−c5 x) + c6 λ:

    * ∂Cp/∂x = c1 [c2 − c5 (c2 x − c3 β − c4)] e^(−c5 x)
    * ∂x/∂λ = −1/(λ + x1 β)²
    * ∂x/∂β = −x1/(λ + x1 β)² + 3 x2 β²/(β³ + 1)²
    * ∂Cp/∂λ = ∂Cp/∂x · ∂x/∂λ + c6
    * ∂Cp/∂β = ∂Cp/∂x · ∂x/∂β − c1 c3 e^(−c5 x)
    """
    s = lam + c[6] * beta
    x = 1.0 / s - c[7] / (beta ** 3 + 1.0)
    e = np.exp(-c[4] * x)
    dcp_dx = c[0] * (c[1] - c[4] * (c[1] * x - c[2] * beta - c[3])) * e
    dx_dlam = -1.0 / s ** 2
    dx_dbeta = -c[6] / s ** 2 + 3.0 * c[7] * beta ** 2 / (beta ** 3 + 1) ** 2
    return (dcp_dx * dx_dlam + c[5],
            dcp_dx * dx_dbeta - c[0] * c[2] * e)


@kernel
def _cell(nodes, off, n, x):
    """Index i of the cell [nodes[off+i], nodes[off+i+1]] holding x
    (bisection; the last cell holds the right edge)."""
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if nodes[off + mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@kernel
def _bicubic(c, c_off, x_nodes, x_off, nx, y_nodes, y_off, ny, x, y):
    """Value and gradient of packed bicubic patches (flat coefficients
    ``c[c_off + ((i (ny−1) + j) 4 + p) 4 + q]``), no range check.

    f = Σ_p t^p r_p(u) with the rows r_p(u) = Σ_q c[p, q] u^q, each row
    summed once; the reads go through float() so that plain Python
    computes with floats rather than numpy scalars (≈ 3× faster there; the
    same operations in the same order, so the same numbers)."""
    i = _cell(x_nodes, x_off, nx, x)
    j = _cell(y_nodes, y_off, ny, y)
    x0 = float(x_nodes[x_off + i])
    y0 = float(y_nodes[y_off + j])
    hx = float(x_nodes[x_off + i + 1]) - x0
    hy = float(y_nodes[y_off + j + 1]) - y0
    t = (x - x0) / hx
    u = (y - y0) / hy
    u2 = u * u
    u3 = u2 * u
    k = c_off + (i * (ny - 1) + j) * 16
    f = 0.0
    ft = 0.0                       # Σ_p p t^(p−1) r_p
    fu = 0.0
    tp = 1.0                       # t**p
    tq = 0.0                       # t**(p−1)
    for p in range(4):
        a0 = float(c[k])
        a1 = float(c[k + 1])
        a2 = float(c[k + 2])
        a3 = float(c[k + 3])
        row = 0.0 + a0 + a1 * u + a2 * u2 + a3 * u3
        drow = 0.0 + a1 + 2.0 * a2 * u + 3.0 * a3 * u2      # d row / du
        if p > 0:
            ft += p * tq * row
        f += tp * row
        fu += tp * drow
        tq = tp
        tp *= t
        k += 4
    return f, ft / hx, fu / hy


@kernel
def bicubic_eval_point(coeffs, x_nodes, y_nodes, x, y):
    """Value and gradient of per-cell bicubic patches at one point.

    Pure and numba-compatible: floats and float arrays only.

    Parameters
    ----------
    coeffs : ndarray, shape (nx − 1, ny − 1, 4, 4)
        C-contiguous, from :func:`windctl.model.rotor.hermite_patches`; in the
        cell [x_i, x_i+1] × [y_j, y_j+1], f = Σ c[i, j, p, q] t^p u^q with
        t = (x − x_i)/h_x, u = (y − y_j)/h_y.
    x_nodes, y_nodes : ndarray
        The grid nodes (float64, strictly increasing).
    x, y : float
        The point, inside the grid.

    Returns
    -------
    f, f_x, f_y : float

    Raises
    ------
    ValueError
        If the point is outside the grid (the caller names the value:
        :meth:`windctl.model.rotor.TableSurface.check_domain`).
    """
    nx = x_nodes.shape[0]
    ny = y_nodes.shape[0]
    if not (x_nodes[0] <= x <= x_nodes[nx - 1]
            and y_nodes[0] <= y <= y_nodes[ny - 1]):
        raise ValueError("point outside the rotor table")
    return _bicubic(coeffs.reshape(-1), 0, x_nodes, 0, nx, y_nodes, 0, ny,
                    x, y)


def pack_table(x_nodes, y_nodes, coeffs):
    """One float array ``[nx, ny, x_nodes, y_nodes, coeffs.ravel()]``: a
    tabulated surface as the ``coeffs`` argument of :func:`rotor_cp` (plain
    Python, not a kernel)."""
    x_nodes = np.asarray(x_nodes, dtype=float)
    y_nodes = np.asarray(y_nodes, dtype=float)
    coeffs = np.asarray(coeffs, dtype=float)
    if coeffs.shape != (x_nodes.size - 1, y_nodes.size - 1, 4, 4):
        raise ValueError(f"coeffs must have shape (nx - 1, ny - 1, 4, 4) = "
                         f"{(x_nodes.size - 1, y_nodes.size - 1, 4, 4)}, got "
                         f"{coeffs.shape}")
    out = np.concatenate([[x_nodes.size, y_nodes.size], x_nodes, y_nodes,
                          coeffs.ravel()])
    out.flags.writeable = False
    return out


@kernel
def cp_table(lam, beta, c):
    """(Cp, ∂Cp/∂λ, ∂Cp/∂β) of a packed table (:func:`pack_table`); the
    caller keeps (λ, β) inside the grid (:func:`turbine_domain`)."""
    nx = int(c[0])
    ny = int(c[1])
    return _bicubic(c, 2 + nx + ny, c, 2, nx, c, 2 + nx, ny, lam, beta)


@kernel
def rotor_cp(kind, coeffs, lam, beta):
    """Cp of the rotor surface `kind` (``CP_ANALYTIC`` or ``CP_TABLE``;
    NaN for another kind).  Scalars for a table; the analytic surface
    takes arrays too in plain Python."""
    if kind == CP_ANALYTIC:
        return cp_analytic(lam, beta, coeffs)
    if kind == CP_TABLE:
        return cp_table(lam, beta, coeffs)[0]
    return math.nan


#: Grid points and golden-section steps of :func:`optimal_pitch`.
PITCH_GRID_POINTS = 41
PITCH_GOLDEN_STEPS = 40
_INV_PHI = (math.sqrt(5.0) - 1.0) / 2.0


@kernel
def optimal_pitch(kind, coeffs, lam, lo, hi):
    """argmax over β in [lo, hi] of Cp(λ, β) (deg) on a rotor surface.

    Cp on a grid of :data:`PITCH_GRID_POINTS` pitches, the best grid point
    refined by :data:`PITCH_GOLDEN_STEPS` golden-section steps inside its
    two grid cells; the refined point, unless the grid point or an end of
    the range is better (Cp(λ, ·) can have two local maxima).
    """
    grid = np.linspace(lo, hi, PITCH_GRID_POINTS)
    i = 0
    best_cp = rotor_cp(kind, coeffs, lam, grid[0])
    for j in range(1, PITCH_GRID_POINTS):
        c = rotor_cp(kind, coeffs, lam, grid[j])
        if c > best_cp:
            i, best_cp = j, c
    a = grid[max(i - 1, 0)]
    b = grid[min(i + 1, PITCH_GRID_POINTS - 1)]
    x1, x2 = b - _INV_PHI * (b - a), a + _INV_PHI * (b - a)
    f1 = rotor_cp(kind, coeffs, lam, x1)
    f2 = rotor_cp(kind, coeffs, lam, x2)
    for _ in range(PITCH_GOLDEN_STEPS):
        if f1 >= f2:
            b, x2, f2 = x2, x1, f1
            x1 = b - _INV_PHI * (b - a)
            f1 = rotor_cp(kind, coeffs, lam, x1)
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + _INV_PHI * (b - a)
            f2 = rotor_cp(kind, coeffs, lam, x2)
    best = 0.5 * (a + b)
    out = best
    out_cp = rotor_cp(kind, coeffs, lam, best)
    for x in (grid[i], lo, hi):
        c = rotor_cp(kind, coeffs, lam, x)
        if c > out_cp:
            out, out_cp = x, c
    return out


@kernel
def turbine_aero(omega, v, beta, tp, kind, coeffs):
    """(λ, T_t, P_t): tip-speed ratio, aerodynamic torque (N·m) and power
    (W), P_t = ½ ρ π R² Cp V³, T_t = P_t / ω (no domain checks)."""
    r = tp[TP_RADIUS]
    lam = r * omega / v
    c = rotor_cp(kind, coeffs, lam, beta)
    pt = 0.5 * tp[TP_RHO] * np.pi * r ** 2.0 * c * v ** 3.0
    return lam, pt / omega, pt


@kernel
def turbine_aero_many(omega, v, beta, tp, kind, coeffs, out):
    """:func:`turbine_aero` over 1-D float arrays of equal length; rows
    0, 1, 2 of `out` (shape (3, n)) receive λ, T_t (N·m) and P_t (W)."""
    for i in range(omega.shape[0]):
        lam, tt, pt = turbine_aero(omega[i], v[i], beta[i], tp, kind,
                                   coeffs)
        out[0, i] = lam
        out[1, i] = tt
        out[2, i] = pt


@kernel
def turbine_rhs(omega, v, tg, beta, tp, kind, coeffs):
    """dω/dt = (T_t − K_t ω − T_g) / J_t (rad/s²), no domain checks."""
    tt = turbine_aero(omega, v, beta, tp, kind, coeffs)[1]
    return (tt - tp[TP_DAMPING] * omega - tg) / tp[TP_INERTIA]


@kernel
def turbine_domain(omega, v, tg, beta, tp):
    """0 if (ω, V, T_g, β) is in the model's domain, else the ``DOM_*``
    code of the first violated rule (NaN violates every rule).  The
    surface's range: β in [TP_BETA_MIN, TP_BETA_MAX], λ = R ω / V in
    [TP_LAM_MIN, TP_LAM_MAX] (0 and inf for the analytic surface)."""
    if not omega > 0.0:
        return DOM_OMEGA
    if not omega <= tp[TP_OMEGA_MAX]:
        return DOM_OVERSPEED
    if not v > 0.0:
        return DOM_WIND
    if not beta >= tp[TP_BETA_MIN]:
        return DOM_PITCH
    if not beta <= tp[TP_BETA_MAX]:
        return DOM_PITCH_MAX
    if not math.isfinite(tg):
        return DOM_TORQUE
    lam = tp[TP_RADIUS] * omega / v
    if not tp[TP_LAM_MIN] <= lam <= tp[TP_LAM_MAX]:
        return DOM_LAMBDA
    return DOM_OK


@kernel
def domain_value(code, omega, v, tg, beta):
    """The value that broke the rule ``code`` of :func:`turbine_domain`
    (for ``DOM_LAMBDA``: ω / V, to be multiplied by R)."""
    if code == DOM_WIND:
        return v
    if code == DOM_LAMBDA:
        return omega / v
    if code == DOM_PITCH or code == DOM_PITCH_MAX:
        return beta
    if code == DOM_TORQUE:
        return tg
    return omega


@kernel
def turbine_step(omega, v, tg, beta, dt, substeps, tp, kind, coeffs):
    """ω after one sample with (V, T_g, β) held: `substeps` RK4 steps.

    Returns
    -------
    (omega_next, code, value, offset) : (float, int, float, float)
        code 0 on success; else the ``DOM_*`` code of the RK4 stage that
        left the domain, the offending value (:func:`domain_value`) and
        the stage's time offset in the sample.
    """
    h = dt / substeps
    y = omega
    for i in range(substeps):
        t0 = i * h
        code = turbine_domain(y, v, tg, beta, tp)
        if code != DOM_OK:
            return (math.nan, code, domain_value(code, y, v, tg, beta),
                    t0)
        k1 = turbine_rhs(y, v, tg, beta, tp, kind, coeffs)
        y2 = y + h / 2 * k1
        code = turbine_domain(y2, v, tg, beta, tp)
        if code != DOM_OK:
            return (math.nan, code, domain_value(code, y2, v, tg, beta),
                    t0 + h / 2)
        k2 = turbine_rhs(y2, v, tg, beta, tp, kind, coeffs)
        y3 = y + h / 2 * k2
        code = turbine_domain(y3, v, tg, beta, tp)
        if code != DOM_OK:
            return (math.nan, code, domain_value(code, y3, v, tg, beta),
                    t0 + h / 2)
        k3 = turbine_rhs(y3, v, tg, beta, tp, kind, coeffs)
        y4 = y + h * k3
        code = turbine_domain(y4, v, tg, beta, tp)
        if code != DOM_OK:
            return (math.nan, code, domain_value(code, y4, v, tg, beta),
                    t0 + h)
        k4 = turbine_rhs(y4, v, tg, beta, tp, kind, coeffs)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y, DOM_OK, y, dt


# =====================================================================
# The structured turbine (drivetrain torsion, tower fore-aft mode)
# =====================================================================

@kernel
def struct_pitch(s, beta, sp):
    """The pitch angle the rotor sees (deg): with the pitch-actuator bit
    the actuator's angle state clipped to [pitch_min, pitch_max], else
    the command `beta` itself."""
    if int(sp[SP_CODE]) & SP_PITCH:
        return min(max(s[XS_BETA], sp[SP_PMIN]), sp[SP_PMAX])
    return beta


@kernel
def pitch_saturate(s, sp):
    """Project the pitch actuator's state onto its limits in place (after
    each RK4 step): the rate to ±pitch_rate_max, the angle to
    [pitch_min, pitch_max] with a rate pointing out of a stop set to 0
    (a rate back into the range is kept)."""
    r = sp[SP_PRATE]
    s[XS_BETA_RATE] = min(max(s[XS_BETA_RATE], -r), r)
    if s[XS_BETA] <= sp[SP_PMIN]:
        s[XS_BETA] = sp[SP_PMIN]
        if s[XS_BETA_RATE] < 0.0:
            s[XS_BETA_RATE] = 0.0
    elif s[XS_BETA] >= sp[SP_PMAX]:
        s[XS_BETA] = sp[SP_PMAX]
        if s[XS_BETA_RATE] > 0.0:
            s[XS_BETA_RATE] = 0.0


@kernel
def struct_outputs(s, v, tg, beta, tp, kind, coeffs, sp, ct_coeffs):
    """The structured turbine's algebraic signals at state `s`
    (``XS_FIELDS``) with (V, T_g, β), no domain checks.

    With the pitch-actuator bit β is the command and the rotor sees the
    actuator's angle (:func:`struct_pitch`).  The rotor sees the relative
    wind V_rel = V − ẋ (tower bit set, else V); the shaft torque is
    T_lss = k θ + c (ω − ω_g) (drivetrain bit, else the rigid shaft's
    J_g' ω̇ + T_g with J_g' = N² J_g); the thrust
    F = ½ ρ π R² C_t(λ, β) V_rel² (tower bit, else 0).

    Returns
    -------
    (lam, tt, pt, t_lss, thrust, xdd, domega, domega_g) : floats
        λ, T_t (N·m), P_t (W), T_lss (N·m), F (N), ẍ (m/s²), ω̇ and ω̇_g
        (rad/s²).
    """
    code = int(sp[SP_CODE])
    w = s[XS_OMEGA]
    vrel = v - s[XS_XD] if code & SP_TOWER else v
    beta = struct_pitch(s, beta, sp)
    lam, tt, pt = turbine_aero(w, vrel, beta, tp, kind, coeffs)
    if code & SP_DRIVETRAIN:
        t_lss = sp[SP_KS] * s[XS_TWIST] + sp[SP_CS] * (w - s[XS_OMEGA_G])
        dw = (tt - tp[TP_DAMPING] * w - t_lss) / sp[SP_JR]
        dwg = (t_lss - tg) / sp[SP_JG]
    else:
        dw = (tt - tp[TP_DAMPING] * w - tg) / tp[TP_INERTIA]
        dwg = dw
        t_lss = sp[SP_JG] * dw + tg
    thrust = 0.0
    xdd = 0.0
    if code & SP_TOWER:
        r = tp[TP_RADIUS]
        c_t = cp_table(lam, beta, ct_coeffs)[0]
        thrust = 0.5 * tp[TP_RHO] * np.pi * r * r * c_t * vrel * vrel
        xdd = (thrust - sp[SP_CT] * s[XS_XD] - sp[SP_KT] * s[XS_X]) \
            / sp[SP_MT]
    return lam, tt, pt, t_lss, thrust, xdd, dw, dwg


@kernel
def struct_rates(s, v, tg, beta, tp, kind, coeffs, sp, ct_coeffs, ds):
    """ds/dt of the structured turbine into `ds` (``XS_FIELDS``), no
    domain checks::

        J_r ω̇   = T_t(ω, V_rel, β) − K_t ω − T_lss
        J_g' ω̇_g = T_lss − T_g,          θ̇ = ω − ω_g
        m ẍ     = F(ω, V_rel, β) − c ẋ − k x
        β̈       = ω_n² (β_cmd − β) − 2 ζ ω_n β̇   (pitch-actuator bit)

    where the angle integrates the rate state clipped to ±pitch_rate_max
    and zero where it points out of a stop (:func:`pitch_saturate`
    projects the state after each step).

    Without the drivetrain bit the shaft is rigid (ω_g = ω, θ̇ = 0,
    J_t ω̇ = T_t − K_t ω − T_g); without the tower bit ẋ = ẍ = 0; without
    the pitch-actuator bit β̇ = β̈ = 0 (the rotor sees the command)."""
    out = struct_outputs(s, v, tg, beta, tp, kind, coeffs, sp, ct_coeffs)
    ds[XS_OMEGA] = out[6]
    ds[XS_OMEGA_G] = out[7]
    if int(sp[SP_CODE]) & SP_DRIVETRAIN:
        ds[XS_TWIST] = s[XS_OMEGA] - s[XS_OMEGA_G]
    else:
        ds[XS_TWIST] = 0.0
    ds[XS_X] = s[XS_XD]
    ds[XS_XD] = out[5]
    if int(sp[SP_CODE]) & SP_PITCH:
        wn = sp[SP_PWN]
        r = sp[SP_PRATE]
        rate = min(max(s[XS_BETA_RATE], -r), r)
        if (s[XS_BETA] <= sp[SP_PMIN] and rate < 0.0) \
                or (s[XS_BETA] >= sp[SP_PMAX] and rate > 0.0):
            rate = 0.0
        ds[XS_BETA] = rate
        ds[XS_BETA_RATE] = wn * wn * (beta - s[XS_BETA]) \
            - 2.0 * sp[SP_PZETA] * wn * s[XS_BETA_RATE]
    else:
        ds[XS_BETA] = 0.0
        ds[XS_BETA_RATE] = 0.0


@kernel
def struct_domain(s, v, tg, beta, tp, sp):
    """:func:`turbine_domain` of the rotor at the relative wind and the
    pitch it sees (:func:`struct_pitch`)."""
    vrel = v - s[XS_XD] if int(sp[SP_CODE]) & SP_TOWER else v
    return turbine_domain(s[XS_OMEGA], vrel, tg, struct_pitch(s, beta, sp),
                          tp)


@kernel
def struct_domain_value(code, s, v, tg, beta, sp):
    vrel = v - s[XS_XD] if int(sp[SP_CODE]) & SP_TOWER else v
    return domain_value(code, s[XS_OMEGA], vrel, tg,
                        struct_pitch(s, beta, sp))


@kernel
def struct_step(s, v, tg, beta, dt, substeps, tp, kind, coeffs, sp,
                ct_coeffs, wk):
    """Advance the structured state `s` in place over one sample with
    (V, T_g, β) held: `substeps` steps of classical RK4, as
    :func:`turbine_step` (`wk`: scratch, shape (5, XS_SIZE)); with the
    pitch-actuator bit its state is projected onto its limits after each
    step (:func:`pitch_saturate`).

    Returns
    -------
    (code, value, offset) : (int, float, float)
        As :func:`turbine_step` (the state is then undefined).
    """
    h = dt / substeps
    n = s.shape[0]
    y = wk[0]
    for i in range(substeps):
        t0 = i * h
        # the four stages: k_1 at s, k_2 and k_3 at s + h/2 k, k_4 at
        # s + h k_3, into wk[1..4]
        for st in range(4):
            x = s
            c = 0.0
            if st > 0:
                c = h if st == 3 else h / 2
                kp = wk[st]
                for j in range(n):
                    y[j] = s[j] + c * kp[j]
                x = y
            code = struct_domain(x, v, tg, beta, tp, sp)
            if code != DOM_OK:
                return code, struct_domain_value(code, x, v, tg, beta,
                                                 sp), t0 + c
            struct_rates(x, v, tg, beta, tp, kind, coeffs, sp, ct_coeffs,
                         wk[st + 1])
        k1, k2, k3, k4 = wk[1], wk[2], wk[3], wk[4]
        for j in range(n):
            s[j] = s[j] + h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j])
        if int(sp[SP_CODE]) & SP_PITCH:
            pitch_saturate(s, sp)
    return DOM_OK, 0.0, dt


@kernel
def plant_step(structured, omega, xs, v, tg, beta, dt, substeps, tp, kind,
               coeffs, sp, ct_coeffs, wk):
    """One sample of the turbine: :func:`struct_step` of the state `xs`
    (advanced in place) if `structured`, else :func:`turbine_step` of
    `omega`.

    Returns
    -------
    (omega_next, code, value, offset) : (float, int, float, float)
        The rigid turbine's next speed (`omega` itself when structured)
        and the step's domain code, value and time offset.
    """
    if structured:
        code, value, offset = struct_step(xs, v, tg, beta, dt, substeps, tp,
                                          kind, coeffs, sp, ct_coeffs, wk)
        return omega, code, value, offset
    return turbine_step(omega, v, tg, beta, dt, substeps, tp, kind, coeffs)


@kernel
def struct_store(sout, k, s, t_lss, thrust, xdd, tp, sp, beta):
    """The structured turbine's extra outputs at sample k (``SROW_*``);
    the tower-base moment M = H (F − m ẍ) = H (k x + c ẋ); `beta` the
    pitch command (``beta_cmd``), with the actuator's rate β̇."""
    sout[SROW_OMEGA_G, k] = s[XS_OMEGA_G]
    sout[SROW_TLSS, k] = t_lss
    sout[SROW_X, k] = s[XS_X]
    sout[SROW_XD, k] = s[XS_XD]
    sout[SROW_XDD, k] = xdd
    sout[SROW_THRUST, k] = thrust
    sout[SROW_MTB, k] = sp[SP_HUB] * (thrust - sp[SP_MT] * xdd)
    sout[SROW_BETA_CMD, k] = beta
    sout[SROW_BETA_RATE, k] = s[XS_BETA_RATE]


# =====================================================================
# Limits, iP, PI
# =====================================================================

@kernel
def limit(u, u_prev, u_min, u_max, max_step):
    """Clip `u` to u_prev ± max_step (``inf``: no rate limit), then to
    [u_min, u_max]."""
    u = min(max(u, u_prev - max_step), u_prev + max_step)
    return min(max(u, u_min), u_max)


@kernel
def ip_estimate(a, b, alpha, y_win, u_win, y):
    """Direct O(N) estimate F = Σ a_j y_{k−N+j} − α Σ b_i u_{k−N+i}.

    `y_win` (y_{k−N}, …, y_{k−1}) and `u_win` (u_{k−N}, …, u_{k−1}) are
    contiguous arrays of N values, `y` is y_k; `a` has N + 1 weights.
    """
    n = y_win.shape[0]
    return np.dot(a[:n], y_win) + a[n] * y - alpha * np.dot(b, u_win)


@kernel
def ip_law(f_est, y, y_ref, y_ref_prev, k_p, alpha, dt, ref_derivative):
    """The iP law u = −(F_est − dy*/dt + K_P (y − y*)) / α (unlimited);
    dy*/dt is the backward difference when `ref_derivative`, else 0."""
    ydot_ref = (y_ref - y_ref_prev) / dt if ref_derivative else 0.0
    return -(f_est - ydot_ref + k_p * (y - y_ref)) / alpha


@kernel
def ip_sliding_sums(y_win, u_win, sums):
    """Fill ``sums[0:5]`` with Σy, Σ j y, Σu, Σ i u, Σ i² u over the
    windows (indices from 0, oldest first): the re-synchronisation of the
    O(1) estimator."""
    sy0 = 0.0
    sy1 = 0.0
    su0 = 0.0
    su1 = 0.0
    su2 = 0.0
    for j in range(y_win.shape[0]):
        fj = float(j)
        sy0 += y_win[j]
        sy1 += fj * y_win[j]
        su0 += u_win[j]
        su1 += fj * u_win[j]
        su2 += fj * fj * u_win[j]
    sums[0] = sy0
    sums[1] = sy1
    sums[2] = su0
    sums[3] = su1
    sums[4] = su2


@kernel
def ip_sliding_push(sums, n, y_old, y_new, u_old, u_new):
    """Update the sums of :func:`ip_sliding_sums` when the windows drop
    their oldest values (y_old, u_old) and append (y_new, u_new)."""
    nm1 = float(n - 1)
    sy0 = sums[0] - y_old
    sums[1] = sums[1] - sy0 + nm1 * y_new
    sums[0] = sy0 + y_new
    su0 = sums[2] - u_old
    sums[4] = sums[4] - 2.0 * sums[3] + su0 + nm1 * nm1 * u_new
    sums[3] = sums[3] - su0 + nm1 * u_new
    sums[2] = su0 + u_new


@kernel
def ip_sliding_estimate(estimator, n, dt, alpha, sums, y_oldest, y):
    """O(1) estimate of F from the sliding sums.

    Algebraic: a_j = (j − N/2)/(dt S), b_i = (N − i)(i + 1)/(2 S), with
    S = Σ_{j=0}^{N} (j − N/2)² — the weights of the direct form
    (:func:`windctl.control.ip_design`) written as polynomials in the
    window index.  Mean: F = (y_k − y_{k−N})/τ − α Σu/N.
    """
    fn = float(n)
    if estimator == EST_MEAN:
        return (y - y_oldest) / (fn * dt) - alpha * (sums[2] / fn)
    s = fn * (fn + 1.0) * (fn + 2.0) / 12.0
    fy = ((sums[1] - 0.5 * fn * sums[0]) + 0.5 * fn * y) / (dt * s)
    fu = (fn * sums[2] + (fn - 1.0) * sums[3] - sums[4]) / (2.0 * s)
    return fy - alpha * fu


@kernel
def pi_law(integral_prev, u_prev, y, y_ref, kp, ki, dt, u_min, u_max,
           max_step):
    """(applied u, unsaturated u, candidate integral, error) of the PI
    u = K_p e + I, I = I_prev + K_i dt e, e = y − y*."""
    e = y - y_ref
    integral = integral_prev + ki * dt * e
    raw = kp * e + integral
    return limit(raw, u_prev, u_min, u_max, max_step), raw, integral, e


@kernel
def pi_integral(integral_prev, integral, out, raw, e, ki, dt, anti_windup,
                tracking_time):
    """The PI's next integral term with anti-windup (``AW_*`` code)."""
    if anti_windup == AW_CLAMPING:
        if out != raw and (raw - out) * ki * e > 0:
            return integral_prev       # frozen: would wind up further
        return integral
    if anti_windup == AW_BACK:
        return integral + dt / tracking_time * (out - raw)
    return integral


# =====================================================================
# Actuator, sensor, references
# =====================================================================

@kernel
def torque_fault(t, tg_cmd, kind, value, t_fault):
    """Applied torque: T_cmd before t_fault (or without fault), then
    k·T_cmd (efficiency) or T_cmd − b (bias)."""
    if kind == FAULT_NONE or t < t_fault:
        return tg_cmd
    if kind == FAULT_EFFICIENCY:
        return value * tg_cmd
    return tg_cmd - value


@kernel
def power_measurement(tg_prev, omega, tp):
    """Sampled electrical power η T_g(k−1) ω(k) (W), η the generator
    efficiency ``tp[TP_EFFICIENCY]`` of the turbine parameter array."""
    return tp[TP_EFFICIENCY] * tg_prev * omega


@kernel
def speed_reference(v, gain):
    """ω* = (λ_opt / R) V."""
    return gain * v


@kernel
def filtered_reference(prev, v, gain, a):
    """Low-pass ω*: a ω*_{k−1} + (1 − a) (λ_opt/R) V_k, a = exp(−dt/τ)."""
    return a * prev + (1 - a) * gain * v


# =====================================================================
# The sampled loop
# =====================================================================

@kernel
def _ctrl_output(kind, prm, a, b, ybuf, ubuf, st, y, y_ref):
    """(applied u, F_est or NaN, unlimited u) of a controller at sample k
    (python-control order: from the state at k and the inputs at k)."""
    if kind == CTRL_IP:
        n = int(prm[IP_N])
        head = int(st[IS_HEAD])
        u_prev = ubuf[head + n - 1]
        if prm[IP_SLIDING] != 0.0:
            f = ip_sliding_estimate(int(prm[IP_EST]), n, prm[IP_DT],
                                    prm[IP_ALPHA], st[IS_SY0:IS_SU2 + 1],
                                    ybuf[head], y)
        else:
            f = ip_estimate(a, b, prm[IP_ALPHA], ybuf[head:head + n],
                            ubuf[head:head + n], y)
        cmd = ip_law(f, y, y_ref, st[IS_YREF], prm[IP_KP], prm[IP_ALPHA],
                     prm[IP_DT], prm[IP_REFDERIV] != 0.0)
        return limit(cmd, u_prev, prm[IP_UMIN], prm[IP_UMAX],
                     prm[IP_MAXSTEP]), f, cmd
    out, raw, integral, e = pi_law(st[0], st[1], y, y_ref, prm[PI_KP],
                                   prm[PI_KI], prm[PI_DT], prm[PI_UMIN],
                                   prm[PI_UMAX], prm[PI_MAXSTEP])
    return out, math.nan, raw


@kernel
def _ctrl_update(kind, prm, ybuf, ubuf, st, y, y_ref, out):
    """Advance a controller's state past sample k (applied output `out`);
    returns the new integral (PI) or 0.0."""
    if kind == CTRL_IP:
        n = int(prm[IP_N])
        head = int(st[IS_HEAD])
        y_old = ybuf[head]
        u_old = ubuf[head]
        ybuf[head] = y
        ybuf[head + n] = y
        ubuf[head] = out
        ubuf[head + n] = out
        head = (head + 1) % n
        st[IS_HEAD] = head
        st[IS_YREF] = y_ref
        if prm[IP_SLIDING] != 0.0:
            count = st[IS_COUNT] + 1.0
            if count >= n:             # re-synchronise once per window
                ip_sliding_sums(ybuf[head:head + n], ubuf[head:head + n],
                                st[IS_SY0:IS_SU2 + 1])
                count = 0.0
            else:
                ip_sliding_push(st[IS_SY0:IS_SU2 + 1], n, y_old, y, u_old,
                                out)
            st[IS_COUNT] = count
        return 0.0
    _, raw, integral, e = pi_law(st[0], st[1], y, y_ref, prm[PI_KP],
                                 prm[PI_KI], prm[PI_DT], prm[PI_UMIN],
                                 prm[PI_UMAX], prm[PI_MAXSTEP])
    st[0] = pi_integral(st[0], integral, out, raw, e, prm[PI_KI],
                        prm[PI_DT], int(prm[PI_AW]), prm[PI_TT])
    st[1] = out
    return st[0]


@kernel
def run_loop(loop_kind, t, v, beta_in, pitch_lo, pitch_hi, omega0, tp,
             cp_kind, cp_coeffs,
             substeps, ref_gain, ref_a, ref_state0, omega_ref, power_ref,
             fault_kind, fault_value, fault_time, sensor0,
             p_kind, p_prm, p_a, p_b, p_ybuf, p_ubuf, p_st,
             q_kind, q_prm, q_a, q_b, q_ybuf, q_ubuf, q_st, out, sp,
             ct_coeffs, xs, wk, sout):
    """Run a low-wind (``LOOP_LOW``) or high-wind (``LOOP_HIGH``) loop.

    The evaluation order is python-control's for a discrete interconnected
    system: at each sample k the outputs from the state at k and the
    input at k, then every state's update.  Controller ``p`` is the pitch
    (high wind only), ``q`` the torque controller; their states are
    updated in place.  `ref_a` < 0 means no ω* filter.  In low wind the
    pitch is `beta_in` (held), or with `pitch_lo` < `pitch_hi` (not NaN)
    the best pitch in [pitch_lo, pitch_hi] at the tip-speed ratio of the
    sample (:func:`optimal_pitch`).  Signals go to the
    rows ``ROW_*`` of `out` (shape (N_ROWS, len(t))).  A structured
    turbine (``sp``, ``xs``, ``wk``, ``sout``) as in :func:`run_envelope`:
    the controllers and the power sensor measure ω_g, the optimal pitch
    sees λ at the relative wind; `omega0` is not used then.

    Returns
    -------
    (block, signal, k, value, offset) : (int, int, int, float, float)
        block 0 on success; else the ``BLK_*`` block whose output (signal:
        a ``ROW_*`` row, or a ``DOM_*`` code for the turbine) left the
        domain at sample k (+ offset s within the sample).
    """
    dt = t[1] - t[0]
    omega = omega0
    ref_state = ref_state0
    tg_prev = sensor0
    structured = int(sp[SP_CODE]) != 0
    for k in range(t.shape[0]):
        tk = t[k]
        vk = v[k]
        if structured:
            omega = xs[XS_OMEGA]
            w_meas = xs[XS_OMEGA_G]
            v_rot = vk - xs[XS_XD] if int(sp[SP_CODE]) & SP_TOWER else vk
        else:
            w_meas = omega
            v_rot = vk
        # --- outputs at k ------------------------------------------
        if loop_kind == LOOP_LOW:
            if ref_a < 0.0:
                w_ref = speed_reference(vk, ref_gain)
            else:
                w_ref = filtered_reference(ref_state, vk, ref_gain, ref_a)
            if not math.isfinite(w_ref):
                return BLK_REFERENCE, ROW_OMEGA_REF, k, w_ref, 0.0
            beta = beta_in[k]
            if pitch_lo < pitch_hi and omega > 0.0 and v_rot > 0.0:
                beta = optimal_pitch(cp_kind, cp_coeffs,
                                     tp[TP_RADIUS] * omega / v_rot, pitch_lo,
                                     pitch_hi)
            pe_meas = math.nan
            pitch_f = math.nan
            y_q, y_q_ref = w_meas, w_ref
        else:
            w_ref = omega_ref
            beta, pitch_f, raw = _ctrl_output(p_kind, p_prm, p_a, p_b,
                                              p_ybuf, p_ubuf, p_st, w_meas,
                                              w_ref)
            if not (math.isfinite(raw) and math.isfinite(beta)):
                return BLK_PITCH, ROW_BETA, k, raw, 0.0
            if p_kind == CTRL_IP and not math.isfinite(pitch_f):
                return BLK_PITCH, ROW_PITCH_F, k, pitch_f, 0.0
            pe_meas = power_measurement(tg_prev, w_meas, tp)
            if not math.isfinite(pe_meas):
                return BLK_SENSOR, ROW_PE_MEAS, k, pe_meas, 0.0
            y_q, y_q_ref = pe_meas, power_ref
        tg_cmd, torque_f, raw = _ctrl_output(q_kind, q_prm, q_a, q_b,
                                             q_ybuf, q_ubuf, q_st, y_q,
                                             y_q_ref)
        if not (math.isfinite(raw) and math.isfinite(tg_cmd)):
            return BLK_TORQUE, ROW_TG_CMD, k, raw, 0.0
        if q_kind == CTRL_IP and not math.isfinite(torque_f):
            return BLK_TORQUE, ROW_TORQUE_F, k, torque_f, 0.0
        tg = torque_fault(tk, tg_cmd, fault_kind, fault_value, fault_time)
        if not math.isfinite(tg):
            return BLK_ACTUATOR, ROW_TG, k, tg, 0.0
        if structured:
            code = struct_domain(xs, vk, tg, beta, tp, sp)
            if code != DOM_OK:
                return (BLK_TURBINE, code, k,
                        struct_domain_value(code, xs, vk, tg, beta, sp), 0.0)
            lam, tt, pt, t_lss, thrust, xdd, dw, dwg = struct_outputs(
                xs, vk, tg, beta, tp, cp_kind, cp_coeffs, sp, ct_coeffs)
            struct_store(sout, k, xs, t_lss, thrust, xdd, tp, sp, beta)
        else:
            code = turbine_domain(omega, vk, tg, beta, tp)
            if code != DOM_OK:
                return (BLK_TURBINE, code, k,
                        domain_value(code, omega, vk, tg, beta), 0.0)
            lam, tt, pt = turbine_aero(omega, vk, beta, tp, cp_kind,
                                       cp_coeffs)
        out[ROW_OMEGA, k] = omega
        out[ROW_OMEGA_REF, k] = w_ref
        out[ROW_PE, k] = tp[TP_EFFICIENCY] * tg * w_meas
        out[ROW_PE_MEAS, k] = pe_meas
        out[ROW_PE_REF, k] = power_ref
        out[ROW_PT, k] = pt
        out[ROW_TG_CMD, k] = tg_cmd
        out[ROW_TG, k] = tg
        out[ROW_BETA, k] = struct_pitch(xs, beta, sp) if structured \
            else beta
        out[ROW_TT, k] = tt
        out[ROW_LAMBDA, k] = lam
        out[ROW_PITCH_F, k] = pitch_f
        out[ROW_TORQUE_F, k] = torque_f
        if k == t.shape[0] - 1:
            break
        # --- updates ------------------------------------------------
        omega_next, code, value, offset = plant_step(
            structured, omega, xs, vk, tg, beta, dt, substeps, tp, cp_kind,
            cp_coeffs, sp, ct_coeffs, wk)
        if code != DOM_OK:
            return BLK_TURBINE, code, k, value, offset
        if loop_kind == LOOP_HIGH:
            _ctrl_update(p_kind, p_prm, p_ybuf, p_ubuf, p_st, w_meas, w_ref,
                         beta)
            tg_prev = tg
        else:
            ref_state = w_ref
        _ctrl_update(q_kind, q_prm, q_ybuf, q_ubuf, q_st, y_q, y_q_ref,
                     tg_cmd)
        omega = omega_next
    return BLK_NONE, 0, 0, 0.0, 0.0


# =====================================================================
# The full-envelope controller (torque and pitch with switching)
# =====================================================================

# --- envelope parameter array (EnvelopeControl.parameter_array) --------
# names of TurbineParams' attributes where the slot is one; torque_step,
# pitch_step the rate limits per sample, K the region-2 gain, speed_gain
# λ_opt/R of the tracking reference, *_code the TLAW_* / TQ_* codes,
# torque_kp/ki the torque PI's gains, *_kind the laws' CTRL_* kinds,
# alpha_scheduled 1.0 when the pitch iP's α is scheduled on (sb, skp);
# ROSCO's options (0 off): speed_filter_code the generator-speed low-pass
# filter's order (F_LPFType, LPF_* codes) with its corner frequency
# (rad/s) and damping, min_pitch_code 1.0 for the minimum-pitch table
# (pw, pb) on the wind low-pass filtered at wind_filter_corner (rad/s),
# smoothing 1.0 for set-point smoothing with its gains and corner
# frequency (SS_VSGain, SS_PCGain, F_SSCornerFreq), notch 1.0 for
# ROSCO's notch filter on the (low-pass filtered) speed, with its
# frequency (rad/s) and damping constants (F_NotchFreqs, F_NotchBetaNum,
# F_NotchBetaDen); estimator_code the wind estimate (WE_* codes: WE_HUB
# the filtered hub wind, WE_EKF ROSCO's extended Kalman filter, WE_II its
# immersion and invariance estimator, with their parameters in `wp`),
# tsr_tracking 1.0 for ROSCO's TSR tracking torque (baseline torque mode:
# a PI on ω − ω_ref, ω_ref = speed_gain · v̂
# low-pass filtered at reference_corner, rad/s, in [ω_min, ω_rated])
EP_FIELDS = ("dt", "omega_rated", "torque_rated", "torque_max",
             "power_rated", "generator_efficiency", "pitch_min", "pitch_max",
             "torque_step", "pitch_step", "K", "omega_min", "speed_gain",
             "torque_law_code", "torque_mode_code", "torque_kp", "torque_ki",
             "pitch_kind", "torque_kind", "alpha_scheduled",
             "speed_filter_code", "speed_filter_corner",
             "speed_filter_damping", "min_pitch_code", "wind_filter_corner",
             "smoothing", "smoothing_vs_gain", "smoothing_pc_gain",
             "smoothing_corner", "notch", "notch_frequency",
             "notch_beta_num", "notch_beta_den", "estimator_code",
             "tsr_tracking", "reference_corner")
EP_DT = EP_FIELDS.index("dt")
EP_WRATED = EP_FIELDS.index("omega_rated")
EP_TRATED = EP_FIELDS.index("torque_rated")
EP_TMAX = EP_FIELDS.index("torque_max")
EP_PRATED = EP_FIELDS.index("power_rated")
EP_ETA = EP_FIELDS.index("generator_efficiency")
EP_BMIN = EP_FIELDS.index("pitch_min")
EP_BMAX = EP_FIELDS.index("pitch_max")
EP_TSTEP = EP_FIELDS.index("torque_step")
EP_BSTEP = EP_FIELDS.index("pitch_step")
EP_K = EP_FIELDS.index("K")
EP_WMIN = EP_FIELDS.index("omega_min")
EP_LAMR = EP_FIELDS.index("speed_gain")
EP_TLAW = EP_FIELDS.index("torque_law_code")
EP_TMODE = EP_FIELDS.index("torque_mode_code")
EP_QKP = EP_FIELDS.index("torque_kp")
EP_QKI = EP_FIELDS.index("torque_ki")
EP_PKIND = EP_FIELDS.index("pitch_kind")
EP_QKIND = EP_FIELDS.index("torque_kind")
EP_PALPHA = EP_FIELDS.index("alpha_scheduled")
EP_LPF = EP_FIELDS.index("speed_filter_code")
EP_LPF_W = EP_FIELDS.index("speed_filter_corner")
EP_LPF_Z = EP_FIELDS.index("speed_filter_damping")
EP_MINPITCH = EP_FIELDS.index("min_pitch_code")
EP_WIND_W = EP_FIELDS.index("wind_filter_corner")
EP_SS = EP_FIELDS.index("smoothing")
EP_SS_VS = EP_FIELDS.index("smoothing_vs_gain")
EP_SS_PC = EP_FIELDS.index("smoothing_pc_gain")
EP_SS_W = EP_FIELDS.index("smoothing_corner")
EP_NOTCH = EP_FIELDS.index("notch")
EP_NOTCH_W = EP_FIELDS.index("notch_frequency")
EP_NOTCH_BN = EP_FIELDS.index("notch_beta_num")
EP_NOTCH_BD = EP_FIELDS.index("notch_beta_den")
EP_WE = EP_FIELDS.index("estimator_code")
EP_TSR = EP_FIELDS.index("tsr_tracking")
EP_REF_W = EP_FIELDS.index("reference_corner")
EP_SIZE = len(EP_FIELDS)
TLAW_POWER, TLAW_TORQUE = 0, 1          # region-3 torque law
TQ_BASELINE, TQ_TRACK = 0, 1            # below-rated torque law
LPF_NONE, LPF_FIRST, LPF_SECOND = 0, 1, 2   # ROSCO's F_LPFType (0: off)
WE_HUB, WE_II, WE_EKF = 0, 1, 2         # ROSCO's WE_Mode (0: hub wind)
#: ROSCO's normalisation of the pitch in set-point smoothing (rad).
SS_PITCH_SCALE = 0.524
#: ROSCO's filter of the measured pitch for gain scheduling: corner
#: frequency a quarter of the speed filter's, damping 0.7.
PITCH_FILTER_RATIO = 0.25
PITCH_FILTER_DAMPING = 0.7
# --- envelope controller state: previous T_g, β; the integrals of the
# torque PI, the pitch PI and the region-1.5 minimum-speed PI; the last
# inputs (x1, x2) and outputs (y1, y2) of ROSCO's filters (speed, pitch,
# wind, set-point shift, notch; the last torque command's filter and the
# TSR tracking reference's filter), NaN before the first update (the
# filter then starts at its input, as ROSCO's at its first call) ---------
ES_FIELDS = ("tg", "beta", "torque_integral", "pitch_integral",
             "min_speed_integral",
             "speed_x1", "speed_x2", "speed_y1", "speed_y2",
             "pitchf_x1", "pitchf_x2", "pitchf_y1", "pitchf_y2",
             "wind_x1", "wind_y1", "shift_x1", "shift_y1",
             "notch_x1", "notch_x2", "notch_y1", "notch_y2",
             "torquef_x1", "torquef_x2", "torquef_y1", "torquef_y2",
             "reference_x1", "reference_y1")
ES_TG = ES_FIELDS.index("tg")
ES_BETA = ES_FIELDS.index("beta")
ES_QI = ES_FIELDS.index("torque_integral")
ES_PI = ES_FIELDS.index("pitch_integral")
ES_MI = ES_FIELDS.index("min_speed_integral")
# (each filter's slots are contiguous: x1, x2, y1, y2 or x1, y1)
ES_SX1 = ES_FIELDS.index("speed_x1")
ES_SX2 = ES_FIELDS.index("speed_x2")
ES_SY1 = ES_FIELDS.index("speed_y1")
ES_SY2 = ES_FIELDS.index("speed_y2")
ES_PX1 = ES_FIELDS.index("pitchf_x1")
ES_PX2 = ES_FIELDS.index("pitchf_x2")
ES_PY1 = ES_FIELDS.index("pitchf_y1")
ES_PY2 = ES_FIELDS.index("pitchf_y2")
ES_WX1 = ES_FIELDS.index("wind_x1")
ES_WY1 = ES_FIELDS.index("wind_y1")
ES_DX1 = ES_FIELDS.index("shift_x1")
ES_DY1 = ES_FIELDS.index("shift_y1")
ES_NX1 = ES_FIELDS.index("notch_x1")
ES_NX2 = ES_FIELDS.index("notch_x2")
ES_NY1 = ES_FIELDS.index("notch_y1")
ES_NY2 = ES_FIELDS.index("notch_y2")
ES_TX1 = ES_FIELDS.index("torquef_x1")
ES_TX2 = ES_FIELDS.index("torquef_x2")
ES_TY1 = ES_FIELDS.index("torquef_y1")
ES_TY2 = ES_FIELDS.index("torquef_y2")
ES_RX1 = ES_FIELDS.index("reference_x1")
ES_RY1 = ES_FIELDS.index("reference_y1")
ES_SIZE = len(ES_FIELDS)
# --- the wind estimator's state (ekf_wind_step): the filter's (ω̂, v_t,
# v_m), covariance P (row by row) and gain K, the last estimate, the
# inputs' range flag (ROSCO's WE_Op), the hub wind filter's last input
# and output, and the immersion and invariance estimator's integral
# (WE_VwI); NaN before the first call ------------------------------------
WS_FIELDS = ("omega", "v_t", "v_m", "p11", "p12", "p13", "p21", "p22",
             "p23", "p31", "p32", "p33", "k1", "k2", "k3", "v_hat", "op",
             "hub_x1", "hub_y1", "v_integral")
WS_OMEGA = WS_FIELDS.index("omega")
WS_VT = WS_FIELDS.index("v_t")
WS_VM = WS_FIELDS.index("v_m")
WS_P11 = WS_FIELDS.index("p11")
WS_P12 = WS_FIELDS.index("p12")
WS_P13 = WS_FIELDS.index("p13")
WS_P21 = WS_FIELDS.index("p21")
WS_P22 = WS_FIELDS.index("p22")
WS_P23 = WS_FIELDS.index("p23")
WS_P31 = WS_FIELDS.index("p31")
WS_P32 = WS_FIELDS.index("p32")
WS_P33 = WS_FIELDS.index("p33")
WS_K1 = WS_FIELDS.index("k1")
WS_K2 = WS_FIELDS.index("k2")
WS_K3 = WS_FIELDS.index("k3")
WS_VW = WS_FIELDS.index("v_hat")
WS_OP = WS_FIELDS.index("op")
WS_HX1 = WS_FIELDS.index("hub_x1")
WS_HY1 = WS_FIELDS.index("hub_y1")
WS_VI = WS_FIELDS.index("v_integral")
WS_SIZE = len(WS_FIELDS)
#: The controller arguments of :func:`env_output`, :func:`env_update` and
#: :func:`run_envelope`, in order (built by
#: :func:`windctl.control.envelope.controller_arrays`): the parameter and
#: state arrays above, the pitch schedule (sb, skp, ski), and for the
#: pitch (``p_``) and torque (``q_``) iP its parameter array (IP_FIELDS),
#: weights a and b, windows of y and u and state (IS_FIELDS); (pw, pb)
#: the minimum-pitch table (wind in m/s, pitch in deg), `wp` the wind
#: estimator's parameters (:data:`WP_FIELDS`, then its tables), `ws` its
#: state (:data:`WS_FIELDS`).
ENV_ARGS = ("ep", "sb", "skp", "ski", "pw", "pb", "wp", "es", "ws",
            "p_prm", "p_a", "p_b", "p_ybuf", "p_ubuf", "p_st",
            "q_prm", "q_a", "q_b", "q_ybuf", "q_ubuf", "q_st")
#: The arguments among :data:`ENV_ARGS` that the controller's update
#: changes: its state (the iPs' ``*_prm`` limits are rewritten at every
#: output from `ep`, so they carry no memory).
ENV_STATE = ("es", "ws", "p_ybuf", "p_ubuf", "p_st", "q_ybuf", "q_ubuf",
             "q_st")


@kernel
def interp_clamped(x, xs, ys):
    """Linear interpolation of (xs, ys) at x, constant beyond the ends
    (a gain schedule looked up on the measured pitch, as ROSCO)."""
    n = xs.shape[0]
    if n == 1 or x <= xs[0]:
        return ys[0]
    if x >= xs[n - 1]:
        return ys[n - 1]
    i = _cell(xs, 0, n, x)
    w = (x - xs[i]) / (xs[i + 1] - xs[i])
    return ys[i] + w * (ys[i + 1] - ys[i])


@kernel
def limit_rate_last(u, u_prev, u_min, u_max, max_step):
    """Clip `u` to [u_min, u_max], then to u_prev ± max_step: the rate
    limit always holds (an actuator's), the range may be left transiently
    when it moves (e.g. T_g above T_rated handed over from region 3)."""
    u = min(max(u, u_min), u_max)
    return min(max(u, u_prev - max_step), u_prev + max_step)


@kernel
def pi_saturated(integral_prev, u_prev, e, kp, ki, dt, lo, hi, max_step):
    """ROSCO's PI with integrator saturation: I = sat(I_prev + K_i dt e),
    u = sat(K_p e + I) on [lo, hi], then the rate limit
    (:func:`limit_rate_last`); returns (u, I)."""
    integral = min(max(integral_prev + ki * dt * e, lo), hi)
    return (limit_rate_last(kp * e + integral, u_prev, lo, hi, max_step),
            integral)


@kernel
def low_pass_first(x, x1, y1, corner, dt):
    """ROSCO's first-order low-pass filter (``LPFilter``, Filters.f90):
    H(s) = ω_c/(s + ω_c) by the bilinear transform,
    y = ((2 − ω_c dt) y1 + ω_c dt (x + x1))/(2 + ω_c dt), from the last
    input x1 and output y1; at the first call (y1 NaN) y = x."""
    if y1 != y1:
        return x
    wdt = corner * dt
    return ((2.0 - wdt) * y1 + wdt * (x + x1)) / (2.0 + wdt)


@kernel
def low_pass_second(x, x1, x2, y1, y2, corner, damping, dt):
    """ROSCO's second-order low-pass filter (``SecLPFilter``):
    H(s) = ω_c²/(s² + 2ζω_c s + ω_c²) by the bilinear transform, from the
    last two inputs (x1, x2) and outputs (y1, y2); at the first call (y1
    NaN) y = x."""
    if y1 != y1:
        return x
    w2 = (dt * corner) * (dt * corner)
    zw = 4.0 * damping * corner * dt
    return (w2 * (x + 2.0 * x1 + x2) - (2.0 * w2 - 8.0) * y1
            - (w2 + 4.0 - zw) * y2) / (w2 + 4.0 + zw)


@kernel
def notch_filter(x, x1, x2, y1, y2, frequency, beta_num, beta_den, dt):
    """ROSCO's notch filter (``NotchFilter``, Filters.f90):
    H(s) = (s² + 2β_num ω_n s + ω_n²)/(s² + 2β_den ω_n s + ω_n²) by the
    bilinear transform s = K (z − 1)/(z + 1), K = 2/dt, from the last two
    inputs (x1, x2) and outputs (y1, y2); at the first call (y1 NaN)
    y = x."""
    if y1 != y1:
        return x
    k2 = (2.0 / dt) * (2.0 / dt)
    w2 = frequency * frequency
    kn = 2.0 * frequency * beta_num * (2.0 / dt)
    kd = 2.0 * frequency * beta_den * (2.0 / dt)
    den = k2 + kd + w2
    return ((k2 + kn + w2) * x + (2.0 * w2 - 2.0 * k2) * (x1 - y1)
            + (k2 - kn + w2) * x2 - (k2 - kd + w2) * y2) / den


@kernel
def _filter_at(kind, x, es, i, corner, damping, dt):
    """The filter of order `kind` (``LPF_*``) whose state starts at
    ``es[i]`` (x1, x2, y1, y2) at input x."""
    if kind == LPF_FIRST:
        return low_pass_first(x, es[i], es[i + 2], corner, dt)
    if kind == LPF_SECOND:
        return low_pass_second(x, es[i], es[i + 1], es[i + 2], es[i + 3],
                               corner, damping, dt)
    return x


@kernel
def _filter_push(es, i, x, y):
    """Store input x and output y in the filter state at ``es[i]`` (a
    first call fills the older samples with x, as ROSCO's reset)."""
    first = es[i + 2] != es[i + 2]
    es[i + 1] = x if first else es[i]
    es[i + 3] = x if first else es[i + 2]
    es[i] = x
    es[i + 2] = y


@kernel
def env_filtered(ep, pw, pb, es, ws, omega, v):
    """The filtered signals of the envelope controller at one sample.

    Returns
    -------
    (omega_f, beta_f, v_f, beta_min, shift) : floats
        The speed for the laws (ω low-pass filtered, then notch filtered,
        each when on; ω itself without either), the
        pitch for the gain schedule (ROSCO's second-order filter of the
        previous pitch at a quarter of the speed filter's corner, damping
        0.7, when the speed filter is on; else the previous pitch), the
        filtered wind of the minimum-pitch table (v without it; with the
        estimator, the last estimate filtered, as ROSCO's ``WE_Vw_F``), the
        minimum pitch (the larger of fine pitch and the table at v_f; deg)
        and the set-point shift Δω (rad/s, rotor) filtered at the last
        update (0 before it).
    """
    dt = ep[EP_DT]
    kind = int(ep[EP_LPF])
    wf = _filter_at(kind, omega, es, ES_SX1, ep[EP_LPF_W], ep[EP_LPF_Z], dt)
    if ep[EP_NOTCH] != 0.0:
        wf = notch_filter(wf, es[ES_NX1], es[ES_NX2], es[ES_NY1],
                          es[ES_NY2], ep[EP_NOTCH_W], ep[EP_NOTCH_BN],
                          ep[EP_NOTCH_BD], dt)
    if kind == LPF_NONE:
        bf = es[ES_BETA]
    else:
        bf = _filter_at(LPF_SECOND, es[ES_BETA], es, ES_PX1,
                        PITCH_FILTER_RATIO * ep[EP_LPF_W],
                        PITCH_FILTER_DAMPING, dt)
    bmin = ep[EP_BMIN]
    vf = v
    if _wind_filtered(ep):
        vf = low_pass_first(_wind_input(ep, ws, v), es[ES_WX1], es[ES_WY1],
                            ep[EP_WIND_W], dt)
    if ep[EP_MINPITCH] != 0.0:
        bmin = max(bmin, interp_clamped(vf, pw, pb))
    shift = es[ES_DY1]
    if shift != shift:
        shift = 0.0
    return wf, bf, vf, bmin, shift


@kernel
def _wind_filtered(ep):
    """Whether the wind filter runs: for the minimum-pitch table, the TSR
    tracking reference or the estimator."""
    return (ep[EP_MINPITCH] != 0.0 or ep[EP_TSR] != 0.0
            or int(ep[EP_WE]) != WE_HUB)


@kernel
def _wind_input(ep, ws, v):
    """The wind filter's input: the hub wind v, or with the estimator its
    last estimate (v before the first update, as ROSCO's ``WE_Vw`` starts
    at the hub wind)."""
    if int(ep[EP_WE]) != WE_HUB and ws[WS_VW] == ws[WS_VW]:
        return ws[WS_VW]
    return v


# --- the wind estimator's parameter array `wp` (ROSCO's WE_* entries, on
# the rotor shaft): inertia J (WE_Jtot), radius R (WE_BladeRadius), air
# density (WE_RhoAir), the inputs' saturations (ROSCO's: a quarter of the
# minimum speed, 1e-4 of the rated torque, the pitch between PC_MinPit and
# the Cp table's last pitch, deg), the immersion and invariance
# estimator's gain (WE_Gamma, m/rad), then the sizes of its tables; after
# them the poles' winds (m/s) and poles (1/s) (WE_FOPoles_v, WE_FOPoles),
# the Cp table's λ and pitch (deg) vectors and Cp row by row (one row per
# λ: ROSCO's PerfFileName Cp_mat) --------------------------------------
WP_FIELDS = ("inertia", "radius", "rho", "speed_floor", "torque_floor",
             "pitch_min", "pitch_max", "gamma", "n_poles", "n_tsr",
             "n_pitch")
WP_INERTIA = WP_FIELDS.index("inertia")
WP_RADIUS = WP_FIELDS.index("radius")
WP_RHO = WP_FIELDS.index("rho")
WP_WFLOOR = WP_FIELDS.index("speed_floor")
WP_TFLOOR = WP_FIELDS.index("torque_floor")
WP_BMIN = WP_FIELDS.index("pitch_min")
WP_BMAX = WP_FIELDS.index("pitch_max")
WP_GAMMA = WP_FIELDS.index("gamma")
WP_NPOLES = WP_FIELDS.index("n_poles")
WP_NTSR = WP_FIELDS.index("n_tsr")
WP_NPITCH = WP_FIELDS.index("n_pitch")
WP_SIZE = len(WP_FIELDS)
#: The constants of ROSCO's extended Kalman filter (``WindSpeedEstimator``,
#: hard-coded there): turbulence length scale L = 6 R, turbulence intensity,
#: measurement noise R_m ((rad/s)²), process noise Q₁₁ and Q₃₃, the initial
#: covariance diagonal and the lowest initial mean wind (m/s).
EKF_LENGTH_RADII = 6.0
EKF_TURBULENCE = 0.18
EKF_MEASUREMENT_NOISE = 0.02
EKF_Q11 = 0.00001
EKF_Q33 = 2.0 ** 2.0 / 600.0
EKF_P0 = (0.01, 0.01, 1.0)
EKF_V_START = 3.0
#: The hub wind's filter of the estimator (ROSCO's ``HorWindV_F``) has the
#: corner frequency of the wind filter (``F_WECornerFreq``) over this.
EKF_HUB_RATIO = 10.0
_EPS = 2.220446049250313e-16        # Fortran's EPSILON(1.0_DbKi)


@kernel
def interp_bilinear(x, y, xs, x_off, nx, ys, y_off, ny, z, z_off):
    """ROSCO's ``interp2d``: z on the grid xs × ys (``z[z_off + i ny + j]``
    at (xs[x_off+i], ys[y_off+j])), linear in each direction, constant
    beyond the grid's edges."""
    x = min(max(x, xs[x_off]), xs[x_off + nx - 1])
    y = min(max(y, ys[y_off]), ys[y_off + ny - 1])
    i = _cell(xs, x_off, nx, x)
    j = _cell(ys, y_off, ny, y)
    x0 = xs[x_off + i]
    x1 = xs[x_off + i + 1]
    y0 = ys[y_off + j]
    y1 = ys[y_off + j + 1]
    k = z_off + i * ny + j
    f0 = (y1 - y) / (y1 - y0) * z[k] + (y - y0) / (y1 - y0) * z[k + 1]
    f1 = (y1 - y) / (y1 - y0) * z[k + ny] \
        + (y - y0) / (y1 - y0) * z[k + ny + 1]
    return (x1 - x) / (x1 - x0) * f0 + (x - x0) / (x1 - x0) * f1


@kernel
def estimator_cp(wp, lam, beta):
    """Cp of the estimator's table (``wp``) at λ and pitch β (deg), by
    ROSCO's ``interp2d`` (bilinear, constant beyond the table)."""
    n_poles = int(wp[WP_NPOLES])
    nt = int(wp[WP_NTSR])
    nb = int(wp[WP_NPITCH])
    off = WP_SIZE + 2 * n_poles
    return interp_bilinear(lam, beta, wp, off, nt, wp, off + nt, nb, wp,
                           off + nt + nb)


@kernel
def _estimator_inputs(wp, ws, out, omega, beta, torque, v, dt, hub_corner):
    """ROSCO's common part of its estimators (``WindSpeedEstimator``): the
    inputs held in range (speed, pitch, filtered torque), whether they were
    (``WE_Op``), whether the estimator restarts (first call, or ``WE_Op``
    changed), the last estimate (v at the first call) and the hub wind
    filtered (reset to the last estimate at a restart).  Copies `ws` to
    `out` and writes the flag, the hub filter and, out of range, the
    estimate (the filtered hub wind).

    Returns
    -------
    (w_in, b_in, t_in, op, restart, v_last, hub) : floats
    """
    w_in = omega
    if omega <= wp[WP_WFLOOR]:       # (ROSCO: <; = 0 with no minimum)
        w_in = wp[WP_WFLOOR] + _EPS
    b_in = min(max(beta, wp[WP_BMIN]), wp[WP_BMAX])
    t_in = max(torque, wp[WP_TFLOOR])
    first = ws[WS_OP] != ws[WS_OP]
    op = 1.0 if (b_in == beta and t_in == torque and w_in == omega) \
        else 0.0
    restart = first or op != ws[WS_OP]
    vw_last = v if first else ws[WS_VW]
    # the hub wind's filter (ROSCO's LPFilter), reset to the last estimate
    if restart:
        hx1 = vw_last
        hy1 = vw_last
    else:
        hx1 = ws[WS_HX1]
        hy1 = ws[WS_HY1]
    wdt = hub_corner * dt
    hub = 1.0 / (2.0 + wdt) * (-(wdt - 2.0) * hy1 + wdt * v + wdt * hx1)
    for r in range(WS_SIZE):
        out[r] = ws[r]
    out[WS_OP] = op
    out[WS_HX1] = v
    out[WS_HY1] = hub
    if op == 0.0:
        out[WS_VW] = hub
    return w_in, b_in, t_in, op, restart, vw_last, hub


@kernel
def ii_wind_step(wp, ws, out, omega, beta, torque, torque_f, v, dt,
                 hub_corner):
    """One sample of ROSCO's immersion and invariance wind-speed estimator
    (``WindSpeedEstimator``, ``WE_Mode = 1``), on the rotor shaft:
    İ = γ/J (T_g − T_aero(ω, v̂(k−1), β)), v̂ = I + γ ω, γ the adaption
    gain (``WE_Gamma``, ``wp``); I starts at v − γ ω (the first call, `ws`
    NaN).  Its inputs' range and the hub wind's filter as
    :func:`ekf_wind_step` (ROSCO's common part: the filtered torque
    `torque_f` is checked; the law takes the last torque `torque`).

    Returns
    -------
    v_hat : float
        The estimate (m/s; ROSCO's ``WE_Vw``).
    """
    first = ws[WS_OP] != ws[WS_OP]
    w_in, b_in, t_in, op, restart, vw_last, hub = _estimator_inputs(
        wp, ws, out, omega, beta, torque_f, v, dt, hub_corner)
    vi = v - wp[WP_GAMMA] * omega if first else ws[WS_VI]
    out[WS_VI] = vi
    if op == 0.0:
        return hub
    R = wp[WP_RADIUS]
    w_est = max(vw_last, _EPS)
    cp = estimator_cp(wp, omega * R / w_est, beta)
    tau = max(0.5 * (wp[WP_RHO] * math.pi * R ** 2)
              * (vw_last ** 3 / omega) * cp, 0.0)
    vi = vi + wp[WP_GAMMA] / wp[WP_INERTIA] * (torque - tau) * dt
    out[WS_VI] = vi
    v_hat = vi + wp[WP_GAMMA] * omega
    out[WS_VW] = v_hat
    return v_hat


@kernel
def ekf_wind_step(wp, ws, out, omega, beta, torque, v, dt, hub_corner):
    """One sample of ROSCO's extended Kalman filter wind-speed estimator
    (``WindSpeedEstimator``, ``WE_Mode = 2``), on the rotor shaft.

    The estimator's state `ws` (:data:`WS_FIELDS`) holds the filter's
    state (ω̂, v_t, v_m), covariance P (row by row) and gain K,
    the last estimate, whether the inputs were in range at the last call
    (ROSCO's ``WE_Op``) and the last input and output of the hub wind's
    filter; the next state goes to `out` (which may be `ws`: all is read
    first).  Model: J ω̇ = T_aero(ω, v_t + v_m, β) −
    T_g, v̇_t = −π v_m/(2L) v_t, v̇_m = 0, the measurement the speed;
    prediction by one Euler step of dt, then the measurement update with
    the innovation ω − ω̂(k−1) (ROSCO's).  As ROSCO: the inputs are held
    in range (speed above a quarter of the minimum speed, pitch between
    fine pitch and the Cp table's last pitch, torque above 1e-4 of the
    rated torque); while one is out of range the estimate is the hub wind
    low-pass filtered at `hub_corner` (ROSCO's ``HorWindV_F``), and the
    filter restarts when they come back (and at the first call, `ws`
    NaN) at ω̂ = ω, v_t = 0, v_m = max(that filtered wind, 3 m/s),
    P = diag(0.01, 0.01, 1).

    Parameters
    ----------
    wp : ndarray
        :data:`WP_FIELDS` and the tables.
    ws, out : ndarray
        The state now and the next (:data:`WS_FIELDS`; may be one array).
    omega : float
        Rotor speed (rad/s), low-pass filtered (ROSCO's ``RotSpeedF``).
    beta : float
        Pitch (deg), the last command (``BlPitchCMeas``).
    torque : float
        Generator torque on the rotor shaft (N·m), the last command
        filtered (ROSCO's ``VS_LastGenTrqF`` times the gearbox ratio).
    v : float
        Hub wind (m/s).
    dt : float
        Sample period (s).
    hub_corner : float
        Corner frequency (rad/s) of the hub wind's filter (ROSCO's
        ``F_WECornerFreq``/10).

    Returns
    -------
    v_hat : float
        The estimate (m/s; ROSCO's ``WE_Vw``).
    """
    w_in, b_in, t_in, op, restart, vw_last, hub = _estimator_inputs(
        wp, ws, out, omega, beta, torque, v, dt, hub_corner)
    if op == 0.0:
        return hub
    if restart:
        vm = max(hub, EKF_V_START)
        out[0] = w_in
        out[1] = 0.0
        out[2] = vm
        for r in range(12):
            out[3 + r] = 0.0
        out[3] = EKF_P0[0]
        out[7] = EKF_P0[1]
        out[11] = EKF_P0[2]
        out[WS_VW] = vm
        return vm
    om = ws[0]
    vt = ws[1]
    vm = ws[2]
    p11, p12, p13 = ws[3], ws[4], ws[5]
    p21, p22, p23 = ws[6], ws[7], ws[8]
    p31, p32, p33 = ws[9], ws[10], ws[11]
    k1, k2, k3 = ws[12], ws[13], ws[14]
    J = wp[WP_INERTIA]
    R = wp[WP_RADIUS]
    rho = wp[WP_RHO]
    length = EKF_LENGTH_RADII * R
    vh = vt + vm
    n_poles = int(wp[WP_NPOLES])
    a_op = interp_clamped(vh, wp[WP_SIZE:WP_SIZE + n_poles],
                          wp[WP_SIZE + n_poles:WP_SIZE + 2 * n_poles])
    cp_op = max(0.0, estimator_cp(wp, max(w_in, _EPS) * R / vh, b_in))
    f12 = 1.0 / (2.0 * J) * rho * math.pi * R ** 2.0 * 1.0 / om * 3.0 \
        * cp_op * vh ** 2.0
    f13 = f12
    f22 = -math.pi * vm / (2.0 * length)
    f23 = -math.pi * vt / (2.0 * length)
    q22 = (math.pi * vm ** 3.0 * EKF_TURBULENCE ** 2.0) / length
    # aerodynamic torque at the last estimate (ROSCO's AeroDynTorque)
    cp = estimator_cp(wp, w_in * R / max(vw_last, _EPS), b_in)
    tau = max(0.5 * (rho * math.pi * R ** 2) * (vw_last ** 3 / w_in) * cp,
              0.0)
    a = math.pi * vm / (2.0 * length)
    om_p = om + dt * (1.0 / J * (tau - t_in))
    vt_p = vt + dt * (-a * vt)
    vm_p = vm
    # P += dt (F P + P Fᵀ + Q − K R_m Kᵀ), F = [[a_op f12 f13] [0 f22 f23]
    # [0 0 0]]
    fp11 = a_op * p11 + f12 * p21 + f13 * p31
    fp12 = a_op * p12 + f12 * p22 + f13 * p32
    fp13 = a_op * p13 + f12 * p23 + f13 * p33
    fp21 = f22 * p21 + f23 * p31
    fp22 = f22 * p22 + f23 * p32
    fp23 = f22 * p23 + f23 * p33
    pf11 = p11 * a_op + p12 * f12 + p13 * f13
    pf12 = p12 * f22 + p13 * f23
    pf21 = p21 * a_op + p22 * f12 + p23 * f13
    pf22 = p22 * f22 + p23 * f23
    pf31 = p31 * a_op + p32 * f12 + p33 * f13
    pf32 = p32 * f22 + p33 * f23
    rm = EKF_MEASUREMENT_NOISE
    n11 = p11 + dt * (fp11 + pf11 + EKF_Q11 - k1 * rm * k1)
    n12 = p12 + dt * (fp12 + pf12 - k1 * rm * k2)
    n13 = p13 + dt * (fp13 - k1 * rm * k3)
    n21 = p21 + dt * (fp21 + pf21 - k2 * rm * k1)
    n22 = p22 + dt * (fp22 + pf22 + q22 - k2 * rm * k2)
    n23 = p23 + dt * (fp23 - k2 * rm * k3)
    n31 = p31 + dt * (pf31 - k3 * rm * k1)
    n32 = p32 + dt * (pf32 - k3 * rm * k2)
    n33 = p33 + dt * (EKF_Q33 - k3 * rm * k3)
    # measurement update (H = [1 0 0]): K = P Hᵀ/(H P Hᵀ + R_m),
    # x += K (ω − ω̂(k−1)), P = (I − K H) P
    s = n11 + rm
    k1 = n11 / s
    k2 = n21 / s
    k3 = n31 / s
    e = w_in - om
    om_n = om_p + k1 * e
    vt_n = vt_p + k2 * e
    vm_n = vm_p + k3 * e
    out[3] = (1.0 - k1) * n11
    out[4] = (1.0 - k1) * n12
    out[5] = (1.0 - k1) * n13
    out[6] = -k2 * n11 + n21
    out[7] = -k2 * n12 + n22
    out[8] = -k2 * n13 + n23
    out[9] = -k3 * n11 + n31
    out[10] = -k3 * n12 + n32
    out[11] = -k3 * n13 + n33
    out[12] = k1
    out[13] = k2
    out[14] = k3
    om_n = max(om_n, _EPS)
    vh_n = vt_n + vm_n
    if vh_n != vh_n:
        om_n = w_in
        vt_n = 0.0
        vm_n = v
        vh_n = v
    out[0] = om_n
    out[1] = vt_n
    out[2] = vm_n
    out[WS_VW] = vh_n
    return vh_n


@kernel
def env_wind_estimate(ep, wp, es, ws, omega, v, out):
    """The wind estimate of the envelope controller at one sample (m/s):
    ROSCO's extended Kalman filter (:func:`ekf_wind_step`) or immersion and
    invariance estimator (:func:`ii_wind_step`) on the state `ws` (the next
    state to `out`), fed with the low-pass filtered speed (without the
    notch, as ROSCO's ``RotSpeedF``), the last pitch command and the last
    torque command filtered by ROSCO's second-order filter at the speed
    filter's corner (damping 0.7; unfiltered with the speed filter off;
    the I&I law takes it unfiltered); NaN with the hub estimator."""
    code = int(ep[EP_WE])
    if code == WE_HUB:
        return math.nan
    kind = int(ep[EP_LPF])
    dt = ep[EP_DT]
    wl = _filter_at(kind, omega, es, ES_SX1, ep[EP_LPF_W], ep[EP_LPF_Z], dt)
    tq = es[ES_TG]
    if kind != LPF_NONE:
        tq = _filter_at(LPF_SECOND, tq, es, ES_TX1, ep[EP_LPF_W],
                        PITCH_FILTER_DAMPING, dt)
    if code == WE_II:
        return ii_wind_step(wp, ws, out, wl, es[ES_BETA], es[ES_TG], tq, v,
                            dt, ep[EP_WIND_W] / EKF_HUB_RATIO)
    return ekf_wind_step(wp, ws, out, wl, es[ES_BETA], tq, v, dt,
                         ep[EP_WIND_W] / EKF_HUB_RATIO)


@kernel
def smoothing_shift(beta, beta_min, power, ep):
    """ROSCO's set-point shift before its filter (``SetpointSmoother``):
    Δω = ((β − β_min)/0.524 rad · SS_VSGain − (P_rated − P)/P_rated ·
    SS_PCGain) ω_rated (rad/s; β in deg); Δω > 0 lowers the torque loop's
    reference, Δω < 0 raises the pitch loop's."""
    return ((beta - beta_min) * (math.pi / 180.0) / SS_PITCH_SCALE
            * ep[EP_SS_VS] - (ep[EP_PRATED] - power) / ep[EP_PRATED]
            * ep[EP_SS_PC]) * ep[EP_WRATED]


@kernel
def env_output(ep, sb, skp, ski, pw, pb, wp, es, ws, p_prm, p_a, p_b,
               p_ybuf, p_ubuf, p_st, q_prm, q_a, q_b, q_ybuf, q_ubuf, q_st,
               omega, v, ext_tg, ext_beta):
    """Torque and pitch commands of the full-envelope controller at one
    sample (no state change except the iPs' limits in ``*_prm``).

    Switching rule ("fine pitch ⇒ torque loop", with the converse): the
    torque loop acts while the previous pitch command is at fine pitch
    β_min; otherwise the region-3 torque law (constant power
    P_rated/(η ω) or constant torque T_rated) holds.  The pitch loop may
    leave fine pitch only when the torque is at rated (T_g(k−1) ≥ T_rated)
    or the pitch is already active: its upper limit is β_min otherwise.
    A law of kind ``CTRL_EXT`` is the value `ext_tg` (torque) or
    `ext_beta` (pitch) that another block computed, limited and switched
    as the built-in laws.

    ROSCO's options (each off unless set in `ep`): the laws act on the
    low-pass filtered speed and the gains are looked up on the filtered
    pitch; β_min is the larger of fine pitch and the minimum-pitch table
    (pw, pb) at the filtered wind; with set-point smoothing there is no
    switching: both loops act at every sample, the torque PI between its
    floor and the region-3 law on ω_rated − max(Δω, 0), the pitch PI on
    ω_rated − min(Δω, 0) (:func:`env_filtered`, :func:`smoothing_shift`).

    Returns
    -------
    With the estimator (``ep[EP_WE]``, parameters `wp`) the wind
    estimate v̂ is ROSCO's extended Kalman filter's or immersion and
    invariance estimator's (:func:`env_wind_estimate`), else the filtered
    hub wind.  With TSR
    tracking (``ep[EP_TSR]``, baseline torque mode) the torque PI's
    reference is ω_ref = speed_gain · v̂ low-pass filtered at
    ``reference_corner``, in [ω_min, ω_rated] (ROSCO's
    ``VS_ControlMode = 2``), its floor 0 (no K ω², no region-1.5 PI).

    Returns
    -------
    (tg, beta, w_ref, q_int, p_int, m_int, mode, v_hat) : floats
        Torque (N·m) and pitch (deg) commands, the torque loop's speed
        reference, the PIs' next integrals (torque, pitch, region-1.5
        minimum speed), mode 1.0 when the pitch is active (region 3) else
        0.0, and the wind estimate (m/s).
    """
    dt = ep[EP_DT]
    wr = ep[EP_WRATED]
    t_rated = ep[EP_TRATED]
    wf, bf, vf, bmin, shift = env_filtered(ep, pw, pb, es, ws, omega, v)
    v_hat = vf
    if int(ep[EP_WE]) != WE_HUB:
        v_hat = env_wind_estimate(ep, wp, es, ws, omega, v,
                                  np.empty(WS_SIZE))
    tg_prev = es[ES_TG]
    b_prev = es[ES_BETA]
    pitch_active = b_prev > bmin
    smoothing = ep[EP_SS] != 0.0
    if smoothing:
        upper = ep[EP_BMAX]
        p_ref = wr - min(shift, 0.0)
    else:
        upper = ep[EP_BMAX] if (pitch_active or tg_prev >= t_rated) \
            else bmin
        p_ref = wr
    # --- pitch -----------------------------------------------------------
    p_int = 0.0
    if int(ep[EP_PKIND]) == CTRL_EXT:
        beta = limit_rate_last(ext_beta, b_prev, bmin, upper, ep[EP_BSTEP])
    elif int(ep[EP_PKIND]) == CTRL_PI:
        kp = interp_clamped(bf, sb, skp)
        ki = interp_clamped(bf, sb, ski)
        beta, p_int = pi_saturated(es[ES_PI], b_prev, wf - p_ref, kp, ki,
                                   dt, bmin, upper, ep[EP_BSTEP])
    else:
        p_prm[IP_UMIN] = bmin
        p_prm[IP_UMAX] = upper
        if ep[EP_PALPHA] != 0.0:     # α scheduled on the pitch (sb, skp)
            p_prm[IP_ALPHA] = interp_clamped(bf, sb, skp)
        beta = limit_rate_last(_ctrl_output(CTRL_IP, p_prm, p_a, p_b,
                                            p_ybuf, p_ubuf, p_st, wf,
                                            p_ref)[0],
                               b_prev, bmin, upper, ep[EP_BSTEP])
    # --- torque ----------------------------------------------------------
    m_int = es[ES_MI]
    if int(ep[EP_TMODE]) == TQ_BASELINE and ep[EP_TSR] != 0.0:
        w_ref = min(max(low_pass_first(ep[EP_LAMR] * v_hat, es[ES_RX1],
                                       es[ES_RY1], ep[EP_REF_W], dt),
                        ep[EP_WMIN]), wr)
        lower = 0.0
    elif int(ep[EP_TMODE]) == TQ_BASELINE:
        w_ref = wr
        lower = ep[EP_K] * wf * wf
        if ep[EP_WMIN] > 0.0:
            # region 1.5: a second PI (same gains) on e = ω − ω_min between
            # 0 and K ω² lowers the torque's floor to hold the minimum
            # speed; above ω_min it saturates at K ω² (region 2 unchanged)
            lower, m_int = pi_saturated(es[ES_MI], lower,
                                        wf - ep[EP_WMIN], ep[EP_QKP],
                                        ep[EP_QKI], dt, 0.0, lower,
                                        math.inf)
    else:
        w_ref = min(max(ep[EP_LAMR] * v, ep[EP_WMIN]), wr)
        lower = 0.0
    if int(ep[EP_TLAW]) == TLAW_TORQUE:
        law = t_rated
    elif wf > 0.0:
        law = ep[EP_PRATED] / (ep[EP_ETA] * wf)
    else:                            # (python-control probes u = 0)
        law = ep[EP_TMAX]
    if smoothing:
        w_ref = max(w_ref - max(shift, 0.0), ep[EP_WMIN])
        t_upper = min(law, ep[EP_TMAX])
    else:
        t_upper = t_rated
    q_int = es[ES_QI]
    if pitch_active and not smoothing:
        m_int = es[ES_MI]
        tg = limit_rate_last(law, tg_prev, 0.0, ep[EP_TMAX], ep[EP_TSTEP])
        q_int = tg                   # the torque PI resumes from here
    elif int(ep[EP_QKIND]) == CTRL_EXT:
        tg = limit_rate_last(ext_tg, tg_prev, lower, t_upper, ep[EP_TSTEP])
    elif int(ep[EP_QKIND]) == CTRL_PI:
        tg, q_int = pi_saturated(es[ES_QI], tg_prev, wf - w_ref,
                                 ep[EP_QKP], ep[EP_QKI], dt, lower,
                                 t_upper, ep[EP_TSTEP])
    else:
        q_prm[IP_UMIN] = lower
        q_prm[IP_UMAX] = t_upper
        tg = limit_rate_last(_ctrl_output(CTRL_IP, q_prm, q_a, q_b, q_ybuf,
                                          q_ubuf, q_st, wf, w_ref)[0],
                             tg_prev, lower, t_upper, ep[EP_TSTEP])
    return (tg, beta, w_ref, q_int, p_int, m_int,
            1.0 if pitch_active else 0.0, v_hat)


@kernel
def env_update(ep, sb, skp, ski, pw, pb, wp, es, ws, p_prm, p_a, p_b,
               p_ybuf, p_ubuf, p_st, q_prm, q_a, q_b, q_ybuf, q_ubuf, q_st,
               omega, v, ext_tg, ext_beta):
    """Advance the full-envelope controller past one sample (in place):
    previous commands, PI integrals, the iPs' windows (fed the applied
    commands), the filters of ROSCO's options."""
    tg, beta, w_ref, q_int, p_int, m_int, mode, v_hat = env_output(
        ep, sb, skp, ski, pw, pb, wp, es, ws, p_prm, p_a, p_b, p_ybuf, p_ubuf,
        p_st, q_prm, q_a, q_b, q_ybuf, q_ubuf, q_st, omega, v, ext_tg,
        ext_beta)
    wf, bf, vf, bmin, shift = env_filtered(ep, pw, pb, es, ws, omega, v)
    v_in = _wind_input(ep, ws, v)
    if int(ep[EP_WE]) != WE_HUB:
        # (before the speed and torque filters move: it reads them)
        env_wind_estimate(ep, wp, es, ws, omega, v, ws)
        if int(ep[EP_LPF]) != LPF_NONE:
            _filter_push(es, ES_TX1, es[ES_TG], _filter_at(
                LPF_SECOND, es[ES_TG], es, ES_TX1, ep[EP_LPF_W],
                PITCH_FILTER_DAMPING, ep[EP_DT]))
    if ep[EP_TSR] != 0.0:
        x = ep[EP_LAMR] * v_hat
        es[ES_RY1] = low_pass_first(x, es[ES_RX1], es[ES_RY1],
                                    ep[EP_REF_W], ep[EP_DT])
        es[ES_RX1] = x
    if int(ep[EP_PKIND]) == CTRL_IP:
        _ctrl_update(CTRL_IP, p_prm, p_ybuf, p_ubuf, p_st, wf,
                     ep[EP_WRATED] - (min(shift, 0.0) if ep[EP_SS] != 0.0
                                      else 0.0), beta)
    if int(ep[EP_QKIND]) == CTRL_IP:
        _ctrl_update(CTRL_IP, q_prm, q_ybuf, q_ubuf, q_st, wf, w_ref, tg)
    if ep[EP_NOTCH] != 0.0:
        # the notch's input is the low-pass filter's output (ω without it)
        wl = _filter_at(int(ep[EP_LPF]), omega, es, ES_SX1, ep[EP_LPF_W],
                        ep[EP_LPF_Z], ep[EP_DT])
        _filter_push(es, ES_NX1, wl, wf)
    else:
        wl = wf
    if int(ep[EP_LPF]) != LPF_NONE:
        _filter_push(es, ES_SX1, omega, wl)
        _filter_push(es, ES_PX1, es[ES_BETA], bf)
    if _wind_filtered(ep):
        es[ES_WX1] = v_in
        es[ES_WY1] = vf
    if ep[EP_SS] != 0.0:
        d = smoothing_shift(es[ES_BETA], bmin,
                            ep[EP_ETA] * es[ES_TG] * omega, ep)
        es[ES_DY1] = low_pass_first(d, es[ES_DX1], es[ES_DY1],
                                        ep[EP_SS_W], ep[EP_DT])
        es[ES_DX1] = d
    es[ES_TG] = tg
    es[ES_BETA] = beta
    es[ES_QI] = q_int
    es[ES_PI] = p_int
    es[ES_MI] = m_int


# rows of run_envelope's output: the envelope loop's signal names
EROW_SIGNALS = ("omega", "omega_ref", "Pe", "Pt", "Tg", "beta", "Tt",
                "lambda", "mode", "v_hat")
EROW_OMEGA = EROW_SIGNALS.index("omega")
EROW_OMEGA_REF = EROW_SIGNALS.index("omega_ref")
EROW_PE = EROW_SIGNALS.index("Pe")
EROW_PT = EROW_SIGNALS.index("Pt")
EROW_TG = EROW_SIGNALS.index("Tg")
EROW_BETA = EROW_SIGNALS.index("beta")
EROW_TT = EROW_SIGNALS.index("Tt")
EROW_LAMBDA = EROW_SIGNALS.index("lambda")
EROW_MODE = EROW_SIGNALS.index("mode")
EROW_V_HAT = EROW_SIGNALS.index("v_hat")
N_EROWS = len(EROW_SIGNALS)


@kernel
def run_envelope(t, v, omega0, tp, cp_kind, cp_coeffs, substeps, ep, sb,
                 skp, ski, pw, pb, wp, es, ws, p_prm, p_a, p_b, p_ybuf, p_ubuf,
                 p_st, q_prm, q_a, q_b, q_ybuf, q_ubuf, q_st, out, sp,
                 ct_coeffs, xs, wk, sout):
    """The full-envelope loop (turbine + :func:`env_output`), in
    python-control's order: outputs at k from the state at k, then the
    updates.  Signals to the rows ``EROW_*`` of `out`.

    A structured turbine (``sp[SP_CODE]`` ≠ 0, :data:`SP_FIELDS`) runs
    from the state `xs` (``XS_FIELDS``, advanced in place by
    :func:`struct_step`, scratch `wk`); the controller then measures the
    generator speed ω_g, and the extra signals go to the rows ``SROW_*``
    of `sout`.  With ``sp[SP_CODE]`` = 0 `omega0` is the rigid state and
    `xs`, `wk`, `sout` are not used.

    Returns
    -------
    (code, k, value, offset) : (int, int, float, float)
        code 0 on success, else the turbine's ``DOM_*`` code at sample k
        (+ offset s).
    """
    dt = t[1] - t[0]
    omega = omega0
    structured = int(sp[SP_CODE]) != 0
    for k in range(t.shape[0]):
        vk = v[k]
        if structured:
            omega = xs[XS_OMEGA]
            w_meas = xs[XS_OMEGA_G]
        else:
            w_meas = omega
        tg, beta, w_ref, q_int, p_int, m_int, mode, v_hat = env_output(
            ep, sb, skp, ski, pw, pb, wp, es, ws, p_prm, p_a, p_b, p_ybuf,
            p_ubuf, p_st, q_prm, q_a, q_b, q_ybuf, q_ubuf, q_st, w_meas, vk,
            math.nan, math.nan)
        if structured:
            code = struct_domain(xs, vk, tg, beta, tp, sp)
            if code != DOM_OK:
                return code, k, struct_domain_value(code, xs, vk, tg, beta, sp), \
                    0.0
            lam, tt, pt, t_lss, thrust, xdd, dw, dwg = struct_outputs(
                xs, vk, tg, beta, tp, cp_kind, cp_coeffs, sp, ct_coeffs)
            struct_store(sout, k, xs, t_lss, thrust, xdd, tp, sp, beta)
        else:
            code = turbine_domain(omega, vk, tg, beta, tp)
            if code != DOM_OK:
                return code, k, domain_value(code, omega, vk, tg, beta), 0.0
            lam, tt, pt = turbine_aero(omega, vk, beta, tp, cp_kind,
                                       cp_coeffs)
        out[EROW_OMEGA, k] = omega
        out[EROW_OMEGA_REF, k] = w_ref
        out[EROW_PE, k] = tp[TP_EFFICIENCY] * tg * w_meas
        out[EROW_PT, k] = pt
        out[EROW_TG, k] = tg
        out[EROW_BETA, k] = struct_pitch(xs, beta, sp) if structured \
            else beta
        out[EROW_TT, k] = tt
        out[EROW_LAMBDA, k] = lam
        out[EROW_MODE, k] = mode
        out[EROW_V_HAT, k] = v_hat
        if k == t.shape[0] - 1:
            break
        omega_next, code, value, offset = plant_step(
            structured, omega, xs, vk, tg, beta, dt, substeps, tp, cp_kind,
            cp_coeffs, sp, ct_coeffs, wk)
        if code != DOM_OK:
            return code, k, value, offset
        env_update(ep, sb, skp, ski, pw, pb, wp, es, ws, p_prm, p_a, p_b,
                   p_ybuf, p_ubuf, p_st, q_prm, q_a, q_b, q_ybuf, q_ubuf, q_st,
                   w_meas, vk, math.nan, math.nan)
        omega = omega_next
    return DOM_OK, 0, 0.0, 0.0


# =====================================================================
# The compiled copy
# =====================================================================

def numba_available():
    """True if numba imports and ``WINDCTL_NO_NUMBA`` is not set."""
    if os.environ.get("WINDCTL_NO_NUMBA", "") not in ("", "0"):
        return False
    return importlib.util.find_spec("numba") is not None


def compiled():
    """The compiled copy of this module (``windctl._kernels_jit``).

    Returns
    -------
    module : module
        This module's functions compiled by ``numba.njit(cache=True)``
        (compilation happens at the first call, then comes from the
        on-disk cache).

    Raises
    ------
    ImportError
        If numba is not installed or ``WINDCTL_NO_NUMBA`` is set (the
        message says how to install the extra).
    """
    if _JIT_NAME in sys.modules:
        return sys.modules[_JIT_NAME]
    if not numba_available():
        raise ImportError(
            'the compiled kernels need numba (pip install "windctl[fast]") '
            "and WINDCTL_NO_NUMBA unset")
    spec = importlib.util.spec_from_file_location(_JIT_NAME, __file__)
    module = importlib.util.module_from_spec(spec)
    sys.modules[_JIT_NAME] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[_JIT_NAME]
        raise
    return module
