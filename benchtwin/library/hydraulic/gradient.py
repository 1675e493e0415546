"""One trial of EPANET's gradient method, in the heads and flows of the parts' own laws.

The global gradient algorithm (Todini and Pilati 1988) linearizes each
link's law ``H_a - H_b = h(Q)`` at the current flow, solves the node
balances for the heads and then updates every flow from its own law:

    P = 1 / h'(Q),  Y = h(Q) / h'(Q),  Q_new = Q - r (Y - P (H_a - H_b))

(``r`` is the relaxation factor, 1 unless DAMPLIMIT asks for 0.6). For a
link whose law is written ``dH - h(Q)`` this is Newton's method, but it
is Newton's method in *these* unknowns only: a solver that works on the
compiled system, where the structure pass may have eliminated heads or
flows through nonlinear laws, takes other steps and can settle on
other statuses where two sets are consistent. So the steps are taken
here, from each link's law (CasADi gives ``h`` and ``h'``), exactly as
EPANET 2.2 takes them (``hydcoeffs.c``, ``hydsolver.c:newlinkflows``):

* a closed link is EPANET's 1e8 ft/cfs resistance, ``Q_new = dH / R``;
* an active PRV fixes the head below it and takes, as its flow, what the
  node below lacks at the *previous* flows (``-Xflow``); the node above
  sees that flow as a demand only if it is positive (``prvcoeff``). A PSV
  mirrors it. This lag is what closes a PRV whose first flows run back;
* an active FCV passes its setting plus ``dH / R``;
* a constant-power pump whose flow would turn negative has it halved;
* an emitter is a link to a fixed head at its junction's elevation.

All in SI (m, m3/s); EPANET's 1e8 ft/cfs is ``interfaces.R_BRIDGE``.
"""

import casadi as ca
import numpy as np
from scipy.sparse import csc_matrix
from scipy.sparse.linalg import splu

from ...errors import InitializationError
from .interfaces import ACTIVE, CLOSED, R_BRIDGE
from .nodes import Reservoir, Tank
from .valves import FCV, PRV, PSV

#: m3/s, EPANET's flow sum below which the relative flow change is absolute (1e-5 cfs)
Q_SUM_MIN = 1e-5 * 0.3048 ** 3

STANDARD, PRV_KIND, PSV_KIND, FCV_KIND = 0, 1, 2, 3


def link_law(component):
    """The one equation of a link (or emitter) that is not a port balance: its law."""
    eqs = list(component.equations())
    ports = 2 if "port_a" in component.ports else 1  # a link, or an emitter
    laws = eqs[ports:]
    if len(laws) != 1:
        raise InitializationError(
            f"{component.label}: a network link needs exactly one law besides its port "
            f"balances, found {len(laws)}", hint="derive the link from PartialLink")
    law = laws[0]
    return getattr(law, "residual", law)


