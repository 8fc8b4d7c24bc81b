"""Time each scenario through control.input_output_response.

    python benchmarks/bench_scenarios.py [--repeat 1] [--dt 0.05]

Prints, for every scenario and controller, the number of steps, the best
wall time of `--repeat` runs (s) and the cost per step (µs).  The runs go
one after the other in this process (no parallelism).
"""

import argparse
import time

from windctl.studies.scenarios import CONTROLLERS, SCENARIOS, run_scenario


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--dt", type=float, default=0.05)
    args = parser.parse_args()
    import control
    print(f"python-control {control.__version__}, dt = {args.dt} s, "
          f"600 s per run")
    print(f"{'scenario':18s} {'controller':10s} {'steps':>6s} "
          f"{'time (s)':>9s} {'us/step':>8s}")
    total = 0.0
    for scenario in SCENARIOS:
        for controller in CONTROLLERS:
            best = float("inf")
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                res = run_scenario(scenario, controller, dt=args.dt)
                best = min(best, time.perf_counter() - t0)
            steps = len(res.signal("time"))
            total += best
            print(f"{scenario:18s} {controller:10s} {steps:6d} "
                  f"{best:9.2f} {1e6 * best / steps:8.0f}")
    print(f"total {total:.1f} s")


if __name__ == "__main__":
    main()
