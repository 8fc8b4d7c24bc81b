"""The result of a run, for scripts and notebooks: one type for every loop.

:class:`ScenarioResult` holds the :class:`control.TimeResponseData` of a
run (:func:`windctl.sim.run.simulate`: the paper's loops and the
whole-envelope loop, on either engine), its metrics
(:func:`windctl.analysis.metrics.run_metrics`, or the envelope's) and the
scenario, controller and options it was run with.  It gives the time series as
arrays (:meth:`~ScenarioResult.timeseries`), as CSV
(:meth:`~ScenarioResult.to_csv`) or as a :class:`pandas.DataFrame`
(:meth:`~ScenarioResult.to_pandas`, pandas is the optional extra
``windctl[pandas]``), and the metrics with their units
(:meth:`~ScenarioResult.metrics_table`).  Its ``repr`` is a few lines
(scenario, controller, sample period, duration, headline metrics) and in
Jupyter it shows as a small HTML table of the metrics.

Units are SI (N·m, W, rad/s, m/s), pitch in degrees; the metrics are in
the units of :data:`METRIC_UNITS` (kW and kN·m, as the paper's tables).
"""

import html
from dataclasses import dataclass, fields

import numpy as np

from ..analysis.loads import (RUN_COST_UNITS, RUN_COST_NAMES,
                              STRUCTURAL_LOAD_UNITS, STRUCTURAL_LOAD_NAMES)
from ..analysis.metrics import OVERSPEED_METRICS
from ..model.structure import STRUCTURE_UNITS

__all__ = ["ScenarioResult", "TIMESERIES_COLUMNS", "TIMESERIES_UNITS",
           "METRIC_UNITS", "METRIC_NAMES"]

#: Columns of :meth:`ScenarioResult.timeseries` (SI units, pitch in deg).
TIMESERIES_COLUMNS = ("time", "v", "omega", "omega_ref", "Pe", "Pt", "Tg",
                      "beta", "Tg_cmd")

#: Unit of each time-series column.
TIMESERIES_UNITS = {"time": "s", "v": "m/s", "omega": "rad/s",
                    "omega_ref": "rad/s", "Pe": "W", "Pt": "W",
                    "Tg": "N*m", "beta": "deg", "Tg_cmd": "N*m"}

# units of the other signals a loop can output (the iP's F estimates
# depend on the loop: see ScenarioResult.unit)
_OTHER_UNITS = {"Pe_meas": "W", "Pe_ref": "W", "Tt": "N*m", "lambda": "-",
                "pitch_F": "rad/s^2", "mode": "-", "v_hat": "m/s",
                **STRUCTURE_UNITS}

#: Unit of each metric of :func:`windctl.analysis.metrics.run_metrics`.
METRIC_UNITS = {"omega_mae": "rad/s", "omega_std": "rad/s",
                "omega_mean": "rad/s",
                "omega_rms": "rad/s", "pt_mean_kw": "kW",
                "pe_mean_kw": "kW", "pe_mae_kw": "kW", "pe_std_kw": "kW",
                "pe_rms_kw": "kW", "tg_saturation": "fraction of time",
                "beta_saturation": "fraction of time",
                "tg_travel_knm": "kN*m", "beta_travel_deg": "deg",
                "tg_cmd_min_knm": "kN*m", "tg_cmd_max_knm": "kN*m",
                "tg_cmd_mean_knm": "kN*m", "tg_min_knm": "kN*m",
                "tg_max_knm": "kN*m", "beta_mean_deg": "deg",
                "omega_rate_rms": "rad/s^2", "pe_rate_rms_kw": "kW/s"}

#: Short description of each metric (without its unit).
METRIC_NAMES = {"omega_mae": "ω MAE", "omega_std": "ω std (signed error)",
                "omega_mean": "mean ω",
                "omega_rms": "ω RMS error", "pt_mean_kw": "mean P_t",
                "pe_mean_kw": "mean P_e", "pe_mae_kw": "P_e MAE",
                "pe_std_kw": "P_e std (signed error)",
                "pe_rms_kw": "P_e RMS error",
                "tg_saturation": "T_g command at a limit",
                "beta_saturation": "β at a limit",
                "tg_travel_knm": "T_g travel Σ|ΔT_g|",
                "beta_travel_deg": "β travel Σ|Δβ|",
                "tg_cmd_min_knm": "lowest T_g command",
                "tg_cmd_max_knm": "highest T_g command",
                "tg_cmd_mean_knm": "mean T_g command",
                "tg_min_knm": "lowest applied T_g",
                "tg_max_knm": "highest applied T_g",
                "beta_mean_deg": "mean β",
                "omega_rate_rms": "RMS of dω/dt",
                "pe_rate_rms_kw": "RMS of dP_e/dt"}

