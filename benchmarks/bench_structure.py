"""The fast engine's cost of the structure: rigid vs drivetrain, tower, full,
and of the second-order pitch actuator (rigid and full).

    python benchmarks/bench_structure.py [--repeat 5] [--duration 600]

In one process, the NREL 5MW envelope loop with the baseline controller on
a 600 s turbulent wind (IEC class B, 14 m/s mean, seed 0) at dt = 0.05 s,
on the compiled kernels (numba; the plain kernels with --plain): the
wall time (best of `--repeat`, after one warm-up run that compiles) of
each structure (and of the rigid and full turbines with the second-order
pitch actuator, ``+pitch``) and its ratio to the rigid turbine's, of the
engine alone
(:func:`windctl.sim.fast.envelope_response`, the controller built once)
and of the whole run (:func:`windctl.studies.envelope.run_envelope`: the
controller's design, the run, its metrics and DELs).  The
runs are measured one after the other in the same process, so that the
ratios hold under the machine's load.
"""

import argparse
import dataclasses
import os
import time

from windctl.model.structure import STRUCTURES
from windctl.model.turbine import load_turbine
from windctl.studies import scenarios
from windctl.sim.fast import envelope_response
from windctl.studies.envelope import envelope_control, run_envelope


def best_time(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--duration", type=float, default=600.0)
    parser.add_argument("--plain", action="store_true",
                        help="the plain-Python kernels (WINDCTL_NO_NUMBA)")
    args = parser.parse_args(argv)
    if args.plain:
        os.environ["WINDCTL_NO_NUMBA"] = "1"
    nrel = load_turbine("nrel-5mw")
    o = scenarios.ScenarioOptions(turbine=nrel, wind_mean=14.0, seed=0,
                                  duration=args.duration,
                                  turbulence_class="B")
    T, v = scenarios.load_case_wind("turbulent", o)
    engine, whole = {}, {}
    configs = [(s, "ideal") for s in STRUCTURES] + [
        ("rigid", "second-order"), ("full", "second-order")]
    names = []
    for structure, actuator in configs:
        name = structure + ("+pitch" if actuator != "ideal" else "")
        names.append(name)
        t = dataclasses.replace(nrel, structure=structure,
                                pitch_actuator=actuator)
        control = envelope_control("baseline", t)

        def run():
            return run_envelope("turbulent", "baseline", t, engine="fast",
                                duration=args.duration, wind=v)

        def step():
            return envelope_response(control, T, v)

        run()                                   # compile / warm up
        engine[name] = best_time(step, args.repeat)
        whole[name] = best_time(run, args.repeat)
    kind = "plain Python" if args.plain else "compiled"
    print(f"NREL 5MW, baseline, {args.duration:g} s turbulent run at "
          f"dt = 0.05 s, fast engine ({kind}), best of {args.repeat}:")
    print(f"  {'structure':<11} {'engine (ms)':>12} {'ratio':>6} "
          f"{'whole run (ms)':>15} {'ratio':>6}")
    for name in names:
        print(f"  {name:<11} {1e3 * engine[name]:12.1f} "
              f"{engine[name] / engine['rigid']:6.2f} "
              f"{1e3 * whole[name]:15.1f} "
              f"{whole[name] / whole['rigid']:6.2f}")


if __name__ == "__main__":
    main()
