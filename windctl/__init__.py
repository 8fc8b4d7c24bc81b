"""windctl — control of variable-speed wind turbines with python-control.

Implements, and goes beyond, Lafont, Balmat, Join & Fliess, *First steps
toward a simple but efficient model-free control synthesis for
variable-speed wind turbines* (arXiv:2011.06415).

The package is built in layers; each imports only from the layers below it:

* :mod:`windctl.kernels` — the block math once, on floats (numba-compatible)
* :mod:`windctl.model` — the plant: rotor surfaces, the turbine and its
  python-control block, the steady state, linearisation
* :mod:`windctl.wind` — the paper's harmonic winds, IEC turbulence and
  gusts, wind files
* :mod:`windctl.analysis` — metrics, loads (DELs) and statistics
* :mod:`windctl.control` — control laws as blocks: the iP, the PI, the
  set-points, the actuator and sensor, the whole-envelope controller
* :mod:`windctl.design` — tuning: loop lags, Ziegler–Nichols and other PI
  rules, the pitch gain schedule, the baseline's design
* :mod:`windctl.sim` — the closed loops (python-control interconnections),
  the fast engine, the result of a run
* :mod:`windctl.studies` — the paper's scenarios, whole-envelope runs,
  sweeps, comparisons
* :mod:`windctl.report` — figures, the reproduction and envelope reports,
  live tuning in Jupyter
* :mod:`windctl.cli` — the ``windctl`` command

Units: SI at every block interface (N·m, W, rad/s, m/s); pitch in degrees.

The names below are loaded on first use, so that ``import windctl`` (and
the command line's ``--version``) does not pay for ``import control``.
"""

import importlib

from ._version import __version__

# public name -> sub-module that defines it
_EXPORTS = {
    "ModelDomainError": "_checks", "MarginWarning": "_checks",
    "CpCoefficients": "model.aero", "cp": "model.aero",
    "tip_speed_ratio": "model.aero",
    "aero_torque": "model.turbine", "aero_power": "model.turbine",
    "TurbineParams": "model.turbine", "turbine_system": "model.turbine",
    "optimal_tip_speed_ratio": "model.steady",
    "max_power_coefficient": "model.steady",
    "rated_wind_speed": "model.steady", "OperatingPoint": "model.steady",
    "operating_point": "model.steady", "operating_points": "model.steady",
    "low_wind_loop": "sim.loops", "high_wind_loop": "sim.loops",
    "run_scenario": "studies.scenarios", "ScenarioResult": "sim.result",
    "tune_loop": "design.tuning",
    "linearize_turbine": "model.linear",
    "run_envelope": "studies.envelope",
}
_SUBMODULES = ("kernels", "model", "wind", "analysis", "control", "design",
               "sim", "studies", "report", "cli")

__all__ = ["__version__", *_EXPORTS, *_SUBMODULES]


def __getattr__(name):
    if name in _EXPORTS:
        module = importlib.import_module(f".{_EXPORTS[name]}", __name__)
        value = getattr(module, name)
    elif name in _SUBMODULES:
        value = importlib.import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module 'windctl' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(__all__)
