"""Cost per sample of a Bladed-style controller library (ROSCO's DISCON),
alone and as a python-control block, measured side by side.

    python benchmarks/bench_discon.py [--duration 300] [--repeat 3]

In one process, NREL 5MW with ROSCO's own DISCON.IN (scratch copy), dt =
0.05 s, wind 14 m/s (region 3), best of `--repeat`:

1. the bare ``DISCON`` call through ctypes on a filled record;
2. :meth:`windctl.control.discon.ControllerLibrary.step` (record filled from
   windctl's units, demands converted back), with ``LoggingLevel`` 0 and
   with ROSCO's shipped ``LoggingLevel`` 1 (its debug file written every
   sample);
3. a plain Python loop: ``step`` and one RK4 sample of windctl's turbine
   (:func:`windctl.model.turbine.turbine_step`);
3b. the fast engine's envelope loop with ROSCO (``simulate`` of the
   envelope ``Loop`` with ``rosco_control``, engine "fast":
   :func:`windctl.sim.fast.library_response`, the library stepped around
   ``kernels.turbine_step``), and the same ``Loop`` on python-control;
4. the same loop as python-control blocks (the turbine block and
   :func:`windctl.control.discon.discon_controller`) through
   :func:`control.input_output_response`;
5. for scale, windctl's own baseline in its envelope loop on python-control
   (``envelope_response(..., engine="control")``);
6. building a controller: with and without the probe of the first call
   in a child process.

Needs the ``rosco`` package.  Timings depend on the machine's load.
"""

import argparse
import ctypes
import tempfile
import time

import numpy as np
import control as ct

from windctl.control.discon import (ControllerLibrary, discon_controller,
                                    rosco_control, rosco_discon_in,
                                    rosco_library_path)
from windctl.sim.loops import Loop
from windctl.sim.run import simulate
from windctl.studies.envelope import (ENVELOPE_SIGNALS, envelope_control,
                                   envelope_response)
from windctl.model.turbine import (TurbineParams, load_turbine, turbine_step,
                                   turbine_system)

DT = 0.05
V = 14.0
START = (1.26711, 43093.5 * 97, 8.0)        # ω (rad/s), T_g (N·m), β (deg)


def best(fn, repeat):
    """Best wall time (s) of `repeat` calls of fn()."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def bare_calls(lib, infile, n):
    """n bare DISCON calls on a record that `step` filled once."""
    def run():
        with ControllerLibrary(lib, infile, DT, probe=False) as c:
            c.step(0.0, START[0], V, START[1], START[2])
            fn, ptr = c._state["fn"], c._pointer
            fail, msg = c._fail, c._message
            rec = c._record
            rec[0] = 1.0                                # running
            args = (c._infile, c._outname, msg)
            for k in range(1, n):
                rec[1] = k * DT
                fn(ptr, ctypes.byref(fail), *args)
            if fail.value < 0:
                raise RuntimeError(f"DISCON failed: {msg.value!r}")
    return run


def steps(lib, infile, n):
    def run():
        with ControllerLibrary(lib, infile, DT, probe=False) as c:
            w, tg, beta = START
            for k in range(n):
                tg, beta = c.step(k * DT, w, V, tg, beta)
    return run


def plain_loop(lib, infile, p, n):
    def run():
        with ControllerLibrary(lib, infile, DT, probe=False) as c:
            w, tg, beta = START
            for k in range(n):
                t = k * DT
                new = c.step(t, w, V, tg, beta)
                w = float(turbine_step(t, [w], [V, tg, beta], p, DT)[0])
                tg, beta = new
    return run


def block_loop(lib, infile, p, T):
    def run():
        c = ControllerLibrary(lib, infile, DT, probe=False)
        ctrl = discon_controller(c, *START)
        loop = ct.interconnect([turbine_system(p, dt=DT), ctrl],
                               inputs=["v"], outputs=list(ENVELOPE_SIGNALS))
        ct.input_output_response(loop, T, np.full(T.size, V),
                                 X0=np.concatenate([[START[0]],
                                                    ctrl.windctl_x0]))
        c.close()
    return run


def seam_loop(p, T, engine):
    loop = Loop("envelope", {"envelope": rosco_control(p)}, p, DT)
    return lambda: simulate(loop, T, np.full(T.size, V), engine=engine)


def baseline_loop(p, T):
    control = envelope_control("baseline", p)
    return lambda: envelope_response(control, T, np.full(T.size, V),
                                     engine="control")


def build(lib, infile, probe):
    return lambda: ControllerLibrary(lib, infile, DT, probe=probe).close()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=300.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    p = load_turbine("nrel-5mw")
    lib = rosco_library_path()
    T = DT * np.arange(int(round(args.duration / DT)) + 1)
    n = T.size
    with tempfile.TemporaryDirectory() as d0, \
            tempfile.TemporaryDirectory() as d1:
        quiet = rosco_discon_in(d0, LoggingLevel=0)
        shipped = rosco_discon_in(d1)
        rows = [
            ("bare DISCON call (LoggingLevel 0)", bare_calls(lib, quiet, n)),
            ("ControllerLibrary.step (LoggingLevel 0)", steps(lib, quiet, n)),
            ("ControllerLibrary.step (LoggingLevel 1)",
             steps(lib, shipped, n)),
            ("plain loop: step + RK4 turbine", plain_loop(lib, quiet, p, n)),
            ("fast engine: envelope Loop with rosco",
             seam_loop(p, T, "fast")),
            ("python-control: turbine + discon block",
             block_loop(lib, quiet, p, T)),
            ("python-control: envelope Loop with rosco",
             seam_loop(p, T, "control")),
            ("python-control: windctl baseline envelope loop",
             baseline_loop(p, T)),
        ]
        out = [f"NREL 5MW, ROSCO {lib}, dt = {DT} s, {n} samples, "
               f"best of {args.repeat}"]
        for label, fn in rows:
            s = best(fn, args.repeat)
            out.append(f"  {label:<50s} {s / n * 1e6:9.1f} µs/step  "
                       f"({s:.3f} s)")
        for probe in (False, True):
            s = best(build(lib, quiet, probe), args.repeat)
            out.append(f"  {'build a controller, probe=' + str(probe):<50s} "
                       f"{s * 1e3:9.1f} ms")
    # after the runs: the library writes to the same standard output
    print("\n".join(out), flush=True)


if __name__ == "__main__":
    main()
