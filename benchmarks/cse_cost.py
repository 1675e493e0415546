"""What CasADi's merge of common subexpressions costs per node, against building a Function
of the same graph. One command::

    python benchmarks/cse_cost.py [999] [--repeats 3]

For the two-way cooling ladder of that many components: benchtwin's final DAE without
the merge (``structure(..., merge_common=False)``), its node count before and after
``ca.cse``, the merge's time and a plain ``ca.Function`` of the same graph (medians of
``--repeats``); then a synthetic graph of 120,000 nodes with no duplicates at all, to
show the merge costs its few microseconds a node whether or not it finds anything.
"""

import argparse
import os
import statistics
import sys
import time

import casadi as ca

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ladder  # noqa: E402
from benchtwin.solver import flatten, structure  # noqa: E402


def timed(f, repeats):
    out, times = None, []
    for _ in range(repeats):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return out, statistics.median(times)


def row(name, expr, repeats):
    xs = ca.vertcat(*ca.symvar(expr))
    fn, t_fn = timed(lambda: ca.Function("f", [xs], [expr]), repeats)
    merged, t_cse = timed(lambda: ca.cse(expr), repeats)
    n0, n1 = fn.n_instructions(), ca.Function("g", [xs], [merged]).n_instructions()
    print(f"{name:34s} {n0:8d} -> {n1:8d} nodes   cse {t_cse:6.3f} s "
          f"({1e6 * t_cse / n0:4.1f} us/node)   Function {t_fn:6.3f} s "
          f"({1e6 * t_fn / n0:4.2f} us/node)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("components", nargs="?", type=int, default=999)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    system = ladder.cooling_ladder(ladder.branches_for(args.components))
    sdae = structure(flatten(system, definitions=True), merge_common=False)
    row(f"ladder, {args.components} components", ca.vertcat(*sdae.ode, *sdae.alg),
        args.repeats)
    n = 20000
    x = ca.SX.sym("x", n)
    synthetic = ca.vertcat(*[ca.sin(x[i]) * x[(i + 1) % n] + x[(i + 7) % n] / 3.0
                             for i in range(n)])
    row("synthetic, no duplicates", synthetic, args.repeats)


if __name__ == "__main__":
    main()
