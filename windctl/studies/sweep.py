"""Parameter sweeps of the scenarios, on any :mod:`concurrent.futures`
executor.

A sweep runs one scenario (:func:`windctl.studies.scenarios.run_scenario`) many
times, over a *grid* (the cartesian product of a few parameter axes,
:func:`grid`) or over a *list* of parameter sets, and returns one row per
run: its parameters and every metric, as a :class:`pandas.DataFrame`.

Parameters are named by *paths*:

``pitch.K_P``, ``torque.alpha``, ``torque.window``, ``torque.Kp``, ...
    A field of the controller of one loop (``pitch``, ``torque``), replaced
    with :func:`dataclasses.replace` on the preset of
    :func:`windctl.studies.scenarios.controller_params`.  The values are in
    windctl's SI convention (e = y − y*, K_P > 0, α signed like the plant
    gain), not the paper's printed numbers: the paper's high-wind pitch
    iP (K_P, α) = (−4, 1) is ``pitch.K_P = 4``, ``pitch.alpha = −1``
    (:mod:`windctl.studies.scenarios` documents the conversion).
``dt``, ``duration``, ``estimator``, ``window_reading``, ``fault_time``, ...
    A field of :class:`windctl.studies.scenarios.ScenarioOptions`.  The options are
    applied first, so that the presets follow them (``estimator`` and
    ``window_reading`` reach the iP presets, the turbine's limits reach
    the controllers' limits).
``turbine.inertia``, ``turbine.radius``, ``turbine.cp.c1``, ...
    A field inside a dataclass field of the options (here
    :class:`windctl.model.turbine.TurbineParams`), to any depth.
``scenario``, ``controller``
    The scenario and the controller preset themselves.

``fault_value``, ``fault_time``
    The size (efficiency k, or bias b in N·m) and time of the actuator
    fault in the fault scenarios.

*Extension point.*  Any new field of ``ScenarioOptions`` (a wind seed) is
a sweep parameter with no change here, and a new dataclass field of the
options (wind parameters) gives paths ``<field>.<name>``.  Options fields whose name ends in ``seed`` are
recorded in every row, varied or not, so that each row can be re-run.

Runs are independent and deterministic: the rows do not depend on the run
order, on the chunking nor on the executor.  They are sent in chunks to a
:class:`concurrent.futures.ProcessPoolExecutor` (default, one worker per
core), to any executor you pass (a ``ThreadPoolExecutor``, or Dask's
``distributed.Client(...).get_executor()`` for a cluster), or run in this
process (``jobs=1``).  A run that fails (:class:`ModelDomainError`, a bad
value such as α = 0) is recorded with its message in the ``error`` column;
Ctrl-C cancels the queued chunks and stops the pool's workers.  A
progress bar is shown with tqdm (the optional extra ``windctl[sweep]``)
when it is installed and the output is a terminal.

pandas is needed for the result (``pip install "windctl[sweep]"``).
"""

import math
import numbers
import time
from collections.abc import Mapping
from dataclasses import fields, is_dataclass, replace
from itertools import product

from .._checks import check_choice
from ..config import ENGINES, default, jobs as config_jobs
from ..design.tuning import LOOP_UNITS
from ..sim.result import METRIC_UNITS
from . import scenarios
from .runner import run_tasks, worker_count

__all__ = ["parse_values", "parse_vary", "grid", "resolve_run",
           "preset_values", "parameter_unit", "sweep", "OPTION_UNITS",
           "flatten_metrics", "MAX_RUNS", "MAX_MAGNITUDE"]

#: Units of the :class:`~windctl.studies.scenarios.ScenarioOptions` fields and of
#: the :class:`~windctl.model.turbine.TurbineParams` fields (``turbine.``).
OPTION_UNITS = {
    "dt": "s", "duration": "s", "fault_time": "s", "initial_pitch": "deg",
    "omega_rated": "rad/s", "reference_filter": "s", "substeps": "-",
    "turbine.inertia": "kg*m^2", "turbine.damping": "N*m*s/rad",
    "turbine.rho": "kg/m^3", "turbine.radius": "m",
    "turbine.torque_max": "N*m", "turbine.power_rated": "W",
    "turbine.omega_rated": "rad/s", "turbine.pitch_min": "deg",
    "turbine.pitch_max": "deg"}

#: Largest number of values one range may give.
MAX_VALUES = 1_000_000

#: Most runs of one sweep (a grid is the product of its axes): beyond it a
#: sweep would run for hours without a word; split it.
MAX_RUNS = 10_000

