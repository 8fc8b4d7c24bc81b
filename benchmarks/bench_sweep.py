"""Time a 1000-run gain sweep on this machine's cores.

    python benchmarks/bench_sweep.py [--jobs 2] [--engine fast]
                                     [--duration 600] [--runs 1000]
                                     [--skip-dask]

The high-wind iP over a grid of its two gains, pitch.K_P × torque.K_P
(40 × 25 = 1000 runs of 600 s at dt = 0.05 s), through
:func:`windctl.studies.sweep.sweep`, once on a ``ProcessPoolExecutor`` and once on
a Dask ``LocalCluster`` of as many worker processes, from the same call.
Each time includes the start-up of the workers (and, with numba, the
loading or compiling of the kernels in each of them): it is the wall
time a user waits.  Both sweeps must give the same table.
"""

import argparse
import math
import os
import time

import numpy as np


def _grid(runs):
    """About `runs` points: pitch.K_P in [2, 6], torque.K_P in [1.5, 4.5]."""
    nx = max(2, round(math.sqrt(runs * 1.6)))
    ny = max(1, round(runs / nx))
    return {"pitch.K_P": np.round(np.linspace(2.0, 6.0, nx), 12).tolist(),
            "torque.K_P": np.round(np.linspace(1.5, 4.5, ny), 12).tolist()}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=os.cpu_count())
    parser.add_argument("--engine", default="fast")
    parser.add_argument("--duration", type=float, default=600.0)
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--skip-dask", action="store_true")
    args = parser.parse_args()

    t_import = time.perf_counter()
    from windctl.studies.sweep import sweep
    from windctl import kernels
    t_import = time.perf_counter() - t_import
    axes = _grid(args.runs)
    n = len(axes["pitch.K_P"]) * len(axes["torque.K_P"])
    print(f"high-wind iP, {len(axes['pitch.K_P'])} x "
          f"{len(axes['torque.K_P'])} = {n} runs of {args.duration:g} s, "
          f"engine {args.engine} (numba: {kernels.numba_available()}), "
          f"{args.jobs} workers on {os.cpu_count()} cores")
    print(f"import windctl.studies.sweep: {t_import:.2f} s")
    kw = dict(engine=args.engine, duration=args.duration, progress=False)

    t0 = time.perf_counter()
    pool = sweep("high-wind", axes, jobs=args.jobs, **kw)
    t_pool = time.perf_counter() - t0
    print(f"ProcessPoolExecutor: {t_pool:6.2f} s wall "
          f"({1e3 * t_pool * args.jobs / n:.1f} ms per run per worker), "
          f"{pool.attrs['failed']} failed")

    if not args.skip_dask:
        from distributed import Client, LocalCluster
        t0 = time.perf_counter()
        with LocalCluster(n_workers=args.jobs, threads_per_worker=1,
                          processes=True, dashboard_address=":0") as cluster, \
                Client(cluster) as client:
            t_up = time.perf_counter() - t0
            dask = sweep("high-wind", axes, executor=client.get_executor(),
                         **kw)
        t_dask = time.perf_counter() - t0
        print(f"Dask LocalCluster:   {t_dask:6.2f} s wall (cluster start "
              f"{t_up:.2f} s), {dask.attrs['failed']} failed")
        same = pool.drop(columns="run").equals(dask.drop(columns="run"))
        print(f"same table from both: {same}")
    best = pool.loc[pool["omega_mae"].idxmin()]
    print(f"lowest omega MAE {best['omega_mae']:.4f} rad/s at pitch.K_P = "
          f"{best['pitch.K_P']:g}, torque.K_P = {best['torque.K_P']:g}")


if __name__ == "__main__":
    main()
