"""windctl's defaults, in one place (as python-control's ``config.defaults``).

:data:`defaults` maps a name to its value; every entry point that takes
the option reads it from here when it is given as None:

====================  ============  ==============================================
name                  default       used by
====================  ============  ==============================================
``run.engine``        "control"     one run: :func:`windctl.run_scenario`,
                                    :func:`windctl.run_envelope`, ``windctl run``,
                                    :func:`windctl.report.reproduction.reproduce`
                                    and ``windctl reproduce`` (python-control is
                                    the reference path)
``study.engine``      "fast"        many runs: :func:`windctl.studies.sweep.sweep`,
                                    :func:`windctl.studies.compare.compare`, the
                                    envelope report, ``windctl sweep``, ``windctl
                                    compare``, ``windctl envelope`` (the kernels:
                                    the same samples to round-off, ≈ 300× faster)
``study.jobs``        None          worker processes of a study and of
                                    ``reproduce``: None is one per core
                                    (:func:`os.cpu_count`); 1 runs in the calling
                                    process
``progress``          None          progress bars: None shows them on a terminal
                                    only, True always, False never
``paper.actuators``   "paper"       the actuators of the paper's four scenarios
                                    run one by one (:func:`windctl.run_scenario`,
                                    ``windctl run``, the first columns of
                                    ``windctl reproduce``): the paper's literal
                                    reading, no rate limit in its controllers
``study.actuators``   "realisable"  the actuators of everything beyond the
                                    paper: the load cases, sweeps,
                                    ``compare``: the controllers' outputs are
                                    rate limited at the turbine's
                                    ``pitch_rate_max`` and ``torque_rate_max``
                                    (the envelope controllers always are)
====================  ============  ==============================================

Change a default for a session with :func:`set_defaults` (and
:func:`reset_defaults`), or pass the option to the call.

Examples
--------
>>> from windctl import config
>>> config.defaults["run.engine"], config.defaults["study.engine"]
('control', 'fast')
>>> config.set_defaults(**{"study.jobs": 1})
>>> config.defaults["study.jobs"]
1
>>> config.reset_defaults()
>>> config.defaults["study.jobs"] is None
True
"""

import copy
import os

__all__ = ["defaults", "set_defaults", "reset_defaults", "default",
           "jobs", "ENGINES", "ACTUATOR_READINGS"]

#: The two engines: python-control's ``input_output_response`` on the
#: interconnected blocks, and the kernels stepped in one loop.
ENGINES = ("control", "fast")

_FACTORY = {
    "run.engine": "control",
    "study.engine": "fast",
    "study.jobs": None,
    "progress": None,
    "paper.actuators": "paper",
    "study.actuators": "realisable",
}

#: The readings of the actuators (:attr:`windctl.studies.scenarios.
#: ScenarioOptions.actuators`): ``"paper"`` (no rate limits, the paper's
#: literal controllers) and ``"realisable"`` (the turbine's rate limits).
ACTUATOR_READINGS = ("paper", "realisable")

#: The defaults in force (name -> value).
defaults = copy.deepcopy(_FACTORY)


def _check(name, value):
    if name not in _FACTORY:
        raise KeyError(f"unknown default {name!r}; known: "
                       + ", ".join(sorted(_FACTORY)))
    if name.endswith(".engine") and value not in ENGINES:
        raise ValueError(f"{name} must be one of {ENGINES}, got {value!r}")
    if name == "study.jobs" and value is not None and (
            isinstance(value, bool) or not isinstance(value, int)
            or value < 1):
        raise ValueError(f"study.jobs must be None or an integer >= 1, "
                         f"got {value!r}")
    if name.endswith(".actuators") and value not in ACTUATOR_READINGS:
        raise ValueError(f"{name} must be one of {ACTUATOR_READINGS}, got "
                         f"{value!r}")
    if name == "progress" and value not in (None, True, False):
        raise ValueError(f"progress must be None, True or False, got "
                         f"{value!r}")


def set_defaults(**values):
    """Change defaults: ``set_defaults(**{"study.engine": "control"})``.

    Raises
    ------
    KeyError
        For an unknown name.
    ValueError
        For a value outside the option's domain.
    """
    for name, value in values.items():
        _check(name, value)
    defaults.update(values)


def reset_defaults():
    """Bring back windctl's own defaults."""
    defaults.clear()
    defaults.update(copy.deepcopy(_FACTORY))


def default(name, value=None):
    """`value`, or the default `name` when `value` is None.

    Examples
    --------
    >>> default("run.engine"), default("run.engine", "fast")
    ('control', 'fast')
    """
    if name not in _FACTORY:
        raise KeyError(f"unknown default {name!r}; known: "
                       + ", ".join(sorted(_FACTORY)))
    return defaults[name] if value is None else value


def jobs(value=None):
    """Worker processes: `value`, else ``study.jobs``, else one per core.

    Examples
    --------
    >>> jobs(3)
    3
    """
    n = default("study.jobs", value)
    return n if n is not None else (os.cpu_count() or 1)