class GradientIteration:
    """EPANET's trial step on a network of library parts.

    Parameters
    ----------
    nodes : dict id -> node component (Junction, Reservoir, Tank)
    links : list of NetworkLink (real links)
    emitters : list of (junction id, Emitter component)
    p_index : dict parameter path -> index in the parameter vector the solver keeps
    """

    def __init__(self, nodes, links, emitters, p_index):
        self.node_ids = list(nodes)
        pos = {n: k for k, n in enumerate(self.node_ids)}
        self.nn = len(self.node_ids)
        self.fixed_node = np.array([isinstance(c, (Reservoir, Tank)) for c in nodes.values()])
        self.links, self.emitters = links, emitters
        nl, ne = len(links), len(emitters)
        self.nl = nl
        # emitters are links to a virtual fixed node (head = junction elevation) each
        self.ia = np.array([pos[ln.node_a] for ln in links] + [pos[j] for j, _ in emitters],
                           dtype=int)
        self.ib = np.array([pos[ln.node_b] for ln in links] + list(range(self.nn, self.nn + ne)),
                           dtype=int)
        self.kind = np.array([PRV_KIND if isinstance(ln.component, PRV) else
                              PSV_KIND if isinstance(ln.component, PSV) else
                              FCV_KIND if isinstance(ln.component, FCV) else STANDARD
                              for ln in links] + [STANDARD] * ne, dtype=int)
        self.positive = np.array([getattr(ln.component, "positive_flow", False) for ln in links]
                                 + [False] * ne)
        comps = [ln.component for ln in links] + [e for _, e in emitters]
        self.comps = comps
        self.status_p = np.array([p_index.get(f"{c.path}.status", -1) for c in comps])
        self.setting_p = np.array([p_index.get(f"{c.path}.setting", -1) for c in comps])
        self.rho = np.array([c.fluid.rho for c in comps])
        self.rho_g = np.array([c.fluid.rho_g for c in comps])
        self.p_amb = np.array([c.fluid.p_ambient for c in comps])
        self._node_param_paths(nodes, p_index)
        self._build_laws(comps, p_index)

    def _node_param_paths(self, nodes, p_index):
        def idx(c, name):
            return p_index.get(f"{c.path}.{name}", -1), c.parameters[name].value \
                if name in c.parameters else 0.0

        self.z_src = [idx(c, "z") for c in nodes.values()]
        self.head_src = [(idx(c, "head"), None) if isinstance(c, Reservoir) else
                         (idx(c, "z"), idx(c, "level")) if isinstance(c, Tank) else None
                         for c in nodes.values()]
        self.demand_src = [idx(c, "demand") if "demand" in c.parameters else (-1, 0.0)
                           for c in nodes.values()]

    def _build_laws(self, comps, p_index):
        pa, pb, m, laws, params = [], [], [], [], {}
        for c in comps:
            law = link_law(c)
            laws.append(law)
            if "port_a" in c.ports:
                pa.append(c.port_a.p)
                pb.append(c.port_b.p)
            else:  # an emitter: one port, the ambient pressure beyond it
                pa.append(c.port.p)
                pb.append(ca.SX.sym(f"{c.path}.ambient"))
            m.append(c.m_flow)
            for decl in list(c.parameters.values()) + list(c.discretes.values()):
                params.setdefault(decl.path, decl)
        self.par_paths = list(params)
        self.par_index = np.array([p_index.get(k, -1) for k in self.par_paths], dtype=int)
        self.par_default = np.array([getattr(d, "value", getattr(d, "start", 0.0))
                                     for d in params.values()], dtype=float)
        PA, PB, M = ca.vertcat(*pa), ca.vertcat(*pb), ca.vertcat(*m)
        PAR = ca.vertcat(*[d.sym for d in params.values()])
        R = ca.vertcat(*laws)
        ones = ca.DM.ones(len(comps), 1)
        # each law involves its own link's symbols only: J v with v = 1 is J's diagonal
        outs = [R, ca.jtimes(R, PA, ones), ca.jtimes(R, PB, ones), ca.jtimes(R, M, ones)]
        try:
            self.law_f = ca.Function("laws", [PA, PB, M, PAR], outs)
        except RuntimeError as exc:
            raise InitializationError(
                f"a link law uses symbols other than its own ports, flow and parameters: {exc}",
                hint="links of a network solved by NetworkSolver must be self-contained") from None

    # -- values from the parameter vector --------------------------------------------------
    def _value(self, p, src):
        k, default = src
        return p[k] if k >= 0 else default

    def node_values(self, p):
        """Elevations, fixed heads (NaN at junctions) and demands of the nodes, at ``p``."""
        z = np.array([self._value(p, s) for s in self.z_src])
        head = np.full(self.nn, np.nan)
        for k, src in enumerate(self.head_src):
            if src is None:
                continue
            head[k] = self._value(p, src[0]) + (self._value(p, src[1]) if src[1] else 0.0)
        demand = np.array([self._value(p, s) for s in self.demand_src])
        return z, head, demand

    def params(self, p):
        v = self.par_default.copy()
        have = self.par_index >= 0
        v[have] = p[self.par_index[have]]
        return v

    def statuses(self, p):
        s = np.full(len(self.comps), 1.0)
        have = self.status_p >= 0
        s[have] = np.round(p[self.status_p[have]])
        return s

    def controlled(self):
        """PRV, PSV and FCV that hold a setting (status not fixed OPEN/CLOSED by the user)."""
        return np.array([k != STANDARD and not self.comps[i].fixed_status
                         for i, k in enumerate(self.kind)], dtype=bool)

    # -- the trial -------------------------------------------------------------------------
    def step(self, Q, p, relax=1.0):
        """One trial from flows ``Q`` (m3/s: links, then emitters) at the statuses in ``p``.

        Returns ``(H, Q_new, dq)``: node heads (m, in ``nodes`` order), the new
        flows and their changes.
        """
        z, head, demand = self.node_values(p)
        ne = len(self.emitters)
        H_fix = np.concatenate([head, z[self.ia[self.nl:]]]) if ne else head
        fixed = np.concatenate([self.fixed_node, np.ones(ne, bool)]) if ne else \
            self.fixed_node.copy()
        status = self.statuses(p)
        setting = np.where(self.setting_p >= 0, p[np.maximum(self.setting_p, 0)], 0.0)
        ctrl = self.controlled()
        active = ctrl & (status == ACTIVE)
        closed = status <= CLOSED

        # the laws linearized at Q, both ports at zero gauge pressure (heads enter
        # linearly, so h(Q) in node heads is (z_a - z_b) - law / (d law / d H_a))
        pa = self.p_amb
        R, dpa, dpb, dm = (np.array(v).ravel() for v in self.law_f(
            pa, pa, self.rho * Q, self.params(p)))
        a = dpa * self.rho_g
        b = dpb * self.rho_g
        b[self.nl:] = -a[self.nl:]  # an emitter's far end is the fixed ambient
        c = dm * self.rho
        std = ~closed & ~active
        bad = std & ((np.abs(a) < 1e-12) | (np.abs(a + b) > 1e-9 * np.abs(a)))
        if np.any(bad):
            k = int(np.flatnonzero(bad)[0])
            raise InitializationError(
                f"{self.comps[k].label}: its law is not of the form H_a - H_b = h(Q) at its "
                "current status", hint="a network link's law must be a head loss in its flow")
        a_safe = np.where(std, a, 1.0)
        z_ext = np.concatenate([z, z[self.ia[self.nl:]]]) if ne else z
        h = (z_ext[self.ia] - z_ext[self.ib]) - R / a_safe
        # EPANET takes the gradient's size: where a constant-power pump's head rises
        # with flow (its blocked branch, gain = 1e8 ft/cfs * Q) the step is not Newton's
        # but 2 Q + dH / R (hydcoeffs.c:pumpcoeff); a PBV holding its loss gets 1e8 ft/cfs
        hgrad = np.maximum(np.abs(c / a_safe), 1.0 / R_BRIDGE)
        P = 1.0 / hgrad
        Y = h / hgrad
        # closed: EPANET's resistance
        P[closed] = 1.0 / R_BRIDGE
        Y[closed] = Q[closed]
        fcv = active & (self.kind == FCV_KIND)
        P[fcv] = 1.0 / R_BRIDGE
        Y[fcv] = Q[fcv] - setting[fcv]
        lagged = active & ((self.kind == PRV_KIND) | (self.kind == PSV_KIND))
        P[lagged] = 0.0

        # node flow excess at the previous flows (EPANET's Xflow): links other than
        # controlled valves, demands and emitters
        nt = self.nn + ne
        xflow = np.zeros(nt)
        base = ~ctrl
        np.add.at(xflow, self.ib[base], Q[base])
        np.add.at(xflow, self.ia[base], -Q[base])
        xflow[: self.nn] -= demand
        F = np.zeros(nt)
        F[: self.nn] -= demand
        cond = P > 0.0
        np.add.at(F, self.ia[cond], Y[cond] - Q[cond])
        np.add.at(F, self.ib[cond], Q[cond] - Y[cond])
        fixed_head = H_fix.copy()
        for k in np.flatnonzero(ctrl):  # valves in file order, as EPANET takes them
            i, j = self.ia[k], self.ib[k]
            if not active[k]:
                continue
            if self.kind[k] == FCV_KIND:
                xflow[i] -= setting[k]
                xflow[j] += setting[k]
            elif self.kind[k] == PRV_KIND:
                Y[k] = Q[k] + xflow[j]
                fixed[j], fixed_head[j] = True, z[j] + setting[k]
                if xflow[j] < 0.0:
                    F[i] += xflow[j]
            else:
                Y[k] = Q[k] - xflow[i]
                fixed[i], fixed_head[i] = True, z[i] + setting[k]
                if xflow[i] > 0.0:
                    F[j] += xflow[i]

        H = self._solve_heads(P, F, fixed, fixed_head)
        dq = relax * (Y - P * (H[self.ia] - H[self.ib]))
        over = self.positive & (dq > Q)
        dq[over] = 0.5 * Q[over]  # a constant-power pump's flow stays positive
        return H[: self.nn], Q - dq, dq

    def _solve_heads(self, P, F, fixed, fixed_head):
        """The node balances for the free heads; fixed ones as given."""
        free = np.flatnonzero(~fixed)
        row = np.full(len(fixed), -1)
        row[free] = np.arange(free.size)
        H = fixed_head.copy()
        cond = P > 0.0
        ia, ib, Pk = self.ia[cond], self.ib[cond], P[cond]
        ra, rb = row[ia], row[ib]
        rhs = F[free].copy()
        # fixed neighbours move to the right-hand side
        fa, fb = (ra >= 0) & (rb < 0), (rb >= 0) & (ra < 0)
        np.add.at(rhs, ra[fa], Pk[fa] * H[ib[fa]])
        np.add.at(rhs, rb[fb], Pk[fb] * H[ia[fb]])
        both = (ra >= 0) & (rb >= 0)
        rows = np.concatenate([ra[ra >= 0], rb[rb >= 0], ra[both], rb[both]])
        cols = np.concatenate([ra[ra >= 0], rb[rb >= 0], rb[both], ra[both]])
        vals = np.concatenate([Pk[ra >= 0], Pk[rb >= 0], -Pk[both], -Pk[both]])
        A = csc_matrix((vals, (rows, cols)), shape=(free.size, free.size))
        try:
            x = splu(A).solve(rhs)
        except RuntimeError:
            x = np.full(free.size, np.nan)
        if not np.all(np.isfinite(x)):
            raise InitializationError(
                "the network's head equations are singular at the current link statuses",
                hint="a part of the network may be cut off from every reservoir and tank")
        H[free] = x
        return H
