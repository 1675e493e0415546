"""What the hand-written two-way floor's own build is made of, and what it is without
the merge of common subexpressions: the least a build of this DAE costs. One command::

    python benchmarks/floor_build.py [999,9999] [--repeats 3]

For each size (components, as ``ladder.cooling_ladder``), in this process: the floor's
expressions with its start solver (``handwritten_two_way.LadderTwoWayDAE``), the
``ca.cse`` among them, and the IDAS integrator over the benchmark's grid; then the same
with ``ca.cse`` left out, and both simulated in alternating order (medians of
``--repeats``), so the merge's price in the build stands beside what it buys in the run.
The floor merges only to save 2-4 % of its run; benchtwin's own DAE, built part by part
and joined by aliases, runs 36 % slower unmerged (`ab.py` with
``benchtwin.solver.structure.USE_CSE``).
"""

import argparse
import os
import statistics
import sys
import time

import casadi as ca
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import handwritten_two_way  # noqa: E402
from ladder import LADDER_INPUTS, branches_for  # noqa: E402

T_END, N_OUT = 600.0, 61
RTOL = ATOL = 1e-6


def build(n, merge):
    """``(floor, seconds of expressions and start solver, of which ca.cse, integrator)``."""
    spent = [0.0]
    real = ca.cse

    def timed_cse(x):
        t = time.perf_counter()
        out = real(x) if merge else x
        spent[0] += time.perf_counter() - t
        return out

    handwritten_two_way.ca.cse = timed_cse
    try:
        t = time.perf_counter()
        floor = handwritten_two_way.LadderTwoWayDAE(n)
        t_dae = time.perf_counter() - t
    finally:
        handwritten_two_way.ca.cse = real
    grid = np.linspace(0.0, T_END, N_OUT)
    t = time.perf_counter()
    floor.integrator(grid, RTOL, ATOL)
    return floor, t_dae, spent[0], time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("components", nargs="?", default="999,9999")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    grid = np.linspace(0.0, T_END, N_OUT)
    print("two-way hand-written floor: build (s) with and without ca.cse, and the run (s)")
    print(f"{'comp':>6} {'merge':>6} {'exprs':>7} {'cse':>7} {'integr':>7} {'BUILD':>7} "
          f"{'sim':>8} {'ops':>8}")
    for comp in (int(c) for c in args.components.split(",")):
        n = branches_for(comp)
        made = {merge: build(n, merge) for merge in (True, False)}
        runs = {True: [], False: []}
        for _ in range(args.repeats):
            for merge, (floor, *_rest) in made.items():
                t = time.perf_counter()
                floor.simulate(grid, LADDER_INPUTS, RTOL, ATOL)
                runs[merge].append(time.perf_counter() - t)
        for merge, (floor, t_dae, t_cse, t_int) in made.items():
            d = floor.dae
            ops = ca.Function("f", [d["x"], d["z"], d["p"]],
                              [ca.vertcat(d["ode"], d["alg"])]).n_instructions()
            print(f"{4 * n + 7:>6} {'yes' if merge else 'no':>6} {t_dae - t_cse:>7.3f} "
                  f"{t_cse:>7.3f} {t_int:>7.3f} {t_dae + t_int:>7.3f} "
                  f"{statistics.median(runs[merge]):>8.4f} {ops:>8}", flush=True)


if __name__ == "__main__":
    main()
