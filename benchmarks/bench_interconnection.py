"""Time the loops on python-control: windctl's Interconnection against
control.InterconnectedSystem, side by side.

    python benchmarks/bench_interconnection.py [--repeat 3] [--duration 120]

For the paper's low- and high-wind loops (iP) and the NREL 5MW's envelope
loop (baseline), each run through ``control.input_output_response`` as
windctl builds it (an Interconnection: one static-loop solve a sample, block
by block) and as python-control's own class (two, each of passes over every
block), alternately, in this process.  Prints
the best CPU time of `--repeat` runs of each (s), their ratio, and whether
the two gave the same samples (they must, to the bit).
"""

import argparse
import copy
import time

import numpy as np
import control as ct

from windctl.sim.loops import Loop
from windctl.model.steady import operating_point
from windctl.model.turbine import load_turbine
from windctl.studies.envelope import envelope_control
from windctl.studies.scenarios import paper_ip_params
from windctl.wind import paper_high_wind, paper_low_wind


def _loops():
    paper = load_turbine("paper-600kw")
    op = operating_point(7.0, paper, envelope=False)
    w0, tg0 = paper.omega_rated, paper.power_rated / paper.omega_rated
    yield "low-wind iP", Loop(
        "low", paper_ip_params("low-wind"), paper,
        start=dict(v=7.0, omega=op.omega, omega_ref=op.omega, Tg_cmd=op.Tg,
                   Tg=op.Tg, beta=0.0)), paper_low_wind
    yield "high-wind iP", Loop(
        "high", paper_ip_params("high-wind"), paper,
        start=dict(v=14.0, omega=w0, omega_ref=w0, Tg_cmd=tg0, Tg=tg0,
                   beta=8.0, Pe_meas=paper.generator_efficiency * tg0 * w0,
                   Pe_ref=paper.power_rated)), paper_high_wind
    yield "NREL 5MW envelope baseline", Loop(
        "envelope", {"envelope": envelope_control("baseline", "nrel-5mw")},
        "nrel-5mw"), lambda t: 9.0 + 2.0 * np.sin(0.05 * t)


def _plain(sys):
    plain = copy.copy(sys)
    plain.__class__ = ct.InterconnectedSystem
    return plain


def _run(sys, T, U, x0):
    t0 = time.process_time()
    resp = ct.input_output_response(sys, T, U, x0)
    return time.process_time() - t0, resp


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--duration", type=float, default=120.0)
    args = parser.parse_args()
    print(f"python-control {ct.__version__}, {args.duration:g} s per run, "
          f"best CPU time of {args.repeat}")
    print(f"{'loop':28s} {'Interconnection':>15s} {'python-control':>15s} "
          f"{'ratio':>6s}  same samples")
    for name, loop, wind in _loops():
        T = loop.dt * np.arange(int(round(args.duration / loop.dt)) + 1)
        v = wind(T)
        ours = loop.system_at(v[0])
        x0 = loop.initial_state(ours)
        U = np.vstack([v, np.zeros_like(v)]) if loop.inputs == ["v", "beta"] \
            else v
        best = {"ours": np.inf, "theirs": np.inf}
        out = {}
        for _ in range(args.repeat):
            for key, sys in (("ours", ours), ("theirs", _plain(ours))):
                seconds, out[key] = _run(sys, T, U, x0)
                best[key] = min(best[key], seconds)
        same = np.array_equal(out["ours"].outputs, out["theirs"].outputs)
        print(f"{name:28s} {best['ours']:15.2f} {best['theirs']:15.2f} "
              f"{best['ours'] / best['theirs']:6.2f}  {same}")


if __name__ == "__main__":
    main()