#: Largest magnitude of a swept number: a gain of 1e308 is no design
#: point (it saturates every sample), only an overflow waiting to happen.
MAX_MAGNITUDE = 1e12

# special paths: the run's scenario and controller preset
_RUN_KEYS = ("scenario", "controller")

_PANDAS_HINT = ('windctl.studies.sweep needs pandas, an optional dependency: '
                'pip install "windctl[sweep]" (or pip install pandas)')


# --- parsing ----------------------------------------------------------

def _number(text, spec):
    try:
        return int(text)
    except ValueError:
        pass
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"{spec!r}: {text!r} is not a number "
                         "(a range is START:STOP:STEP)") from None
    if not math.isfinite(value):
        raise ValueError(f"{spec!r}: {text!r} must be finite")
    return value


def _item(text):
    """A comma-list item: int, float or (else) the text itself."""
    for kind in (int, float):
        try:
            value = kind(text)
        except ValueError:
            continue
        if isinstance(value, float) and not math.isfinite(value):
            break
        return value
    return text


def parse_values(spec):
    """The values of a range ``START:STOP:STEP`` or a comma list.

    A range includes STOP, which must be START plus a whole number of
    STEPs; its values are START + i·STEP (i = 0 … n, n = round((STOP −
    START)/STEP)), rounded to 12 significant digits so that 2:6:0.2 gives
    2.6, not 2.6000000000000005.  Integers stay integers.  A comma list
    gives numbers where the items are numbers and text otherwise (e.g.
    ``algebraic,mean``).

    Parameters
    ----------
    spec : str

    Returns
    -------
    values : list

    Raises
    ------
    ValueError
        If the range has not three numbers, STEP <= 0, STOP < START, STOP is
        not START plus a whole number of steps, the range has more than
        :data:`MAX_VALUES` values, or a list item is empty.

    Examples
    --------
    >>> windctl.studies.sweep.parse_values("2:3:0.2")
    [2.0, 2.2, 2.4, 2.6, 2.8, 3.0]
    >>> windctl.studies.sweep.parse_values("1:7:3"), windctl.studies.sweep.parse_values("a,b")
    ([1, 4, 7], ['a', 'b'])
    """
    if not isinstance(spec, str) or not spec.strip():
        raise ValueError(f"{spec!r}: a value spec is START:STOP:STEP or a "
                         "comma list, got nothing")
    spec = spec.strip()
    if ":" in spec:
        parts = spec.split(":")
        if len(parts) != 3:
            raise ValueError(f"{spec!r}: a range is START:STOP:STEP "
                             f"(three numbers), got {len(parts)} parts")
        start, stop, step = (_number(p.strip(), spec) for p in parts)
        if not step > 0:
            raise ValueError(f"{spec!r}: STEP must be > 0")
        if stop < start:
            raise ValueError(f"{spec!r}: STOP must be >= START")
        ratio = (stop - start) / step
        n = round(ratio)
        if abs(ratio - n) > 1e-9 * max(1.0, abs(ratio)):
            raise ValueError(f"{spec!r}: STOP - START must be a whole "
                             f"number of STEPs ({ratio:.6g} steps)")
        if n + 1 > MAX_VALUES:
            raise ValueError(f"{spec!r}: {n + 1} values, more than "
                             f"{MAX_VALUES}")
        if all(isinstance(x, int) for x in (start, stop, step)):
            return [start + i * step for i in range(n + 1)]
        values = [float(f"{start + i * step:.12g}") for i in range(n)]
        return values + [float(stop)]
    items = [s.strip() for s in spec.split(",")]
    if any(not s for s in items):
        raise ValueError(f"{spec!r}: a comma list has an empty item")
    return [_item(s) for s in items]


def parse_vary(spec):
    """``PATH=VALUES`` (the CLI's ``--vary``) as ``(path, values)``.

    Examples
    --------
    >>> windctl.studies.sweep.parse_vary("pitch.K_P=2:4:1")
    ('pitch.K_P', [2, 3, 4])

    Raises
    ------
    ValueError
        If there is no ``=`` or no path, or the values are bad
        (:func:`parse_values`).
    """
    path, eq, values = str(spec).partition("=")
    path = path.strip()
    if not eq or not path:
        raise ValueError(f"{spec!r}: a parameter to vary is PATH=VALUES, "
                         "e.g. pitch.K_P=2:6:0.2 or estimator=algebraic,mean")
    try:
        return path, parse_values(values)
    except ValueError as err:
        raise ValueError(f"{path}={err}") from None


