"""Steady state: ``der(x) = 0`` and ``0 = alg`` solved together for ``x`` and ``z``."""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..components.variables import time
from ..errors import InitializationError
from .nonlinear import NonlinearSolver


@dataclass
class SteadyState:
    """Values of every variable at steady state (``values[path]``)."""

    values: dict
    residual: float
    method: str
    #: the states' and algebraic unknowns' values (the system's x and z order)
    x: np.ndarray = None
    z: np.ndarray = None

    def __getitem__(self, path):
        return self.values[path]


def steady_state(csys, p, u, t=0.0, x_guess=None, z_guess=None, tol=1e-8):
    """Solve the steady state of ``csys`` for parameters ``p`` and constant inputs ``u``."""
    s = csys.info
    if getattr(csys, "_steady_solver", None) is None:
        w = ca.vertcat(csys.x, csys.z)
        q = ca.vertcat(csys.p, csys.u, time)
        ode, alg = csys.dae(csys.x, csys.z, csys.p, csys.u, time)
        scale = np.concatenate([s.x_nominal, s.z_nominal])
        g = ca.vertcat(ode, alg)
        unmatched = _unmatched_rows(g, w)
        if unmatched:
            raise InitializationError(
                "no steady state: " + ", ".join(_row_name(csys, k) for k in unmatched[:4])
                + (" ..." if len(unmatched) > 4 else "") + " cannot be brought to zero by "
                "any state or algebraic unknown (the steady-state equations are "
                "structurally singular)",
                hint="a state that only its inputs drive (a body heated at a constant rate) "
                     "has no steady state; balance it, or simulate instead")
        csys._steady_solver = NonlinearSolver(w, q, g, scale)
    x0 = s.x_start if x_guess is None else x_guess
    z0 = s.z_start if z_guess is None else z_guess
    w, res, method = csys._steady_solver.solve(np.concatenate([x0, z0]),
                                               np.concatenate([p, u, [t]]))
    if not res < tol:
        x, z = w[:csys.nx], w[csys.nx:]
        ode, alg = (np.array(v).ravel() for v in csys.dae(x, z, p, u, t))
        rows = np.concatenate([np.abs(ode), np.abs(alg)])
        k = int(np.nanargmax(rows)) if rows.size and not np.isnan(rows).all() else 0
        worst = f"der({s.x_paths[k]}) = {ode[k]:.3g}" if k < csys.nx else _row_name(csys, k)
        note = s.open_ports_note(worst)
        if len(worst) > 300:  # a mixing equation prints every stream it mixes
            worst = worst[:300] + " ..."
        raise InitializationError(
            f"no steady state found (max residual {res:.3g}; worst: {worst}){note}",
            hint="start the solver near the operating point: steady_state(..., guess=res) "
                 "with res a simulation towards it, or guess={path: value}; or check that "
                 "a steady state exists (a state driven by a constant source has none)")
    x, z = w[:csys.nx], w[csys.nx:]
    y = np.array(csys.out(x, z, p, u, t)).ravel()
    values = dict(zip(csys.output_paths, map(float, y)))
    return SteadyState(values, res, method, np.asarray(x, float), np.asarray(z, float))


def _unmatched_rows(g, w):
    """Rows of ``g`` that a maximum matching of its sparsity in ``w`` leaves without an
    unknown: the equations no solution for ``w`` can satisfy in general."""
    from .incidence import incidence
    from .matching import maximum_matching
    matched = maximum_matching(incidence(ca.vertsplit(g), ca.vertsplit(w)), w.numel())
    return [i for i in range(g.numel()) if i not in matched]


def _row_name(csys, k):
    """Row ``k`` of ``[ode; alg]`` as a message names it."""
    s = csys.info
    if k < csys.nx:
        return f"der({s.x_paths[k]})"
    origins = getattr(s, "alg_origins", None) or []
    j = k - csys.nx
    return origins[j].describe() if j < len(origins) else f"algebraic equation {j}"
