"""The verdicts of a controller comparison on physical loads.

A comparison on the rigid one-mass turbine can only rank the controllers'
loads by the DEL of the generator-torque *command* (``tg_del_knm``): the
model has no shaft and no tower.  :func:`loads_markdown` puts the same
comparison on a structured turbine (drivetrain torsion and tower fore-aft,
:mod:`windctl.model.structure`) beside it and states, pair by pair and
wind by wind, whether the verdict of the T_g command DEL holds on the
low-speed-shaft torque DEL and the tower-base fore-aft moment DEL, and what
ROSCO's generator-speed low-pass and notch filters (the ``+lpf`` and
``+notch`` variants of :data:`windctl.studies.envelope.CONTROLLER_VARIANTS`)
buy in loads and cost in tracking.  ``windctl compare --structure full --report FILE.md``
runs both comparisons and writes the report; every sentence of its
verdicts is written from the numbers.  The text is deterministic: no run
time, no date.
"""

import math
import os

from ..analysis import stats
from ..analysis.loads import STRUCTURAL_LOAD_NAMES
from ..sim.result import METRIC_UNITS
from ..studies.compare import Comparison, metric_label

__all__ = ["loads_markdown", "write_loads_report", "verdict",
           "filter_pairs", "controller_pairs", "REPORT_METRICS",
           "LOAD_METRICS", "TRACKING_METRICS"]

#: The loads of the structured turbine that the verdicts are read on.
LOAD_METRICS = ("T_lss_del_knm", "M_tower_base_del_mnm")

#: The tracking metrics of the tables and of a filter's cost.
TRACKING_METRICS = ("omega_mae", "omega_std", "pe_mae_kw", "energy_kwh")

#: The columns of the report's tables.
REPORT_METRICS = TRACKING_METRICS + ("tg_del_knm",) + LOAD_METRICS


def verdict(row):
    """The word of a paired difference: ``"lower"`` or ``"higher"`` when it
    is practical (resolved and above the threshold), ``"resolved, below
    threshold"``, else ``"not resolved"``.

    Examples
    --------
    >>> verdict(dict(mean_diff=-3.0, resolved=True, practical=True))
    'lower'
    >>> verdict(dict(mean_diff=0.1, resolved=False, practical=False))
    'not resolved'
    """
    if row["practical"]:
        return "lower" if row["mean_diff"] < 0 else "higher"
    return "resolved, below threshold" if row["resolved"] else "not resolved"


def _key(label):
    """(controller, filters) of an arm: its ``+`` suffixes but ``nolpf``."""
    parts = str(label).split("+")
    return parts[0], frozenset(parts[1:]) - {"nolpf"}


def controller_pairs(controllers):
    """(controller, reference) pairs of the unfiltered arms: every pair of
    different controllers, in the order given (a ``+nolpf`` arm is its
    controller without a filter).

    Examples
    --------
    >>> controller_pairs(["baseline+nolpf", "baseline+lpf", "ip", "pi"])
    [('ip', 'baseline+nolpf'), ('pi', 'baseline+nolpf'), ('pi', 'ip')]
    """
    bare = {}
    for c in controllers:
        base, filters = _key(c)
        if not filters:
            bare.setdefault(base, c)
    arms = list(bare.values())
    return [(a, b) for i, b in enumerate(arms) for a in arms[i + 1:]]


def filter_pairs(controllers):
    """(filtered, unfiltered) pairs of the arms: an arm with filter
    suffixes (``+lpf``, ``+notch``) and the same controller without any
    (bare or ``+nolpf``).

    Examples
    --------
    >>> filter_pairs(["baseline+nolpf", "baseline+lpf",
    ...               "baseline+nolpf+notch", "ip", "ip+lpf"])
    [('baseline+lpf', 'baseline+nolpf'), ('baseline+nolpf+notch', 'baseline+nolpf'), ('ip+lpf', 'ip')]
    """
    bare = {}
    for c in controllers:
        base, filters = _key(c)
        if not filters:
            bare.setdefault(base, c)
    return [(c, bare[_key(c)[0]]) for c in controllers
            if _key(c)[1] and _key(c)[0] in bare]


