"""The envelope comparison: baseline, iP and PI on the envelope scenarios.

:func:`envelope_comparison` runs every envelope scenario
(:data:`windctl.studies.envelope.ENVELOPE_SCENARIOS`) with every controller
variant of :data:`VARIANTS` on each turbine (fast engine), and
:func:`envelope_markdown` writes the rows as a Markdown section —
``windctl envelope --report docs/envelope.md``.  The text is
deterministic: numbers from the runs only, no run time or date.  A run
that leaves the model's domain is a row too (its error names the signal
and the time).
"""

import dataclasses

from .._checks import ModelDomainError
from ..analysis.loads import STRUCTURAL_LOADS, EQUIVALENT_FREQUENCY
from ..config import default
from ..model.turbine import load_turbine
from ..studies.envelope import (run_envelope, envelope_control,
                                ENVELOPE_SCENARIOS, DEFAULT_DURATIONS)

__all__ = ["VARIANTS", "envelope_comparison", "envelope_markdown",
           "plot_envelope", "safety_flags"]

#: Controller variants: label -> (controller, factory options).
VARIANTS = {
    "baseline": ("baseline", {}),
    "ip": ("ip", {}),
    "ip (tau 2 s)": ("ip", {"window": 2.0}),
    "ip (tau 2 s, alpha scheduled)": ("ip", {"window": 2.0,
                                             "scheduled": True}),
    "pi (Z-N)": ("pi", {}),
    "pi (Z-N scheduled)": ("pi", {"scheduled": True}),
}


def envelope_comparison(turbines=("paper-600kw", "nrel-5mw"),
                        scenarios=ENVELOPE_SCENARIOS, variants=None,
                        dt=0.05, jit=None, engine=None, return_runs=False,
                        structure=None, pitch_actuator=None):
    """Run the comparison.

    Parameters
    ----------
    structure : str, optional
        Every turbine with this structure
        (:data:`windctl.model.structure.STRUCTURES`; default None: each
        turbine's own, rigid for the presets); its load DELs are then in
        the rows' metrics.
    pitch_actuator : str, optional
        Every turbine with this pitch actuator
        (:data:`windctl.model.structure.PITCH_ACTUATORS`; default None:
        each turbine's own, ideal for the presets).
    return_runs : bool, optional
        Also return the runs themselves (default False), to draw them
        (:func:`plot_envelope`) without running them again.

    Returns
    -------
    rows : list of dict
        One per (turbine, scenario, variant): ``turbine`` (its
        :attr:`~windctl.TurbineParams.name`), ``scenario``, ``controller``
        (the variant's label), ``duration`` (s), ``omega_overspeed`` (the
        turbine's overspeed safety limit, rad/s), and either
        the metrics of :func:`windctl.studies.envelope.envelope_metrics` or
        ``error`` (the message of the ModelDomainError).
    runs : dict, with `return_runs`
        ``runs[turbine name, scenario]`` is a dict of
        :class:`windctl.studies.envelope.EnvelopeResult` by variant label,
        in the order of the rows (a run that left the domain is not in it).
    """
    engine = default("study.engine", engine)
    labels = list(VARIANTS) if variants is None else list(variants)
    rows, runs = [], {}
    for name in turbines:
        p = load_turbine(name)
        if structure is not None and structure != p.structure:
            p = dataclasses.replace(p, structure=structure)
        if pitch_actuator is not None \
                and pitch_actuator != p.pitch_actuator:
            p = dataclasses.replace(p, pitch_actuator=pitch_actuator)
        controls = {}
        for label in labels:
            kind, opts = VARIANTS[label]
            controls[label] = envelope_control(kind, p, **opts)
        for scenario in scenarios:
            drawn = runs.setdefault((p.name, scenario), {})
            for label in labels:
                row = dict(turbine=p.name, scenario=scenario,
                           controller=label,
                           duration=DEFAULT_DURATIONS[scenario],
                           omega_overspeed=p.omega_overspeed)
                try:
                    r = run_envelope(scenario, turbine=p, dt=dt,
                                     control=controls[label], jit=jit,
                                     engine=engine)
                    row.update(r.metrics)
                    if return_runs:
                        drawn[label] = r
                except ModelDomainError as err:
                    row["error"] = str(err)
                rows.append(row)
    return (rows, runs) if return_runs else rows


_COLUMNS = (
    ("energy_mwh", "energy (MWh)", "{:.4f}", 1.0),
    ("omega_mae", "omega MAE (rad/s)", "{:.4f}", 1.0),
    ("omega_max", "omega max (rad/s)", "{:.3f}", 1.0),
    ("omega_max_ratio", "omega max / rated (-)", "{:.3f}", 1.0),
    ("pe_r3_mae_kw", "Pe err. above rated (kW)", "{:.1f}", 1.0),
    ("pitch_travel_deg", "pitch travel (deg)", "{:.0f}", 1.0),
    ("torque_travel_mnm", "torque travel (MN m)", "{:.2f}", 1.0),
)

