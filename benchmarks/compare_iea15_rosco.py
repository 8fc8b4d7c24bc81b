"""windctl's baseline beside ROSCO's library on the IEA-15-240-RWT.

    python benchmarks/compare_iea15_rosco.py [--seeds 0 1] [--wind 16]

The turbine is written from ROSCO's shipped data (its IEA-15-240-RWT-
Monopile DISCON.IN and Cp_Ct_Cq table, cut-in 3 m/s, cut-out 25 m/s), as
``tests/test_cli_baseline_tuning.py`` builds it.  ``rosco`` is ROSCO's
library with that DISCON.IN (a scratch copy: the table's path made
absolute, ``LoggingLevel`` 0).  Three controllers, each in windctl's
envelope loop on the fast engine, dt = 0.05 s:

- ``baseline``: ``BaselineParams()`` (windctl's defaults);
- ``baseline-rosco-tuning``: ``BaselineParams(zeta=1.0, omega_n=0.2,
  torque_law="constant-torque")`` (ROSCO's IEA-15MW tuning);
- ``baseline-rosco-options``: :data:`ROSCO_IEA15_OPTIONS` (that tuning,
  ROSCO's second-order speed filter, ``ps_percent`` 1.0 and ``v_rated``);
- ``baseline-rosco-options-no-ps``: the same without the minimum-pitch
  table (``peak_shaving=None``);
- ``rosco``.

Also printed: windctl's minimum-pitch table (``peak_shaving_table`` at
1.0, rated wind 10.59 m/s) beside ROSCO's ``PS_BldPitchMin``.

Printed: steady winds every 2 m/s from 5 m/s to cut-out (200 s each;
not 3 m/s, the cut-in: at ω_min = 5 rpm the tip-speed ratio is 21.1,
outside the Cp table's λ range [2, 14.5], which starts at 4.33 m/s;
pitch, rotor speed and electrical power at the end), the gust-step and
rated-crossing scenarios, and 600 s class-B turbulent seeds (energy,
pitch travel, rotor-speed std, P_e std, peak rotor speed).  Needs the
``rosco`` package; under a minute (20 s measured on the shared machine).
"""

import argparse
import dataclasses
import os
import tempfile
from importlib import metadata

import numpy as np

from windctl.control.discon import (DisconControl, edit_discon_in,
                                    read_discon_in, rosco_library_path)
from windctl.design.baseline import (BaselineParams, baseline_control,
                                     peak_shaving_table)
from windctl.design.discon_in import turbine_file_from_discon_in
from windctl.model.turbine import load_turbine
from windctl.studies import scenarios
from windctl.studies.envelope import run_envelope

DT = 0.05

#: Every option of the baseline set as ROSCO's IEA-15MW tuning and
#: DISCON.IN set them (``IEA-15-240-RWT-Monopile_ROSCO.yaml``: zeta_pc
#: 1.0, omega_pc 0.2, zeta_vs 0.85, omega_vs 0.12, ps_percent 1.0,
#: v_rated 10.59; DISCON.IN: F_LPFType 2 at 1.0081 rad/s, damping 0.7).
ROSCO_IEA15_OPTIONS = BaselineParams(
    zeta=1.0, omega_n=0.2, torque_law="constant-torque", torque_zeta=0.85,
    torque_omega_n=0.12, speed_filter=2, filter_corner=1.0081,
    filter_damping=0.7, peak_shaving=1.0, rated_wind=10.59)


def iea15_case():
    """ROSCO's IEA-15-240-RWT-Monopile directory and DISCON.IN."""
    root = metadata.distribution("rosco").locate_file(
        "Examples/Test_Cases/IEA-15-240-RWT")
    case = os.path.join(os.fspath(root), "IEA-15-240-RWT-Monopile")
    return case, os.path.join(case, "IEA-15-240-RWT-Monopile_DISCON.IN")


def iea15_turbine(folder):
    """A windctl turbine file from ROSCO's IEA-15MW DISCON.IN, loaded."""
    _, infile = iea15_case()
    path = turbine_file_from_discon_in(
        infile, os.path.join(folder, "iea-15mw.toml"), name="iea-15mw")
    return load_turbine(path)


def rosco_iea15(p, folder):
    """ROSCO's library with its own IEA-15MW DISCON.IN (scratch copy)."""
    case, infile = iea15_case()
    table = os.path.normpath(os.path.join(case,
                                          read_discon_in(infile)["PerfFileName"]))
    copy = edit_discon_in(infile, os.path.join(folder, "DISCON.IN"),
                          {"PerfFileName": table, "LoggingLevel": 0})
    return DisconControl(p, rosco_library_path(), infile=copy)


