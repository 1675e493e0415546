"""Consistent initial values: states fixed at their starts, algebraics solved."""

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..components.variables import time
from ..errors import InitializationError
from .nonlinear import NonlinearSolver
from .sparse_newton import ACCEPT_RESIDUAL, ACCEPT_SCALED_RESIDUAL, SparseNewton


@dataclass
class InitReport:
    """What was fixed and what was solved at the initial time."""

    t0: float
    fixed: dict = field(default_factory=dict)   # state path -> value
    solved: dict = field(default_factory=dict)  # algebraic path -> value
    inputs: dict = field(default_factory=dict)
    residual: float = 0.0
    method: str = "none"

    def __str__(self):
        lines = [f"initialization at t = {self.t0} s ({self.method}, max residual {self.residual:.2e})",
                 f"  fixed ({len(self.fixed)} states from start values):"]
        lines += [f"    {k} = {v:.6g}" for k, v in self.fixed.items()]
        lines.append(f"  solved ({len(self.solved)} algebraic unknowns):")
        lines += [f"    {k} = {v:.6g}" for k, v in self.solved.items()]
        return "\n".join(lines)


def algebraic_solver(csys):
    """Solver of ``alg(x, z, p, u, t) = 0`` for ``z``, cached on ``csys``."""
    if getattr(csys, "_alg_solver", None) is None:
        s = csys.info
        q = ca.vertcat(csys.x, csys.p, csys.u, time)
        _, alg = csys.dae(csys.x, csys.z, csys.p, csys.u, time)
        csys._alg_solver = NonlinearSolver(csys.z, q, alg, s.z_nominal)
    return csys._alg_solver


def _sparse_newton(csys):
    """:class:`SparseNewton` on the integrators' prebuilt functions, cached on ``csys``
    (None for a system integrated from compiled C code, which carries its own)."""
    if "_sparse_newton" not in csys.__dict__:
        fns = csys._prebuilt() if hasattr(csys, "_prebuilt") else {}
        csys._sparse_newton = SparseNewton(fns["daeF"], fns["jacF"], csys.info.z_nominal) \
            if "jacF" in fns else None
    return csys._sparse_newton


def consistent_initial(csys, x0, z_guess, p, u0, t0, tol=1e-8):
    """Solve the algebraic unknowns at ``t0``; return ``(z0, InitReport)``.

    The last solution is remembered on ``csys``: the same states, guess,
    parameters, inputs and time give it back without a new Newton solve
    (a repeated simulation paid a fifth of its time here; 999-component
    ladder, 21 ms of 110). Anything different is solved afresh, so the
    result never depends on what was simulated before.
    """
    key = _memo_key(x0, z_guess, p, u0, t0, tol)
    memo = getattr(csys, "_init_memo", None)
    if memo is not None and memo[0] == key:
        return memo[1].copy(), memo[2]
    z0, report = _solve_initial(csys, x0, z_guess, p, u0, t0, tol)
    csys._init_memo = (key, z0.copy(), report)
    return z0, report


def _memo_key(*values):
    return tuple(np.asarray(v, dtype=float).tobytes() for v in values)


def _solve_initial(csys, x0, z_guess, p, u0, t0, tol):
    s = csys.info
    report = InitReport(t0, dict(zip(s.x_paths, map(float, x0))),
                        inputs=dict(zip(s.u_paths, map(float, u0))))
    if csys.nz == 0:
        return np.zeros(0), report
    z_guess = np.array(csys.z_init(x0, z_guess, p, u0, t0)).ravel()
    fast = _sparse_newton(csys)
    solved = fast.solve(z_guess, np.asarray(x0, dtype=float),
                        csys.span_parameters(p, u0, u0, t0, 1.0)) if fast else None
    if solved is not None and (solved[1] < ACCEPT_RESIDUAL
                               or solved[2] < ACCEPT_SCALED_RESIDUAL):
        z0, res, method = solved[0], solved[1], "newton"
    else:  # the rootfinder with its line-search variants and least squares
        q = np.concatenate([x0, p, u0, [t0]])
        z0, res, method = algebraic_solver(csys).solve(z_guess, q)
        if solved is not None and not res <= solved[1]:
            # Newton got closer (its rounding floor, 2e-9 Pa on the loop equations of a
            # 10,000-component network, is above ACCEPT_RESIDUAL): keep its point
            z0, res, method = solved[0], solved[1], "newton"
    report.solved = dict(zip(s.z_paths, map(float, z0)))
    report.residual, report.method = res, method
    if not res < tol:
        worst = int(np.argmax(np.abs(np.array(csys.dae(x0, z0, p, u0, t0)[1]).ravel())))
        origin = s.alg_origins[worst].describe() if s.alg_origins else "?"
        note = s.open_ports_note(origin)
        raise InitializationError(
            f"no consistent initial point: the algebraic equations keep a residual of "
            f"{res:.3g} (worst: {origin}){note}",
            hint=("connect the open port, or build the part without it" if note else
                  "give better start values (start=...) to the algebraic variables of that "
                  "component, or check its parameters"), report=report)
    return z0, report