#: The structured turbine's load columns, shown when the rows have them.
_LOAD_COLUMNS = (
    ("T_lss_del_knm", "shaft DEL (kN m)", "{:.1f}", 1.0),
    ("M_tower_base_del_mnm", "tower-base DEL (MN m)", "{:.2f}", 1.0),
)


def safety_flags(metrics):
    """The reasons a run may not be ranked as it stands (list of str).

    A run is flagged when it overspeeds (``overspeed_events`` > 0: its
    rotor crossed the turbine's overspeed safety limit, where a
    protection system would have tripped) or when its actuators could not
    follow its demands (``actuators_realisable`` == 0.0).  Both are read
    with ``dict.get``: a run without the metric is not flagged for it.

    Examples
    --------
    >>> safety_flags({"overspeed_events": 2.0, "overspeed_time_s": 3.5})
    ['overspeed: 2 events, 3.5 s above the limit']
    >>> safety_flags({"overspeed_events": 0.0, "actuators_realisable": 0.0})
    ['actuators unrealisable']
    >>> safety_flags({})
    []
    """
    out = []
    n = metrics.get("overspeed_events", 0.0)
    if n > 0:
        out.append(f"overspeed: {n:.0f} event{'s' if n != 1 else ''}, "
                   f"{metrics.get('overspeed_time_s', float('nan')):.1f} s "
                   "above the limit")
    if metrics.get("actuators_realisable", 1.0) == 0.0:
        out.append("actuators unrealisable")
    return out


def _best(ok, key, pick):
    """The sentence part of the run `pick` (max or min) chooses on `key`
    among the unflagged runs of `ok`, and the flagged runs that would
    have beaten it."""
    clean = [r for r in ok if not safety_flags(r)]
    top = pick(ok, key=lambda r: r[key])
    if not clean:
        return None, f"every run flagged (top: {top['controller']}, " \
            f"{'; '.join(safety_flags(top))})"
    best = pick(clean, key=lambda r: r[key])
    beaten = [r for r in ok if safety_flags(r)
              and pick(r[key], best[key]) == r[key] and r[key] != best[key]]
    note = ("; ahead of it but flagged: " + ", ".join(
        f"{r['controller']} ({'; '.join(safety_flags(r))})"
        for r in beaten)) if beaten else ""
    return best, note


def _regions(m):
    t = m["time_region"]
    return " / ".join(f"{t[r]:.0f}" for r in ("1.5", "2", "2.5", "3"))


def _load_verdict(ok, rigid):
    """The sentence on the structural loads of one scenario's runs `ok`:
    the least shaft and tower-base DELs among the unflagged runs, and
    whether they pick the run the rigid turbine's runs `rigid` (same
    scenario, or empty) pick on pitch and T_g travel."""
    parts = []
    for key, what, unit, fmt in (
            ("T_lss_del_knm", "shaft DEL", "kN m", "{:.1f}"),
            ("M_tower_base_del_mnm", "tower-base DEL", "MN m", "{:.2f}")):
        least, note = _best(ok, key, min)
        parts.append(f"least {what} among the unflagged runs: " + (
            "none unflagged, " + note if least is None else
            f"{least['controller']} ({fmt.format(least[key])} {unit}"
            f"{note})"))
    text = "; ".join(parts)
    text = text[0].upper() + text[1:] + "."
    if not rigid:
        return text
    picks = {}
    for key in ("T_lss_del_knm", "M_tower_base_del_mnm"):
        least, _ = _best(ok, key, min)
        picks[key] = None if least is None else least["controller"]
    rigid_picks = {}
    for key, what in (("pitch_travel_deg", "least pitch travel"),
                      ("torque_travel_mnm", "least T_g travel")):
        least, _ = _best(rigid, key, min)
        rigid_picks[what] = None if least is None else least["controller"]
    said = []
    for what, label in rigid_picks.items():
        if label is None:
            said.append(f"the rigid turbine's {what}: every run flagged")
            continue
        same = [w for k, w in (("T_lss_del_knm", "shaft"),
                               ("M_tower_base_del_mnm", "tower-base"))
                if picks[k] == label]
        mine = [r for r in ok if r["controller"] == label]
        flags = safety_flags(mine[0]) if mine else ["left the domain"]
        said.append(f"the rigid turbine's {what}, {label}, "
                    + ("is also the least " + " and ".join(same) + " DEL"
                       if same else "is not the least of either DEL")
                    + (f" (flagged here: {'; '.join(flags)})"
                       if flags else ""))
    def ranking(runs, key):
        return [r["controller"] for r in sorted(
            (r for r in runs if not safety_flags(r)), key=lambda r: r[key])]
    shaft = ranking(ok, "T_lss_del_knm")
    travel = ranking(rigid, "torque_travel_mnm")
    same_rank = [c for c in shaft if c in travel] \
        == [c for c in travel if c in shaft]
    said.append("the unflagged runs' shaft-DEL ranking "
                + ("is" if same_rank else "is not")
                + " the rigid T_g-travel ranking (" + " < ".join(shaft)
                + ("" if same_rank else " against " + " < ".join(travel))
                + ")")
    return text + "  Against the rigid turbine: " + "; ".join(said) + "."


