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
        csys._steady_solver = NonlinearSolver(w, q, ca.vertcat(ode, alg), scale)
    x0 = s.x_start if x_guess is None else x_guess
    z0 = s.z_start if z_guess is None else z_guess
    w, res, method = csys._steady_solver.solve(np.concatenate([x0, z0]),
                                               np.concatenate([p, u, [t]]))
    if not res < tol:
        raise InitializationError(
            f"no steady state found (max residual {res:.3g})",
            hint="give start values near the expected operating point")
    x, z = w[:csys.nx], w[csys.nx:]
    y = np.array(csys.out(x, z, p, u, t)).ravel()
    values = dict(zip(csys.output_paths, map(float, y)))
    return SteadyState(values, res, method)
