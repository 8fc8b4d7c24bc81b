"""The fast engine against the python-control path, measured side by side.

    python benchmarks/bench_engine.py [--repeat 5] [--skip-control]

In one process, on the 600 s high-wind iP run at dt = 0.05 s
(``run_scenario("high-wind", "ip")``, the paper's gains, N = 400):

1. per-run wall time (best of `--repeat`) of the python-control path, of
   the engine compiled with numba and of the engine as plain Python, and
   their ratios;
2. numba's start-up: the first run in a fresh process with an empty
   cache (cold: compilation) and with the on-disk cache (warm), each in a
   subprocess;
3. cost per sample of the compiled engine against the window length N
   (direct O(N) and sliding O(1) estimators), the sample period and the
   duration;
4. peak memory (tracemalloc) of a 600 s run at dt = 0.01 s with the
   engine.

Timings depend on the machine's load: the ratios are measured in the same
run, one after the other.
"""

import argparse
import os
from dataclasses import replace
import subprocess
import sys
import tempfile
import time
import tracemalloc

import numpy as np

from windctl import kernels
from windctl.sim.fast import high_wind_response
from windctl.studies.scenarios import (run_scenario, ScenarioOptions,
                               paper_ip_params)
from windctl.wind import paper_high_wind


def best_time(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def plain(fn):
    """Run `fn` with the plain-Python kernels (WINDCTL_NO_NUMBA=1)."""
    def wrapped():
        old = os.environ.get("WINDCTL_NO_NUMBA")
        os.environ["WINDCTL_NO_NUMBA"] = "1"
        try:
            return fn()
        finally:
            if old is None:
                del os.environ["WINDCTL_NO_NUMBA"]
            else:
                os.environ["WINDCTL_NO_NUMBA"] = old
    return wrapped


def high_wind(dt=0.05, duration=600.0, window=20.0, form="auto"):
    """A closure running only the engine (no metrics, no wind)."""
    o = ScenarioOptions(dt=dt, duration=duration)
    ctrl = {k: replace(v, window=window)
            for k, v in paper_ip_params("high-wind", o).items()}
    T = dt * np.arange(int(round(duration / dt)) + 1)
    v = paper_high_wind(T)
    p = o.turbine
    w0, tg0 = p.omega_rated, p.power_rated / p.omega_rated
    sig = dict(v=v[0], omega=w0, omega_ref=w0, Tg_cmd=tg0, Tg=tg0,
               beta=30.0, Pe_meas=tg0 * w0, Pe_ref=p.power_rated)

    def run():
        return high_wind_response(ctrl["pitch"], ctrl["torque"], T, v, sig,
                                  dt=dt, estimator_form=form)
    return run, T.size


_STARTUP = ("import time; t0 = time.perf_counter(); "
            "from windctl.studies.scenarios import run_scenario; "
            "run_scenario('high-wind', 'ip', engine='fast'); "
            "t1 = time.perf_counter(); "
            "run_scenario('high-wind', 'ip', engine='fast'); "
            "t2 = time.perf_counter(); print(t1 - t0, t2 - t1)")


def startup(cache_dir=None):
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    out = subprocess.run([sys.executable, "-c", _STARTUP], env=env,
                         check=True, capture_output=True, text=True).stdout
    first, second = map(float, out.split())
    return first, second


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--skip-control", action="store_true",
                        help="do not time the python-control path")
    args = parser.parse_args()
    if not kernels.numba_available():
        sys.exit("this benchmark needs numba (pip install "
                 '"windctl[fast]") and WINDCTL_NO_NUMBA unset')

    print("1. 600 s high-wind iP run, dt = 0.05 s (12,001 samples), "
          "run_scenario end to end")
    run_scenario("high-wind", "ip", engine="fast", duration=5)   # warm up
    fast = best_time(lambda: run_scenario("high-wind", "ip",
                                          engine="fast"), args.repeat)
    slow = best_time(plain(lambda: run_scenario("high-wind", "ip",
                                                engine="fast")),
                     max(1, args.repeat // 2))
    engine_only, _ = high_wind()
    fast_loop = best_time(engine_only, args.repeat)
    slow_loop = best_time(plain(engine_only), max(1, args.repeat // 2))
    rows = [("engine, compiled (numba)", fast, fast_loop),
            ("engine, plain Python", slow, slow_loop)]
    if not args.skip_control:
        ctl = best_time(lambda: run_scenario("high-wind", "ip"), 1)
        rows.insert(0, ("python-control path", ctl, float("nan")))
    print(f"   {'path':28s} {'per run':>10s} {'loop only':>10s} "
          f"{'python-control / this':>22s}")
    for name, t, loop in rows:
        ratio = rows[0][1] / t if not args.skip_control else float("nan")
        print(f"   {name:28s} {1e3 * t:8.1f} ms {1e3 * loop:8.1f} ms "
              f"{ratio:21.0f}x")

    print("\n2. numba start-up (first and second run in a new process)")
    with tempfile.TemporaryDirectory() as tmp:
        cold = startup(tmp)
    warm = startup()
    print(f"   cold (empty cache, compiles): first {cold[0]:.2f} s, "
          f"second {1e3 * cold[1]:.1f} ms")
    print(f"   warm (on-disk cache):         first {warm[0]:.2f} s, "
          f"second {1e3 * warm[1]:.1f} ms")

    print("\n3. compiled engine, cost per sample (µs), high-wind iP")
    print(f"   {'window τ (s)':>12s} {'N':>6s} {'direct':>8s} "
          f"{'sliding':>8s}   (dt = 0.05 s, 600 s)")
    for window in (1.0, 5.0, 20.0, 50.0, 100.0):
        cost = []
        for form in ("direct", "sliding"):
            run, n = high_wind(window=window, form=form)
            run()
            cost.append(1e6 * best_time(run, args.repeat) / n)
        print(f"   {window:12g} {int(round(window / 0.05)):6d} "
              f"{cost[0]:8.2f} {cost[1]:8.2f}")
    print(f"   {'dt (s)':>12s} {'N':>6s} {'direct':>8s} {'sliding':>8s}"
          f"   (τ = 20 s, 600 s)")
    for dt in (0.1, 0.05, 0.02, 0.01):
        cost = []
        for form in ("direct", "sliding"):
            run, n = high_wind(dt=dt, form=form)
            run()
            cost.append(1e6 * best_time(run, max(1, args.repeat // 2)) / n)
        print(f"   {dt:12g} {int(round(20 / dt)):6d} {cost[0]:8.2f} "
              f"{cost[1]:8.2f}")
    print(f"   {'duration (s)':>12s} {'steps':>6s} {'run (ms)':>8s} "
          f"{'us/step':>8s}   (dt = 0.05 s, auto)")
    for duration in (150.0, 300.0, 600.0, 1200.0, 2400.0):
        run, n = high_wind(duration=duration)
        t = best_time(run, args.repeat)
        print(f"   {duration:12g} {n:6d} {1e3 * t:8.2f} {1e6 * t / n:8.2f}")

    print("\n4. peak memory of a 600 s run at dt = 0.01 s (60,001 samples)")
    tracemalloc.start()
    r = run_scenario("high-wind", "ip", engine="fast", dt=0.01)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    import resource
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"   tracemalloc peak {peak / 1e6:.1f} MB during the run "
          f"(result holds {len(r.response.output_labels)} signals); "
          f"process max RSS so far {rss:.0f} MB")


if __name__ == "__main__":
    main()