def envelope_markdown(rows, rigid=None, command=None):
    """The comparison as Markdown (str).

    Parameters
    ----------
    rows : list of dict
        The rows of :func:`envelope_comparison`.  Rows with the structural
        DELs (a structured turbine's runs) add the shaft and tower-base
        DEL columns and a sentence on them per scenario.
    rigid : list of dict, optional
        The rows of the same comparison on the rigid turbines (default
        None: none); the load sentence then says whether the DELs pick the
        runs the rigid turbine's least pitch and T_g travel pick.
    command : str, optional
        The command named in the header (default ``windctl envelope``).
    """
    loads = any(all(k in r for k in STRUCTURAL_LOADS) for r in rows)
    columns = _COLUMNS + (_LOAD_COLUMNS if loads else ())
    lines = [
        "# The whole envelope: baseline, iP and PI",
        "",
        f"Generated by `{command or 'windctl envelope'}` (fast engine, "
        "dt = 0.05 s); every number comes from the runs.",
        "",
        "Controllers (`windctl.control.envelope`; the iP and the PI with "
        "one switching rule: the torque loop acts while the pitch is at "
        "fine pitch, the pitch may leave fine pitch only at rated torque; "
        "the baseline with ROSCO's set-point smoothing between the two "
        "loops):",
        "",
        "- **baseline**: ROSCO-like, T_g = K w^2 (K = 1/2 rho pi R^5 "
        "Cp_max / lambda_opt^3) up to a region-2.5 torque PI on rated "
        "speed, constant power in region 3, pitch PI scheduled on the "
        "pitch from pole placement (zeta 0.7, omega_n 0.6 rad/s) on "
        "ROSCO's 30 winds above rated with its straight-line fit, rate "
        "limits, integrator saturation, and ROSCO's features "
        "(docs/rosco.md): the speed low-pass filtered (first order, "
        "1.5708 rad/s), set-point smoothing, peak shaving at 80 % of "
        "the peak thrust where the rotor table has Ct (NREL 5MW; the "
        "paper's analytic turbine has none);",
        "- **ip**: the paper's torque iP (tracking lambda_opt V / R) and "
        "pitch iP (K_P 0.45 and 4 1/s, tau = 20 s, alpha transferred by "
        "the paper's ratio alpha / b); **ip (tau 2 s)** the same with a "
        "2 s estimator window; **alpha scheduled**: the pitch iP's alpha "
        "follows the plant's gain b over region 3 (same ratio alpha / b "
        "at every integer wind speed), scheduled on the pitch;",
        "- **pi (Z-N)**: Ziegler-Nichols PIs (ultimate gain with the "
        "default lags) at the middle of region 2 and of region 3; "
        "**scheduled**: the pitch PI tuned at every integer wind speed "
        "of region 3 and scheduled on the pitch.",
        "",
        "Scenarios: `envelope-ramp` (cut-in -> cut-out -> cut-in, "
        "1200 s), `rated-crossing` (harmonic wind around rated, the "
        "paper's absolute amplitudes, 600 s), `gust-step` (steps V_r-2 -> "
        "V_r+3 -> V_r-2 -> V_r+6 -> V_r-2 m/s, 500 s).  omega MAE against "
        "the steady speed of the instantaneous wind; Pe error where the "
        "wind is above rated; regions: time (s) in 1.5 / 2 / 2.5 / 3.  "
        "Energy alone is not a fair score around rated: a rotor allowed "
        "to overspeed stores and harvests more, so read it with omega max "
        "and the actuator travel.",
        "",
        "Safety: a run is flagged when its rotor crosses the turbine's "
        "overspeed safety limit (`TurbineParams.omega_overspeed` = "
        "`overspeed_factor` x omega_rated, default 1.2: the convention of "
        "ROSCO's generator-speed shutdown threshold `SD_MaxGenSpd`, 20 % "
        "above rated; a protection system would have tripped the turbine "
        "there) or when its actuators could not follow its demands "
        "(`actuators_realisable` = 0).  Overspeed events count the upward "
        "crossings of the limit over the whole run.  \"Most energy\" and "
        "\"least pitch travel\" are picked among the unflagged runs, and "
        "name the flagged runs that would have beaten them.",
        "",
    ]
    if loads:
        m = sorted({m for _, m, _ in STRUCTURAL_LOADS.values()})
        lines += [
            "Loads (structured turbines): the low-speed-shaft torque and "
            "the tower-base fore-aft moment as damage-equivalent loads, "
            "DEL = (sum_i n_i S_i^m / N_eq)^(1/m) over the rainflow ranges "
            "S_i (ASTM E1049-85) of the whole run, Woehler exponent m = "
            + " / ".join(f"{x:g}" for x in m) + " (steel), N_eq = "
            f"{EQUIVALENT_FREQUENCY:g} Hz x the duration "
            "(`windctl.analysis.loads`).  \"Least shaft DEL\" and \"least "
            "tower-base DEL\" are picked among the unflagged runs"
            + (", and set against the picks of the same runs on the rigid "
               "turbine (least pitch travel, least T_g travel)"
               if rigid else "") + ".",
            ""]
    for turbine in dict.fromkeys(r["turbine"] for r in rows):
        for scenario in dict.fromkeys(r["scenario"] for r in rows):
            sel = [r for r in rows if r["turbine"] == turbine
                   and r["scenario"] == scenario]
            if not sel:
                continue
            lines += [f"## {turbine}, {scenario}", "",
                      f"Overspeed safety limit "
                      f"{sel[0]['omega_overspeed']:.3f} rad/s.", "",
                      "| controller | " + " | ".join(
                          h for _, h, _, _ in columns)
                      + " | regions (s) | safety |",
                      "|---" * (len(columns) + 3) + "|"]
            for r in sel:
                if "error" in r:
                    cells = ["left the model's domain"] + [""] * (
                        len(columns) + 1)
                else:
                    cells = [f.format(r[k] * s) for k, _, f, s in columns]
                    cells.append(_regions(r))
                    cells.append("; ".join(safety_flags(r)) or "ok")
                lines.append(f"| {r['controller']} | " + " | ".join(cells)
                             + " |")
            errors = [r for r in sel if "error" in r]
            ok = [r for r in sel if "error" not in r]
            lines.append("")
            if ok:
                best, note = _best(ok, "energy_mwh", max)
                calm = min(ok, key=lambda r: r["omega_max"])
                least, lnote = _best(ok, "pitch_travel_deg", min)
                most = ("none unflagged, " + note if best is None else
                        f"{best['controller']} ({best['energy_mwh']:.4f} "
                        f"MWh, omega max {best['omega_max']:.3f} rad/s"
                        f"{note})")
                fewest = ("none unflagged, " + lnote if least is None else
                          f"{least['controller']} "
                          f"({least['pitch_travel_deg']:.0f} deg{lnote})")
                lines += [f"Most energy among the unflagged runs: {most}; "
                          f"lowest overspeed: {calm['controller']} "
                          f"({calm['omega_max']:.3f} rad/s); least pitch "
                          f"travel among the unflagged runs: {fewest}.",
                          ""]
                if loads:
                    same = [r for r in rigid or () if "error" not in r
                            and r["turbine"] == turbine
                            and r["scenario"] == scenario]
                    lines += [_load_verdict(ok, same), ""]
            for r in errors:
                lines += [f"- {r['controller']}: {r['error']}", ""]
    return "\n".join(lines).rstrip() + "\n"


