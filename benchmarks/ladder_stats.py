"""Where the ladder's simulate time goes: IDAS counters and DAE sizes, benchtwin beside the
hand-written models, at one size.

    python benchmarks/ladder_stats.py [components] [--one-way]     (default 999, two-way parts)

Rows: benchtwin; the hand-written one-way model (:mod:`handwritten`, nodes and
pressures); with ``--one-way`` also the same equations in loop form
(:mod:`handwritten_loop`, header flows only), with two-way parts the hand-written two-way
model (:mod:`handwritten_two_way`), the same equations as benchtwin's.
"""

import os
import sys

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
        hw.simulate(grid, ladder.LADDER_INPUTS, 1e-6, 1e-6)
        hw_f = ca.Function("hw", [ca.SX.sym("t"), hw.dae["x"], hw.dae["z"], hw.dae["p"]],
                           [hw.dae["ode"], hw.dae["alg"]])
        rows.append((name, hw_f, hw.nx, hw.nz, hw.integrator(grid, 1e-6, 1e-6).stats()))
    c = CompiledSystem(structure(flatten(ladder.cooling_ladder(n, allow_flow_reversal=not one_way))))
    Simulator(c).simulate(600.0, t=grid, inputs=ladder.LADDER_INPUTS, rtol=1e-6, atol=1e-6)
    bt_stats = c.last_integrator_stats  # of the last span integrated
    print(f"ladder, {ladder.ladder_components(n)} components, 600 s, rtol = atol = 1e-6")
    print(f"{'':>18} {'x':>6} {'z':>6} {'res ops':>8} {'jac ops':>8} {'jac nnz':>8} "
          f"{'max row':>7} " + " ".join(f"{k:>10}" for k in KEYS) + f" {'iter/step':>9}")
    for name, f, nx, nz, st in [("benchtwin", c.span_dae, c.nx, c.nz, bt_stats)] + rows:
        r, j, nnz, row = sizes(f, nx, nz)
        print(f"{name:>18} {nx:>6} {nz:>6} {r:>8} {j:>8} {nnz:>8} {row:>7} "
              + " ".join(f"{st.get(k):>10}" for k in KEYS)
              + f" {st['nniters'] / st['nsteps']:>9.2f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 999, "--one-way" in sys.argv)