def _diff(c, metric, wind, controller, reference):
    """The paired-difference row of `controller` vs `reference` at `wind`
    (a dict), or None without pairs."""
    df = c.table[(c.table["wind"] == wind)
                 & c.table["controller"].isin([controller, reference])]
    if metric not in df.columns or df[metric].isna().all():
        return None
    d = stats.paired_differences(
        df, metric, reference, confidence=c.info["confidence"],
        practical_threshold=c.info["practical_threshold"])
    if not len(d):
        return None
    return d.iloc[0].to_dict()


#: A reference mean below this (in the metric's unit) is zero to
#: round-off: the difference is given without a relative one.
_ZERO = 1e-6


def _rel(row, metric=None):
    """'+12.3 kN*m (+4.5%)' from a paired-difference row."""
    if row is None:
        return "—"
    d, r = row["mean_diff"], row["relative"]
    unit = METRIC_UNITS.get(metric or row["metric"], "")
    text = f"{d:+.3g} {unit}".rstrip()
    if math.isfinite(r) and r != 0 and abs(d / r) > _ZERO:
        text += f" ({r:+.1%})"
    return text


def _cell(row):
    """'−24.0 kN*m (−3.1%), lower' from a paired-difference row."""
    if row is None:
        return "—"
    return f"{_rel(row)}, {verdict(row)}"


def _mean(c, wind, controller, metric):
    g = c.summary[(c.summary["wind"] == wind)
                  & (c.summary["controller"] == controller)
                  & (c.summary["metric"] == metric)]
    if not len(g) or not math.isfinite(g["mean"].iloc[0]):
        t = c.table[(c.table["wind"] == wind)
                    & (c.table["controller"] == controller)
                    & c.table["error"].isna()]
        if metric not in t.columns or t[metric].isna().all():
            return "—"
        return f"{t[metric].mean():.4g}"
    r = g.iloc[0]
    h = (r["ci_high"] - r["ci_low"]) / 2
    return (f"{r['mean']:.4g} ± {h:.2g}" if math.isfinite(h)
            else f"{r['mean']:.4g}")


def _change(rigid_word, load_word):
    """How the verdict of a load compares with the rigid T_g DEL's."""
    signs = {"lower": -1, "higher": 1}
    a, b = signs.get(rigid_word), signs.get(load_word)
    if a is not None and b is not None:
        return "holds" if a == b else "**reverses**"
    if a is None and b is None:
        return "neither resolved"
    return "**appears**" if a is None else "**vanishes**"


#: What each structure adds to the rigid turbine.
_STRUCTURES = {"drivetrain": "drivetrain torsion",
               "tower": "the tower's first fore-aft mode",
               "full": "drivetrain torsion and the tower's first fore-aft "
                       "mode"}

#: The sentence of each change of verdict.
_CHANGE_TEXT = {"**reverses**": "the verdict reverses",
                "**appears**": "a difference appears that the T_g command "
                               "DEL does not show",
                "**vanishes**": "the difference vanishes"}


def _check(structured, rigid):
    for name, c in (("structured", structured), ("rigid", rigid)):
        if not isinstance(c, Comparison):
            raise TypeError(f"{name} must be a Comparison, got "
                            f"{type(c).__name__}")
    if structured.info.get("structure", "rigid") == "rigid":
        raise ValueError("structured must be a comparison on a structured "
                         "turbine (structure drivetrain, tower or full)")
    if rigid.info.get("structure", "rigid") != "rigid":
        raise ValueError("rigid must be a comparison on the rigid turbine, "
                         f"got structure {rigid.info['structure']!r}")
    for key in ("controllers", "winds", "seeds", "duration",
                "turbulence_class"):
        if structured.info[key] != rigid.info[key]:
            raise ValueError(f"the two comparisons differ in {key}: "
                             f"{structured.info[key]!r} vs "
                             f"{rigid.info[key]!r}")