def summary(s, T):
    """Energy (MWh), pitch travel (deg), ω std and max (rpm), P_e std (kW)."""
    rpm = 30 / np.pi
    return (np.trapezoid(s["Pe"], T) / 3.6e9,
            float(np.abs(np.diff(s["beta"])).sum()),
            float(np.std(s["omega"]) * rpm), float(np.max(s["omega"]) * rpm),
            float(np.std(s["Pe"]) / 1e3), float(np.max(s["beta"])))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="*", default=[0, 1])
    ap.add_argument("--wind", type=float, default=16.0)
    ap.add_argument("--steady", type=float, default=200.0)
    args = ap.parse_args(argv)
    folder = tempfile.mkdtemp(prefix="windctl-iea15-")
    p = iea15_turbine(folder)
    controls = {
        "baseline": baseline_control(p, BaselineParams()),
        "baseline-rosco-tuning": baseline_control(p, BaselineParams(
            zeta=1.0, omega_n=0.2, torque_law="constant-torque")),
        "baseline-rosco-options": baseline_control(p, ROSCO_IEA15_OPTIONS),
        "baseline-rosco-options-no-ps": baseline_control(
            p, dataclasses.replace(ROSCO_IEA15_OPTIONS, peak_shaving=None)),
        "rosco": rosco_iea15(p, folder),
    }
    rpm = 30 / np.pi
    values = read_discon_in(iea15_case()[1])
    vw, bw = peak_shaving_table(p, 1.0, rated_wind=10.59)
    print("# minimum pitch (deg): V (m/s), windctl, ROSCO's PS_BldPitchMin")
    for w in (10.0, 10.5, 11.0, 12.0, 14.0, 16.0, 20.0):
        ps = np.degrees(np.interp(w, values["PS_WindSpeeds"],
                                  values["PS_BldPitchMin"]))
        print(f"{w:g},{np.interp(w, vw, bw):.3f},{ps:.3f}")
    print("# steady winds, after", args.steady, "s: V (m/s), then per "
          "controller pitch (deg), rotor speed (rpm), P_e (kW)")
    print("V," + ",".join(f"{k} beta,{k} omega,{k} Pe" for k in controls))
    n = round(args.steady / DT) + 1
    for v in np.arange(5.0, 25.0 + 1e-9, 2.0):
        row = [f"{v:g}"]
        for c in controls.values():
            s = run_envelope("steady", turbine=p, control=c, engine="fast",
                             duration=args.steady, wind=np.full(n, v)).signals
            row += [f"{s['beta'][-1]:.3f}", f"{s['omega'][-1] * rpm:.3f}",
                    f"{s['Pe'][-1] / 1e3:.1f}"]
        print(",".join(row), flush=True)
    head = ("energy (MWh), pitch travel (deg), omega std (rpm), omega max "
            "(rpm), Pe std (kW), beta max (deg)")
    for scen in ("gust-step", "rated-crossing"):
        print(f"# {scen}: {head}")
        for name, c in controls.items():
            try:
                r = run_envelope(scen, turbine=p, control=c, engine="fast")
            except Exception as e:                  # report, go on
                print(f"{name}: failed: {e}")
                continue
            s = r.signals
            T = DT * np.arange(len(s["Pe"]))
            print(name + "," + ",".join(f"{x:.4g}" for x in summary(s, T)),
                  flush=True)
    for seed in args.seeds:
        o = scenarios.ScenarioOptions(turbine=p, wind_mean=args.wind,
                                      turbulence_class="B", seed=seed,
                                      duration=600.0)
        T, w = scenarios.load_case_wind("turbulent", o)
        print(f"# turbulent, class B, {args.wind:g} m/s, seed {seed}, 600 s: "
              f"{head}, drops to fine pitch (beta < 0.1 deg)")
        for name, c in controls.items():
            s = run_envelope("turbulent", turbine=p, control=c, engine="fast",
                             duration=600.0, wind=w).signals
            low = np.asarray(s["beta"]) < 0.1
            drops = int(np.sum(low[1:] & ~low[:-1]))
            print(name + "," + ",".join(f"{x:.4g}" for x in summary(s, T))
                  + f",{drops}", flush=True)


if __name__ == "__main__":
    main()