# the actuator and fatigue cost of every run (windctl.analysis.loads)
METRIC_UNITS.update(RUN_COST_UNITS)
METRIC_NAMES.update(RUN_COST_NAMES)
METRIC_UNITS.update(STRUCTURAL_LOAD_UNITS)
METRIC_NAMES.update(STRUCTURAL_LOAD_NAMES)
# the metrics of a whole-envelope run (windctl.studies.envelope)
METRIC_UNITS.update(energy_mwh="MWh", omega_max="rad/s", pe_r3_mae_kw="kW",
                    pe_max_kw="kW", pitch_travel_deg="deg",
                    torque_travel_mnm="MN*m", pitch_rate_max="deg/s",
                    torque_rate_max="N*m/s")
METRIC_NAMES.update(energy_mwh="energy", omega_max="highest ω",
                    pe_r3_mae_kw="P_e MAE above rated wind",
                    pe_max_kw="highest P_e", pitch_travel_deg="β travel Σ|Δβ|",
                    torque_travel_mnm="T_g travel Σ|ΔT_g|",
                    pitch_rate_max="largest |dβ/dt|",
                    torque_rate_max="largest |dT_g/dt|")

# what a run asks of its actuators (windctl.analysis.metrics.actuator_metrics)
METRIC_UNITS.update(pitch_rate_demand_max="deg/s",
                    torque_rate_demand_max_knm="kN*m/s",
                    pitch_rate_limited="", torque_rate_limited="",
                    actuators_realisable="")
METRIC_NAMES.update(pitch_rate_demand_max="largest demanded |dβ/dt|",
                    torque_rate_demand_max_knm="largest demanded |dT_g/dt|",
                    pitch_rate_limited="β at its rate limit (fraction)",
                    torque_rate_limited="T_g at its rate limit (fraction)",
                    actuators_realisable="actuator demands realisable "
                    "(1.0 / 0.0)")
# overspeed as a safety event (windctl.analysis.metrics), every run
METRIC_UNITS.update(OVERSPEED_METRICS)
METRIC_NAMES.update(overspeed_events="overspeed events (crossings of "
                    "the overspeed limit)",
                    overspeed_time_s="time above the overspeed limit",
                    omega_max_ratio="highest ω / ω_rated")

# metrics shown in the repr, by loop
_HEADLINE = {"low": ("omega_mae", "omega_std", "pt_mean_kw"),
             "high": ("omega_mae", "omega_std", "pe_mae_kw", "pe_std_kw"),
             "envelope": ("energy_mwh", "omega_mae", "omega_max")}

_PANDAS_HINT = ('ScenarioResult.to_pandas() needs pandas, an optional '
                'dependency of windctl: pip install "windctl[pandas]" '
                '(or pip install pandas)')


def _fmt(x):
    return f"{x:.4g}" if isinstance(x, (float, int, np.floating)) else str(x)