def grid(axes):
    """The parameter sets of a cartesian grid, the last axis fastest.

    Parameters
    ----------
    axes : dict
        Path → sequence of values (a scalar is one value).

    Returns
    -------
    runs : list of dict

    Examples
    --------
    >>> windctl.studies.sweep.grid({"pitch.K_P": [2, 4], "dt": 0.05})
    [{'pitch.K_P': 2, 'dt': 0.05}, {'pitch.K_P': 4, 'dt': 0.05}]
    """
    if not isinstance(axes, Mapping) or not axes:
        raise ValueError(f"a grid needs a dict of path -> values, got "
                         f"{axes!r}")
    names, values = [], []
    for name, vals in axes.items():
        if isinstance(vals, (str, numbers.Number)) or vals is None:
            vals = [vals]
        vals = list(vals)
        if not vals:
            raise ValueError(f"grid axis {name!r} has no values")
        names.append(name)
        values.append(vals)
    return [dict(zip(names, combo)) for combo in product(*values)]


# --- parameter paths --------------------------------------------------

def _field_names(obj):
    return [f.name for f in fields(obj)]


def _check_path(path, scenario, controller, options, ctrl):
    """Raise a one-line ValueError if `path` names no parameter."""
    if not isinstance(path, str) or not path:
        raise ValueError(f"a parameter path must be a non-empty string, "
                         f"got {path!r}")
    if path in _RUN_KEYS:
        return
    parts = path.split(".")
    head = parts[0]
    if head in _field_names(options):
        obj, where = options, "ScenarioOptions"
    elif head in ctrl:
        if len(parts) == 1:
            raise ValueError(
                f"unknown parameter {path!r}: name a field of the {head} "
                f"controller, e.g. {head}.{_field_names(ctrl[head])[0]}")
        obj = ctrl[head]
        parts = parts[1:]
        where = f"{head} ({type(obj).__name__})"
        if not is_dataclass(obj):
            raise ValueError(f"parameter {path!r}: the {head} controller of "
                             f"{controller!r} is a block, not a dataclass")
    else:
        raise ValueError(
            f"unknown parameter {path!r}: not a ScenarioOptions field nor "
            f"a loop of {controller!r} in {scenario!r} (loops: "
            f"{', '.join(ctrl)}; options: {', '.join(_field_names(options))})")
    for i, part in enumerate(parts):
        if not is_dataclass(obj):
            raise ValueError(f"unknown parameter {path!r}: {where} is a "
                             f"value ({type(obj).__name__}), it has no "
                             "fields")
        if part not in _field_names(obj):
            raise ValueError(f"unknown parameter {path!r}: {where} has no "
                             f"field {part!r} (fields: "
                             f"{', '.join(_field_names(obj))})")
        obj, where = getattr(obj, part), ".".join(parts[:i + 1])


def _tree(params):
    """{"a.b": 1, "c": 2} → {"a": {"b": 1}, "c": 2}."""
    tree = {}
    for path, value in params.items():
        *heads, last = path.split(".")
        node = tree
        for h in heads:
            node = node.setdefault(h, {})
            if not isinstance(node, dict):
                raise ValueError(f"parameter {path!r} conflicts with {h!r}")
        if isinstance(node.get(last), dict):
            raise ValueError(f"parameter {path!r} conflicts with "
                             f"{path}.{next(iter(node[last]))}")
        node[last] = value
    return tree


def _replace(obj, tree):
    changes = {k: _replace(getattr(obj, k), v) if isinstance(v, dict) else v
               for k, v in tree.items()}
    return replace(obj, **changes)