def loads_markdown(structured, rigid, command=None):
    """The Markdown report of a comparison on physical loads.

    Parameters
    ----------
    structured : Comparison
        :func:`windctl.studies.compare.compare` on a structured turbine.
    rigid : Comparison
        The same controllers, winds, seeds, class and duration on the
        rigid one-mass turbine: the reference of the verdicts.
    command : str, optional
        The command that wrote the report (its first line).

    Returns
    -------
    text : str

    Raises
    ------
    ValueError
        If `structured` is on the rigid turbine, `rigid` is not, or the
        two differ in controllers, winds, seeds, duration or class.
    TypeError
        If either is not a Comparison.
    """
    _check(structured, rigid)
    s, r = structured, rigid
    i = s.info
    ctrls = list(i["controllers"])
    n = len(i["seeds"])
    L = ["# Controller verdicts on physical loads\n"]
    if command:
        L.append(f"Generated by `{command}` (`windctl.report.loads."
                 "write_loads_report`); every number below comes from that "
                 "run.\n")
    L.append("## Setup\n")
    L.append(
        f"* Turbine {i['turbine_name']}, structure `{i['structure']}` "
        f"({_STRUCTURES[i['structure']]}), beside the "
        "same turbine rigid (one mass): the same controllers, the same "
        f"turbulent records (IEC class {i['turbulence_class']}, seeds 0 … "
        f"{n - 1}, {i['duration']:g} s at dt = {i['dt']:g} s, metrics over "
        f"[{i['window'][0]:g}, {i['window'][1]:g}] s), engine "
        f"{i['engine']}.")
    L.append(
        "* Loads: " + "; ".join(
            f"`{m}` the {STRUCTURAL_LOAD_NAMES[m]} ({METRIC_UNITS[m]})"
            for m in LOAD_METRICS)
        + "; `tg_del_knm` the DEL of the generator-torque command (m = 4, "
        "1 Hz), the only torque DEL a one-mass model has. DELs by "
        "rainflow counting, equivalent cycles 1 Hz × the window.")
    L.append(
        "* A verdict is *lower* / *higher* when the paired difference over "
        f"the seeds is resolved (its {i['confidence']:.0%} interval excludes "
        "0) and larger than "
        f"{i['practical_threshold']:.0%} of the reference's mean; "
        "percentages are the mean paired difference over the reference's "
        "mean.")
    L.append(
        "* Controllers: " + ", ".join(f"`{c}`" for c in ctrls)
        + "; `+lpf` is ROSCO's first-order generator-speed low-pass filter "
        "(1.5708 rad/s, the NREL-5MW DISCON.IN's `F_LPFCornerFreq`) in front "
        "of the controller's laws, `+nolpf` the controller without it, "
        "`+notch` ROSCO's notch filter on the speed at the free–free "
        "drivetrain frequency (β_num = 0, β_den = 0.25, ROSCO's toolbox "
        "values). The gains are the controllers' own, tuned without the "
        "filters. On the structured turbine every controller measures the "
        "generator speed.\n")
    # --- verdicts ------------------------------------------------------
    pairs = controller_pairs(ctrls)
    rows, counts, changes = [], {}, []
    for w in i["winds"]:
        for a, b in pairs:
            rg = _diff(r, "tg_del_knm", w, a, b)
            rw = verdict(rg) if rg else "—"
            cells = [f"{w:g}", f"`{a}` vs `{b}`", _cell(rg)]
            for m in LOAD_METRICS:
                d = _diff(s, m, w, a, b)
                ch = _change(rw, verdict(d)) if d else "—"
                counts[(m, ch)] = counts.get((m, ch), 0) + 1
                cells += [_cell(d), ch]
            rows.append("| " + " | ".join(cells) + " |")
            d = _diff(s, "T_lss_del_knm", w, a, b)
            if rg and d and _change(rw, verdict(d)) != "holds" \
                    and _change(rw, verdict(d)) != "neither resolved":
                changes.append(
                    f"* {w:g} m/s, `{a}` against `{b}`: the rigid turbine's "
                    f"T_g command DEL says {rw} ({_rel(rg)}); the shaft "
                    f"torque DEL says {verdict(d)} ({_rel(d)}): "
                    + _CHANGE_TEXT[_change(rw, verdict(d))] + ".")
    L.append("## Verdicts: the T_g command DEL against the physical loads\n")
    n_pairs = len(rows)
    rev = {m: counts.get((m, "**reverses**"), 0) for m in LOAD_METRICS}
    held = {m: counts.get((m, "holds"), 0) for m in LOAD_METRICS}
    L.append(
        f"Of the {n_pairs} (wind, pair) verdicts of the rigid turbine's T_g "
        "command DEL, the low-speed-shaft torque DEL "
        f"reverses {rev['T_lss_del_knm']} and keeps "
        f"{held['T_lss_del_knm']}; the tower-base moment DEL reverses "
        f"{rev['M_tower_base_del_mnm']} and keeps "
        f"{held['M_tower_base_del_mnm']} (the others: a difference that "
        "appears or vanishes, or is resolved on neither).\n")
    L += changes
    if changes:
        L.append("")
    L.append("| wind (m/s) | controller vs reference | T_g command DEL, "
             "rigid | T_lss DEL, structured | change | tower-base DEL, "
             "structured | change |")
    L.append("|---|---|---|---|---|---|---|")
    L += rows
    L.append("")
    # --- the filter ----------------------------------------------------
    fp = filter_pairs(ctrls)
    if fp:
        L.append("## What the speed filters buy and cost (structured "
                 "turbine)\n")
        L.append("Paired differences of the filtered controller against "
                 "the same controller without the filter, on the same "
                 "seeds.\n")
        ms = LOAD_METRICS + TRACKING_METRICS
        L.append("| wind (m/s) | filtered vs unfiltered | "
                 + " | ".join(metric_label(m) for m in ms) + " |")
        L.append("|---|---|" + "---|" * len(ms))
        sentences, tally = [], {m: [] for m in LOAD_METRICS}
        for w in i["winds"]:
            for a, b in fp:
                ds = {m: _diff(s, m, w, a, b) for m in ms}
                L.append(f"| {w:g} | `{a}` vs `{b}` | "
                         + " | ".join(_cell(ds[m]) for m in ms) + " |")
                words = {m: verdict(ds[m]) if ds[m] else "—" for m in ms}
                for m in LOAD_METRICS:
                    tally[m].append(words[m])
                sentences.append(
                    f"* {w:g} m/s, `{a}`: shaft DEL {words['T_lss_del_knm']}"
                    f" ({_rel(ds['T_lss_del_knm'])}), tower DEL "
                    f"{words['M_tower_base_del_mnm']} "
                    f"({_rel(ds['M_tower_base_del_mnm'])}); ω MAE "
                    f"{words['omega_mae']} ({_rel(ds['omega_mae'])}), "
                    f"P_e MAE {words['pe_mae_kw']} "
                    f"({_rel(ds['pe_mae_kw'])}), "
                    f"energy {words['energy_kwh']} "
                    f"({_rel(ds['energy_kwh'])}).")
        L.append("")
        for m in LOAD_METRICS:
            ws = [x for x in tally[m]]
            L.append(
                f"Over the {len(ws)} (wind, filter) pairs the "
                f"{STRUCTURAL_LOAD_NAMES[m].split(' (')[0]} is lower with "
                f"the filter in {ws.count('lower')}, higher in "
                f"{ws.count('higher')}, not practically different in "
                f"{len(ws) - ws.count('lower') - ws.count('higher')}.")
        L.append("")
        L += sentences
        L.append("")
    # --- the means -----------------------------------------------------
    L.append("## Means over the seeds (± half width of the "
             f"{i['confidence']:.0%} interval)\n")
    cols = [(s, m, "structured") for m in REPORT_METRICS] \
        + [(r, "tg_del_knm", "rigid")]
    L.append("| wind (m/s) | controller | failed | overspeed runs | "
             + " | ".join(f"{metric_label(m).split(' (')[0]} ({k}, "
                          f"{METRIC_UNITS.get(m, '')})"
                          for _, m, k in cols) + " |")
    L.append("|---|---|---|---|" + "---|" * len(cols))
    for w in i["winds"]:
        for c in ctrls:
            t = s.table[(s.table["wind"] == w) & (s.table["controller"] == c)]
            failed = int(t["error"].notna().sum())
            sf = s.safety[(s.safety["wind"] == w)
                          & (s.safety["controller"] == c)]
            over = int(sf["n_overspeed"].iloc[0]) if len(sf) else 0
            L.append(f"| {w:g} | `{c}` | {failed}/{len(t)} | {over}/{len(t)}"
                     " | " + " | ".join(_mean(x, w, c, m)
                                        for x, m, _ in cols) + " |")
    L.append("")
    return "\n".join(L)


def write_loads_report(structured, rigid, path, command=None):
    """Write :func:`loads_markdown` to `path` (its folder is made).

    Returns
    -------
    text : str
        The Markdown written.
    """
    text = loads_markdown(structured, rigid, command)
    folder = os.path.dirname(os.fspath(path))
    if folder:
        os.makedirs(folder, exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return text
