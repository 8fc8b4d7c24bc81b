"""Full-envelope runs: python-control against the fast engine, side by side.

    python benchmarks/bench_envelope.py [--repeat 3] [--duration 120]

In one process, on `rated-crossing` (the hardest case for the switching)
of the NREL 5 MW at dt = 0.05 s, for each controller (baseline; baseline
with ROSCO's extended Kalman filter wind estimator and TSR tracking; ip
with a 2 s window; Z–N pi): best-of-`repeat` wall time per run of
:func:`windctl.studies.envelope.envelope_response` with ``engine="control"``,
``engine="fast"`` plain Python and compiled (numba, warm cache), and the
largest difference between the paths (relative, every signal).  Timings
depend on the machine's load: compare the ratios of one run.
"""

import argparse
import time

import numpy as np

from windctl import kernels
from windctl.studies.envelope import (envelope_control, envelope_response,
                                   envelope_wind)


def best(f, repeat):
    t = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        t.append(time.perf_counter() - t0)
    return min(t), out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--duration", type=float, default=120.0)
    ap.add_argument("--turbine", default="nrel-5mw")
    a = ap.parse_args(argv)
    T = 0.05 * np.arange(int(round(a.duration / 0.05)) + 1)
    v = envelope_wind("rated-crossing", T, a.turbine)
    jit = kernels.numba_available()
    print(f"{a.turbine}, rated-crossing, {a.duration:g} s at dt = 0.05 s "
          f"({T.size} samples), best of {a.repeat}")
    print(f"{'controller':>16} {'control (s)':>12} {'plain (s)':>10} "
          f"{'numba (s)':>10} {'control/numba':>14} {'max rel. diff':>14}")
    rows = (("baseline", "baseline", {}),
            ("baseline+ekf+tsr", "baseline",
             {"wind_estimator": "ekf", "torque_control": "tsr-tracking"}),
            ("ip", "ip", {"window": 2.0}), ("pi", "pi", {}))
    for label, name, opts in rows:
        c = envelope_control(name, a.turbine, **opts)
        tc, ref = best(lambda: envelope_response(c, T, v, "control"),
                       a.repeat)
        tp, _ = best(lambda: envelope_response(c, T, v, "fast", jit=False),
                     a.repeat)
        if jit:
            envelope_response(c, T, v, "fast", jit=True)      # warm up
            tj, fast = best(lambda: envelope_response(c, T, v, "fast",
                                                      jit=True), a.repeat)
        else:
            tj, fast = float("nan"), ref
        diff = max(float(np.max(np.abs(fast[k] - ref[k])
                                / (1.0 + np.abs(ref[k])))) for k in ref)
        print(f"{label:>16} {tc:12.3f} {tp:10.3f} {tj:10.4f} "
              f"{tc / tj:14.0f} {diff:14.2e}")


if __name__ == "__main__":
    main()