def resolve_run(scenario, controller, params, options=None):
    """The options and controller parameters of one run of a sweep.

    Parameters
    ----------
    scenario, controller : str
        Defaults, overridden by ``params["scenario"]`` and
        ``params["controller"]``.
    params : dict
        Path → value (see the module docstring).
    options : ScenarioOptions, optional
        Base options (default :class:`~windctl.studies.scenarios.ScenarioOptions`).

    Returns
    -------
    scenario, controller : str
    options : ScenarioOptions
        With ``actuators`` set: the base options' reading, or by default
        ``windctl.config.defaults["study.actuators"]`` ("realisable"),
        for the paper's scenarios too (a sweep is a study beyond the
        paper).
    controllers : dict
        Controller parameters by loop, to pass to
        :func:`~windctl.studies.scenarios.run_scenario` as ``controllers``.

    Raises
    ------
    ValueError
        For an unknown path, or a value its field rejects.

    Examples
    --------
    >>> _, _, o, c = windctl.studies.sweep.resolve_run(
    ...     "high-wind", "ip", {"pitch.K_P": 2.5, "dt": 0.1})
    >>> o.dt, c["pitch"].K_P, c["torque"].K_P
    (0.1, 2.5, 3.0)
    """
    scenario = params.get("scenario", scenario)
    controller = params.get("controller", controller)
    base = scenarios.ScenarioOptions() if options is None else options
    opt_names = _field_names(base)

    def on_options(path):
        return path in _RUN_KEYS or (isinstance(path, str)
                                     and path.split(".")[0] in opt_names)
    for path in filter(on_options, params):
        _check_path(path, scenario, controller, base, {})
    tree = _tree({k: v for k, v in params.items() if on_options(k)
                  and k not in _RUN_KEYS})
    o = _replace(base, tree)
    if o.actuators is None:       # a study: realisable actuators by default
        o = replace(o, actuators=default("study.actuators"))
    # the preset once, for the run's own options (a pi-zn preset is tuned)
    ctrl = dict(scenarios.controller_params(scenario, controller, o))
    for path in params:
        if not on_options(path):
            _check_path(path, scenario, controller, o, ctrl)
    tree = _tree({k: v for k, v in params.items() if not on_options(k)})
    for loop, sub in tree.items():
        if loop not in opt_names:
            ctrl[loop] = _replace(ctrl[loop], sub)
    return scenario, controller, o, ctrl


def preset_values(scenario, controller, paths, options=None):
    """The values of parameter paths in a preset (e.g. the paper's gains).

    Returns
    -------
    values : dict
        Path → value, in windctl's convention (see
        :mod:`windctl.studies.scenarios` for the paper's signs and units).

    Examples
    --------
    >>> windctl.studies.sweep.preset_values("high-wind", "ip",
    ...                             ["pitch.K_P", "torque.K_P", "dt"])
    {'pitch.K_P': 4.0, 'torque.K_P': 3.0, 'dt': 0.05}
    """
    _, _, o, ctrl = resolve_run(scenario, controller, {}, options)
    out = {}
    for path in paths:
        _check_path(path, scenario, controller, o, ctrl)
        head, *rest = path.split(".")
        obj = getattr(o, head) if head in _field_names(o) else ctrl[head]
        for part in rest:
            obj = getattr(obj, part)
        out[path] = obj
    return out


def parameter_unit(path, scenario="high-wind"):
    """The unit of a parameter path, ``""`` if unknown.

    Examples
    --------
    >>> windctl.studies.sweep.parameter_unit("torque.alpha")
    'W/s/(N*m)'
    >>> windctl.studies.sweep.parameter_unit("pitch.Kp"), \
windctl.studies.sweep.parameter_unit("dt")
    ('deg/(rad/s)', 's')
    """
    if path in OPTION_UNITS:
        return OPTION_UNITS[path]
    if path == "fault_value":       # bias (N*m) or efficiency factor
        return "N*m" if scenario == "fault-bias" else "-"
    head, _, name = path.partition(".")
    loop = scenarios.ZN_LOOPS[scenarios.loop_kind(scenario)].get(head)
    if loop is None:
        return ""
    u, y = LOOP_UNITS[loop]
    uu = f"({u})" if "*" in u else u
    yy = f"({y})" if "/" in y else y
    return {"K_P": "1/s", "window": "s", "alpha": f"{yy}/s/{uu}",
            "Kp": f"{u}/{yy}", "Ki": f"{u}/{yy}/s", "u_min": u, "u_max": u,
            "rate_limit": f"{u}/s", "tracking_time": "s"}.get(name, "")


# --- running ----------------------------------------------------------

def flatten_metrics(metrics, prefix=""):
    """A run's metrics as one flat dict of floats: nested mappings give
    dotted names (``prefix + "key.sub"``), the metric window
    ``window_start`` and ``window_end``; non-numbers are left out.

    Examples
    --------
    >>> windctl.studies.sweep.flatten_metrics(
    ...     {"omega_mae": 0.1, "window": (10, 60), "x": {"y": 2}})
    {'omega_mae': 0.1, 'window_start': 10.0, 'window_end': 60.0, 'x.y': 2.0}
    """
    out = {}
    for key, value in metrics.items():
        if key == "window":
            out[f"{prefix}window_start"] = float(value[0])
            out[f"{prefix}window_end"] = float(value[1])
        elif isinstance(value, Mapping):
            out.update(flatten_metrics(value, f"{prefix}{key}."))
        elif isinstance(value, numbers.Number) and not isinstance(value,
                                                                  bool):
            out[f"{prefix}{key}"] = float(value)
    return out


