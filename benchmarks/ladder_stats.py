"""Where the ladder's simulate time goes: IDAS counters and DAE sizes, benchtwin beside the
hand-written models, at one size.

    python benchmarks/ladder_stats.py [components] [--one-way]     (default 999, two-way parts)

Columns ``us/res``, ``us/jac``: wall time of one residual and one Jacobian call, from
IDAS's own timers; ``res %``: the residual calls' share of a run's wall time; medians of
five runs after one to warm up.
Rows: benchtwin; the hand-written one-way model (:mod:`handwritten`, nodes and
pressures); with ``--one-way`` also the same equations in loop form
(:mod:`handwritten_loop`, header flows only), with two-way parts the hand-written two-way
model (:mod:`handwritten_two_way`), the same equations as benchtwin's.
"""

import os
import sys
import time

import casadi as ca
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import handwritten  # noqa: E402
import handwritten_loop  # noqa: E402
import handwritten_two_way  # noqa: E402
import ladder  # noqa: E402

from benchtwin.solver import CompiledSystem, Simulator, flatten, structure  # noqa: E402

KEYS = ("nsteps", "nfevals", "nlinsetups", "nniters", "nncfails", "netfails")


def sizes(f, n_x, n_z):
    """Operations of the residual and its Jacobian in [x, z], Jacobian nonzeros, longest row."""
    args = f.sx_in()
    out = f.call(args)
    res = ca.vertcat(out[0], out[1])
    jac = ca.jacobian(res, ca.vertcat(args[1], args[2]))
    rows = np.bincount(np.array(jac.sparsity().get_triplet()[0]), minlength=n_x + n_z)
    return (ca.Function("r", args, [res]).n_instructions(),
            ca.Function("j", args, [jac]).n_instructions(), jac.nnz(), int(rows.max()))


def main(components=999, one_way=False):
    n = ladder.branches_for(components)
    grid = np.linspace(0.0, 600.0, 61)
    rows = []
    floors = [("hand-written", handwritten.LadderDAE)]
    if one_way:
        floors.append(("hand-written loop", handwritten_loop.LadderLoopDAE))
    else:
        floors.append(("hand-written 2-way", handwritten_two_way.LadderTwoWayDAE))
    for name, model in floors:
        hw = model(n)
        integrator = hw.integrator(grid, 1e-6, 1e-6)
        timed = _timings(lambda hw=hw: hw.simulate(grid, ladder.LADDER_INPUTS, 1e-6, 1e-6),
                         integrator.stats)
        hw_f = ca.Function("hw", [ca.SX.sym("t"), hw.dae["x"], hw.dae["z"], hw.dae["p"]],
                           [hw.dae["ode"], hw.dae["alg"]])
        rows.append((name, hw_f, hw.nx, hw.nz, integrator.stats(), timed))
    c = CompiledSystem(structure(flatten(ladder.cooling_ladder(n, allow_flow_reversal=not one_way),
                                          definitions=True)))
    sim = Simulator(c)
    timed = _timings(lambda: sim.simulate(600.0, t=grid, inputs=ladder.LADDER_INPUTS,
                                          rtol=1e-6, atol=1e-6),
                     lambda: c.last_integrator_stats)  # of the last span integrated
    print(f"ladder, {ladder.ladder_components(n)} components, 600 s, rtol = atol = 1e-6")
    print(f"{'':>18} {'x':>6} {'z':>6} {'res ops':>8} {'jac ops':>8} {'jac nnz':>8} "
          f"{'max row':>7} " + " ".join(f"{k:>10}" for k in KEYS) + f" {'iter/step':>9}"
          f" {'us/res':>7} {'us/jac':>7} {'res %':>6}")
    bt = ("benchtwin", c.span_dae, c.nx, c.nz, c.last_integrator_stats, timed)
    for name, f, nx, nz, st, (us_res, us_jac, share) in [bt] + rows:
        r, j, nnz, row = sizes(f, nx, nz)
        print(f"{name:>18} {nx:>6} {nz:>6} {r:>8} {j:>8} {nnz:>8} {row:>7} "
              + " ".join(f"{st.get(k):>10}" for k in KEYS)
              + f" {st['nniters'] / st['nsteps']:>9.2f}"
              + f" {us_res:>7.1f} {us_jac:>7.1f} {share:>6.0f}")


def _timings(run, stats, repeats=5):
    """Medians over ``repeats`` runs (after one to warm up) of IDAS's own timers: wall time
    of one residual call and one Jacobian call (us), and the residual calls' share of the
    run's wall time (%). ``stats()`` gives the integrator statistics of the last run."""
    run()
    per_res, per_jac, share = [], [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run()
        wall = time.perf_counter() - t0
        st = stats()
        # per call from the timers' own counts (a reused integrator memory can carry an
        # earlier run's in them); the share from this run's residual calls
        per_res.append(1e6 * st["t_wall_daeF"] / st["n_call_daeF"])
        per_jac.append(1e6 * st["t_wall_jacF"] / st["n_call_jacF"])
        share.append(per_res[-1] * st["nfevals"] / (1e4 * wall))
    return float(np.median(per_res)), float(np.median(per_jac)), float(np.median(share))


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 999, "--one-way" in sys.argv)
