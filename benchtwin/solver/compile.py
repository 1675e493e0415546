"""CasADi functions of a :class:`StructuredDAE`, and integrators built once.

Parameters and inputs are symbols, so one compiled system serves every
parameter set. Integrators run on normalized time ``tau`` in [0, 1] over a
span ``[t0, t0 + dt]``, with ``t0``, ``dt`` and the input values at both
ends of the span as integrator parameters: a span of any length reuses the
integrator built for its (normalized) output grid.
"""

import casadi as ca
import numpy as np

from ..components.variables import time


class CompiledSystem:
    """The DAE as CasADi ``Function`` objects.

    Attributes
    ----------
    dae : Function (x, z, p, u, t) -> (ode, alg)
    out : Function (x, z, p, u, t) -> y, every variable of ``outputs``
    events : Function (x, z, p, u, t) -> conditions
    """

    def __init__(self, sdae):
        self.sdae = sdae
        s = sdae
        self.nx, self.nz, self.np, self.nu = len(s.x), len(s.z), len(s.p), len(s.u)
        self.x = _vec(s.x)
        self.z = _vec(s.z)
        self.p = _vec(s.p)
        self.u = _vec(s.u)
        t = time
        ins = [self.x, self.z, self.p, self.u, t]
        names = ["x", "z", "p", "u", "t"]
        self.dae = ca.Function("dae", ins, [_vec(s.ode), _vec(s.alg)], names, ["ode", "alg"])
        self.output_paths = list(s.outputs)
        self.out = ca.Function("out", ins, [_vec(list(s.outputs.values()))], names, ["y"])
        self.events = ca.Function("events", ins, [_vec([e.condition for e in s.events])],
                                  names, ["g"])
        self.event_updates = []
        phash = {sym.element_hash(): k for k, sym in enumerate(s.p)}
        xhash = {sym.element_hash(): k for k, sym in enumerate(s.x)}
        for ev in s.events:
            pk = [phash[ca.SX(k).element_hash()] for k in ev.update]
            xk = [xhash[ca.SX(k).element_hash()] for k in ev.reinit]
            f = ca.Function("update", ins, [_vec(list(ev.update.values())),
                                           _vec(list(ev.reinit.values()))], names, ["p_new", "x_new"])
            self.event_updates.append((pk, xk, f))
        self._integrators = {}
        # normalized-time DAE for the span integrators
        tau = ca.SX.sym("tau")
        t0, dt = ca.SX.sym("t0"), ca.SX.sym("dt")
        u0, u1 = ca.SX.sym("u0", self.nu), ca.SX.sym("u1", self.nu)
        u_tau = u0 + tau * (u1 - u0)
        ode, alg = self.dae(self.x, self.z, self.p, u_tau, t0 + tau * dt)
        self._span_dae = {"x": self.x, "z": self.z, "t": tau,
                          "p": ca.vertcat(self.p, u0, u1, t0, dt),
                          "ode": dt * ode, "alg": alg}
        if self.nz == 0:
            del self._span_dae["z"], self._span_dae["alg"]

    @property
    def solver(self):
        """'idas' for a DAE, 'cvodes' for an ODE."""
        return "idas" if self.nz else "cvodes"

    def integrator(self, grid, rtol=1e-8, atol=1e-10, solver=None, max_step=None):
        """Integrator over normalized ``grid`` (tau from 0 to 1), cached."""
        solver = solver or self.solver
        key = (solver, tuple(np.round(grid, 12)), rtol, atol, max_step)
        f = self._integrators.get(key)
        if f is None:
            opts = {"reltol": rtol, "abstol": atol, "max_num_steps": 100000}
            if max_step:
                opts["max_step_size"] = max_step
            if solver == "idas":
                opts["calc_ic"] = True
            f = ca.integrator("span", solver, self._span_dae, 0.0, list(grid[1:]), opts)
            self._integrators[key] = f
        return f


def _vec(items):
    return ca.vertcat(*items) if len(items) else ca.SX(0, 1)