def _seeds(options):
    return {f.name: getattr(options, f.name) for f in fields(options)
            if f.name.endswith("seed")}


def _run_one(scenario, controller, options, engine, params):
    """Metrics (flat) of one run, or its error; never raises Exception."""
    try:
        s, c, o, ctrl = resolve_run(scenario, controller, params, options)
        row = _seeds(o)
        res = scenarios.run_scenario(s, c, options=o, controllers=ctrl,
                                     engine=engine)
        row.update(flatten_metrics(res.metrics))
        row["error"] = None
    except Exception as err:       # recorded, the sweep goes on
        row = {"error": f"{type(err).__name__}: {err}"}
    return row


def _run_chunk(task):
    """Worker: run a chunk of a sweep; [(index, row), ...]."""
    scenario, controller, options, engine, items = task
    return [(i, _run_one(scenario, controller, options, engine, p))
            for i, p in items]


def sweep(scenario, params, controller="ip", options=None,
          engine=None, executor=None, jobs=None, chunksize=None,
          progress=None, units_in_names=False, **overrides):
    """Run a scenario over a grid or a list of parameter sets.

    Parameters
    ----------
    scenario : str
        One of :data:`windctl.studies.scenarios.SCENARIOS` (a ``"scenario"``
        parameter overrides it per run).
    params : dict or sequence of dict
        A dict path → values is a grid (:func:`grid`); a sequence of dicts
        path → value is a list of runs.  Paths: see the module docstring.
    controller : str
        Controller preset (default ``"ip"``).
    options : ScenarioOptions, optional
        Base options of every run.
    engine : str, optional
        Engine of :func:`~windctl.studies.scenarios.run_scenario`; default
        None: ``windctl.config.defaults["study.engine"]`` ("fast").
    executor : concurrent.futures.Executor, optional
        Where the chunks run: any executor (``ThreadPoolExecutor``, Dask's
        ``Client.get_executor()``); it is not shut down.  Default a
        ``ProcessPoolExecutor`` of `jobs` workers, closed at the end.
    jobs : int, optional
        Workers of the default pool (default the number of cores); 1 runs
        in this process.  With `executor`, the number of its workers, to
        size the chunks (default the number of cores).
    chunksize : int, optional
        Runs per task (default: about four tasks per worker, at most 50
        runs each).
    progress : bool, optional
        Progress bar (tqdm, if installed): True, False, or None (default:
        on a terminal).
    units_in_names : bool
        Put units in the column names, ``"omega_mae (rad/s)"`` (default
        False; ``df.attrs["units"]`` has them either way).
    **overrides
        Fields of the base options to change, e.g. ``duration=60``.

    Returns
    -------
    df : pandas.DataFrame
        One row per run, in the order of `params`: ``run`` (its index),
        ``scenario``, ``controller``, the parameters, the seeds of the
        options, every metric (:func:`windctl.analysis.metrics.run_metrics`; the
        fault runs also ``before.*`` and ``after.*``; the window as
        ``window_start``, ``window_end``), and ``error`` (None, or the
        message of a failed run, whose metrics are NaN).
        ``df.attrs``: ``units`` (column → unit), ``scenario``,
        ``controller``, ``engine``, ``options`` (the base options that
        differ from the defaults), ``failed`` (count) and ``elapsed_s``.

    Raises
    ------
    ValueError
        For an unknown scenario, controller or parameter path, no runs,
        more than :data:`MAX_RUNS` runs or a number beyond
        :data:`MAX_MAGNITUDE` (before any run starts).
    ImportError
        If pandas is not installed.

    Examples
    --------
    >>> df = windctl.studies.sweep.sweep("high-wind", {"pitch.K_P": [3.0, 4.0],
    ...                          "torque.alpha": [0.0, 1000.0]},
    ...                          jobs=1, duration=5)
    >>> df[["pitch.K_P", "torque.alpha"]].values.tolist()
    [[3.0, 0.0], [3.0, 1000.0], [4.0, 0.0], [4.0, 1000.0]]
    >>> df.attrs["units"]["omega_mae"], df.attrs["failed"]
    ('rad/s', 2)
    >>> print(df["error"][0][:47])
    ValueError: alpha must be non-zero (it divides
    """
    try:
        import pandas as pd
    except ImportError as err:
        raise ImportError(_PANDAS_HINT) from err
    check_choice("scenario", scenario, scenarios.ALL_SCENARIOS)
    check_choice("controller", controller, scenarios.CONTROLLERS)
    engine = check_choice("engine", default("study.engine", engine), ENGINES)
    if isinstance(params, Mapping):
        runs = grid(params)
    else:
        runs = list(params)
        if not runs:
            raise ValueError("a sweep needs at least one parameter set")
        for p in runs:
            if not isinstance(p, Mapping):
                raise TypeError(f"a parameter set must be a dict of path -> "
                                f"value, got {p!r}")
    base = scenarios.ScenarioOptions() if options is None else options
    if overrides:
        unknown = set(overrides) - set(_field_names(base))
        if unknown:
            raise ValueError(f"unknown option(s) {sorted(unknown)}; "
                             f"allowed: {', '.join(_field_names(base))}")
        base = replace(base, **overrides)
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(
            jobs, numbers.Integral) or jobs < 1):
        raise ValueError(f"jobs must be a whole number >= 1, got {jobs!r}")
    jobs = config_jobs(jobs)
    paths = list(dict.fromkeys(k for p in runs for k in p))
    for p in runs:
        for path, value in p.items():
            if isinstance(value, numbers.Real) and not isinstance(
                    value, bool) and abs(value) > MAX_MAGNITUDE:
                raise ValueError(
                    f"{path} = {value!r} is beyond MAX_MAGNITUDE = "
                    f"{MAX_MAGNITUDE:g} in size: no design point")
    # check every path once per scenario x controller, before any run
    checked = set()
    for p in runs:
        key = (p.get("scenario", scenario), p.get("controller", controller))
        if key not in checked:
            s, c = key
            check_choice("scenario", s, scenarios.ALL_SCENARIOS)
            check_choice("controller", c, scenarios.CONTROLLERS)
            ctrl = scenarios.controller_params(s, c, base)
            for path in paths:
                if path in p:
                    _check_path(path, s, c, base, ctrl)
            checked.add(key)

    n = len(runs)
    if n > MAX_RUNS:
        raise ValueError(f"a sweep of {n} runs is above MAX_RUNS = "
                         f"{MAX_RUNS}: split it (fewer values per axis)")
    workers = 1 if executor is None and jobs == 1 else worker_count(executor,
                                                                     jobs)
    if chunksize is None:
        chunksize = max(1, min(50, math.ceil(n / (4 * workers))))
    items = list(enumerate(runs))
    tasks = [(scenario, controller, base, engine, items[i:i + chunksize])
             for i in range(0, n, chunksize)]
    t0 = time.perf_counter()
    done = dict(run_tasks(tasks, _run_chunk, executor, jobs, progress))
    elapsed = time.perf_counter() - t0

    rows = []
    for i, p in items:
        row = {"run": i, "scenario": p.get("scenario", scenario),
               "controller": p.get("controller", controller)}
        row.update((k, p[k]) for k in paths if k not in _RUN_KEYS
                   and k in p)
        row.update(done[i])
        rows.append(row)
    df = pd.DataFrame(rows)
    cols = [c for c in df.columns if c != "error"] + ["error"]
    df = df[cols]
    units = {c: _column_unit(c, scenario) for c in df.columns}
    if units_in_names:
        df.columns = [f"{c} ({units[c]})" if units[c] else c
                      for c in df.columns]
        units = {f"{c} ({u})" if u else c: u for c, u in units.items()}
    defaults = scenarios.ScenarioOptions()
    df.attrs.update(
        units=units, scenario=scenario, controller=controller,
        engine=engine,
        options={f.name: getattr(base, f.name) for f in fields(base)
                 if getattr(base, f.name) != getattr(defaults, f.name)},
        failed=int(df["error"].notna().sum()), elapsed_s=elapsed)
    return df


def _column_unit(column, scenario):
    if column in ("run", "scenario", "controller", "error"):
        return ""
    name = column.rpartition(".")[2] if column.startswith(
        ("before.", "after.")) else column
    if name in METRIC_UNITS:
        return METRIC_UNITS[name]
    if name in ("window_start", "window_end"):
        return "s"
    return parameter_unit(column, scenario)