def plot_envelope(results, title=None):
    """Wind, ω, β, T_g and P_e of envelope runs on one scenario, overlaid.

    Parameters
    ----------
    results : dict
        :class:`windctl.sim.result.ScenarioResult` by label (same
        scenario and turbine).
    title : str, optional

    Returns
    -------
    fig : matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    first = next(iter(results.values()))
    p = first.turbine
    fig, ax = plt.subplots(5, 1, figsize=(9, 9.5), sharex=True)
    ax[0].plot(first.T, first.v, color="k", lw=0.8)
    for label, r in results.items():
        ax[1].plot(r.T, r.signals["omega"], lw=0.8, label=label)
        ax[2].plot(r.T, r.signals["beta"], lw=0.8)
        ax[3].plot(r.T, r.signals["Tg"] / 1e3, lw=0.8)
        ax[4].plot(r.T, r.signals["Pe"] / 1e3, lw=0.8)
    ax[1].axhline(p.omega_rated, color="grey", ls=":", lw=0.8)
    ax[4].axhline(p.power_rated / 1e3, color="grey", ls=":", lw=0.8)
    for a, lab in zip(ax, ("V (m/s)", "omega (rad/s)", "beta (deg)",
                           "Tg (kN m)", "Pe (kW)")):
        a.set_ylabel(lab)
    ax[-1].set_xlabel("t (s)")
    ax[1].legend(loc="upper left", bbox_to_anchor=(1.0, 1.0))
    ax[0].set_title(title or first.scenario)
    fig.tight_layout()
    return fig