@dataclass(frozen=True, repr=False)
class ScenarioResult:
    """One run of a scenario (:func:`windctl.studies.scenarios.run_scenario`).

    Attributes
    ----------
    scenario, controller : str
    options : ScenarioOptions
    controllers : dict
        The controller parameters used, by loop name.
    response : control.TimeResponseData
        The full response of the loop (named signals).
    omega_ref : ndarray
        Speed reference the error metrics use (the unfiltered
        λ_opt V/R in low wind, ω_rated in high wind).
    metrics : dict
        :func:`windctl.analysis.metrics.run_metrics` over the metric window; for
        the faults also ``"before"`` and ``"after"`` the fault time.

    Examples
    --------
    >>> r = windctl.studies.scenarios.run_scenario("low-wind", "pi", duration=5)
    >>> print(repr(r).splitlines()[1])
        dt=0.05 s, duration=5 s, window=[0, 5] s,
    >>> r.metrics_table()[0]["unit"]
    'rad/s'
    """

    scenario: str
    controller: str
    options: object
    controllers: dict
    response: object
    omega_ref: np.ndarray
    metrics: dict

    # --- signals ------------------------------------------------------

    @property
    def turbine(self):
        """The turbine of the run (:class:`~windctl.model.turbine.TurbineParams`)."""
        return self.options.turbine

    @property
    def control(self):
        """The whole-envelope controller of an envelope run, else None."""
        return self.controllers.get("envelope")

    @property
    def T(self):
        """The time grid (s)."""
        return np.asarray(self.response.time)

    @property
    def v(self):
        """The wind speed at the samples (m/s)."""
        return self.signal("v")

    @property
    def signals(self):
        """Every input and output of the loop by name (dict of arrays)."""
        r = self.response
        return {name: self.signal(name)
                for name in (*r.input_labels, *r.output_labels)}

    def signal(self, name):
        """A signal of the run by name (input or output), as an array."""
        r = self.response
        if name == "time":
            return np.asarray(r.time)
        if name in r.output_labels:
            return np.asarray(r.outputs[name])
        if name in r.input_labels:
            return np.asarray(r.inputs[name])
        if name == "beta":
            return np.zeros_like(np.asarray(r.time))
        raise KeyError(f"no signal {name!r}; outputs: {r.output_labels}")

    def unit(self, name):
        """The unit of a signal of the run, e.g. ``"rad/s"``.

        Parameters
        ----------
        name : str
            A time-series column or another output of the loop
            (``Pe_meas``, ``lambda``, the iP's ``torque_F``, ...).

        Returns
        -------
        unit : str
            ``"-"`` for a dimensionless signal, ``""`` if unknown.

        Examples
        --------
        >>> r = windctl.studies.scenarios.run_scenario("low-wind", "ip", duration=5)
        >>> r.unit("Tg"), r.unit("torque_F")
        ('N*m', 'rad/s^2')
        """
        if name in TIMESERIES_UNITS:
            return TIMESERIES_UNITS[name]
        if name == "torque_F":      # dy/dt of the torque loop's output
            return "rad/s^2" if self.scenario == "low-wind" else "W/s"
        return _OTHER_UNITS.get(name, "")

    def _columns(self):
        r = self.response
        have = {"time", "beta", *r.input_labels, *r.output_labels}
        return [c for c in TIMESERIES_COLUMNS if c in have] + (
            ["mode"] if "mode" in r.output_labels else []) + [
            c for c in r.output_labels if c in STRUCTURE_UNITS] + (
            ["v_hat"] if "v_hat" in r.output_labels else [])

    def timeseries(self):
        """dict of the :data:`TIMESERIES_COLUMNS` arrays the loop has (SI,
        deg; an envelope run has no ``Tg_cmd`` but its ``mode``)."""
        return {c: self.signal(c) for c in self._columns()}

    def to_csv(self, path):
        """Write :meth:`timeseries` to a CSV file (header with units)."""
        data = self.timeseries()
        header = ",".join(f"{c} ({self.unit(c)})" for c in data)
        np.savetxt(path, np.column_stack(list(data.values())),
                   delimiter=",", header=header, comments="", fmt="%.10g")

    def to_pandas(self, signals=None, units_in_names=False):
        """The time series as a :class:`pandas.DataFrame` indexed by time.

        pandas is an optional dependency: ``pip install "windctl[pandas]"``.

        Parameters
        ----------
        signals : sequence of str or "all", optional
            Columns: default the :data:`TIMESERIES_COLUMNS` after
            ``time``; ``"all"`` adds every other input and output of the
            loop (``lambda``, ``Tt``, the iP's ``torque_F``, ...).
        units_in_names : bool, optional
            Put the units in the column and index names, as the CSV header
            (``"omega (rad/s)"``, index ``"time (s)"``); default False
            (names ``"omega"``, index ``"time"``).

        Returns
        -------
        df : pandas.DataFrame
            One row per sample (SI units, pitch in deg).
            ``df.attrs["units"]`` maps every column name, and the index
            name, to its unit; ``df.attrs`` also holds ``scenario``,
            ``controller`` and ``dt`` (s).

        Raises
        ------
        ImportError
            If pandas is not installed (the message says how to install
            it).
        KeyError
            For an unknown signal.
        """
        try:
            import pandas as pd
        except ImportError as err:
            raise ImportError(_PANDAS_HINT) from err
        if signals is None:
            names = self._columns()[1:]
        elif isinstance(signals, str) and signals == "all":
            r = self.response
            names = self._columns()[1:] + [
                s for s in (*r.input_labels, *r.output_labels)
                if s not in self._columns()]
        else:
            names = [signals] if isinstance(signals, str) else list(signals)
        data = {n: self.signal(n) for n in names}

        def label(n):
            return f"{n} ({self.unit(n)})" if units_in_names else n

        index = pd.Index(self.signal("time"), name=label("time"))
        df = pd.DataFrame({label(n): v for n, v in data.items()},
                          index=index)
        df.attrs["units"] = {label(n): self.unit(n) for n in
                             ("time", *names)}
        df.attrs.update(scenario=self.scenario, controller=self.controller,
                        dt=self.options.dt)
        return df

    # --- metrics ------------------------------------------------------

    def metrics_table(self):
        """The metrics with their units, one row per metric.

        Returns
        -------
        rows : list of dict
            Keys ``metric`` (the key in :attr:`metrics`), ``name``,
            ``unit`` and ``value`` (over the metric window); for the fault
            scenarios also ``before`` and ``after`` (the value before and
            after the fault time).  ``pandas.DataFrame(rows)`` makes a
            table of it.
        """
        m = self.metrics
        keys = [k for k in METRIC_UNITS if k in m] + [
            k for k in m if k not in METRIC_UNITS
            and isinstance(m[k], (float, int)) and not isinstance(m[k], bool)]
        parts = [p for p in ("before", "after") if isinstance(m.get(p),
                                                              dict)]
        rows = []
        for k in keys:
            row = dict(metric=k, name=METRIC_NAMES.get(k, k),
                       unit=METRIC_UNITS.get(k, ""), value=m[k])
            for p in parts:
                row[p] = m[p].get(k)
            rows.append(row)
        return rows

    # --- display ------------------------------------------------------

    def _changed_options(self):
        """Options that differ from their defaults, as ``name=value``."""
        o = self.options
        try:
            default = type(o)()
        except TypeError:       # not a ScenarioOptions
            return []
        out = []
        for f in fields(o):
            if f.name in ("dt", "duration"):
                continue
            value = getattr(o, f.name)
            if value != getattr(default, f.name):
                out.append(f"{f.name}=custom" if f.name == "turbine"
                           else f"{f.name}={value!r}")
        return out

    def _summary(self):
        o = self.options
        lo, hi = self.metrics.get("window", (np.nan, np.nan))
        return (f"dt={o.dt:g} s, duration={o.duration:g} s, "
                f"window=[{lo:g}, {hi:g}] s")

    def _headline(self, m):
        kind = ("envelope" if "envelope" in self.controllers else
                "low" if self.scenario == "low-wind" else "high")
        return ", ".join(f"{k}={_fmt(m[k])} {METRIC_UNITS[k]}"
                         for k in _HEADLINE[kind] if k in m)

    def __repr__(self):
        lines = [f"ScenarioResult(scenario={self.scenario!r}, "
                 f"controller={self.controller!r},",
                 f"    {self._summary()},",
                 f"    {self._headline(self.metrics)}"]
        fault_time = getattr(self.options, "fault_time", None)
        if isinstance(self.metrics.get("after"), dict):
            lines[-1] += ","
            lines.append(f"    after the fault at {fault_time:g} s: "
                         + self._headline(self.metrics["after"]))
        changed = self._changed_options()
        if changed:
            lines[-1] += ","
            lines.append("    options: " + ", ".join(changed)[:300])
        return "\n".join(lines) + ")"

    def _repr_html_(self):
        esc = html.escape
        rows = self.metrics_table()
        parts = [p for p in ("before", "after") if rows and p in rows[0]]
        fault_time = getattr(self.options, "fault_time", None)
        heads = ["metric", "unit", "value"] + [
            f"{p} t = {fault_time:g} s" for p in parts]
        out = ["<div>",
               f"<p><b>ScenarioResult</b> <code>{esc(self.scenario)}</code>"
               f" with <code>{esc(self.controller)}</code>: "
               f"{esc(self._summary())}</p>"]
        changed = self._changed_options()
        if changed:
            out.append(f"<p>options: <code>{esc(', '.join(changed))}"
                       "</code></p>")
        out.append("<table><thead><tr>" + "".join(
            f"<th>{esc(h)}</th>" for h in heads) + "</tr></thead><tbody>")
        for r in rows:
            cells = [r["name"], r["unit"], _fmt(r["value"])] + [
                "–" if r[p] is None else _fmt(r[p]) for p in parts]
            out.append("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in cells)
                       + "</tr>")
        out += ["</tbody></table>", "</div>"]
        return "\n".join(out)
