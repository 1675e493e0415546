"""Steady state of a water network: EPANET's gradient trials, then Newton on the model.

The system handed over is the one benchtwin's pipeline built (flatten ->
structure -> compile): node balances and link laws in the node pressures
and link flows, with every link status a discrete parameter. Its steady
state is found in two stages:

1. EPANET's path. Which statuses the network settles on can depend on
   the path where two sets are both consistent (a PRV that, once closed,
   stays closed; a constant-power pump on its blocked or its free
   branch). So the status iterations take EPANET 2.2's trial steps
   (:class:`~benchtwin.library.hydraulic.gradient.GradientIteration`: the
   gradient method in node heads and link flows from the parts' own laws,
   with EPANET's lagged flows through active PRVs/PSVs, closed links as
   its 1e8 ft/cfs resistance, halved constant-power pump flows, emitters
   as links to fixed heads) from EPANET's first flows, on EPANET's
   schedule (``hydsolver.c:hydsolve``):

   * after every trial the PRVs and PSVs apply their ``next_status`` rule
     (with DAMPLIMIT > 0 only once the relative flow change is below it,
     and flows are then relaxed by 0.6); PBVs pick their law as EPANET's
     ``pbvcoeff`` does, which is no status change;
   * every ``check_freq`` trials up to ``max_check``, and whenever the
     relative flow change ``sum |dQ| / sum |Q|`` falls below the accuracy,
     the other links do too (check valves, pumps asked for more than
     their shutoff head, FCVs, links that would fill a full or drain an
     empty tank), and so do caller rules (EPANET's pressure controls);

2. Newton on the compiled system at those statuses (CasADi residual and
   sparse Jacobian, SuperLU) polishes the solution to machine precision
   from the last trial, and every rule is checked once more; a change
   sends the trials on.

A group of nodes cut off from every fixed head by closed links has no
defined head: for it alone, the closed links around it take EPANET's
closed-link law (a resistance of 1e8 ft/cfs, see ``interfaces.BRIDGE``)
in the Newton stage, which gives it EPANET's heads; such nodes are listed
in ``isolated``.

References
----------
E. Todini, S. Pilati (1988). A gradient algorithm for the analysis of pipe
networks. In Computer Applications in Water Supply, vol. 1, 1-20.
L. A. Rossman et al. (2020). EPANET 2.2 User Manual, EPA/600/R-20/133,
section 12.2.
"""

import time as _clock
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from scipy.sparse import csc_matrix
from scipy.sparse.linalg import splu

from ...errors import InitializationError
from .gradient import Q_SUM_MIN, GradientIteration
from .interfaces import ACTIVE, BRIDGE, CLOSED, OPEN, STATUS_NAMES, TEMPCLOSED, XHEAD, LinkState
from .nodes import Reservoir, Tank
from .pumps import Pump
from .valves import FCV, PBV, PRV, PSV


@dataclass
class NetworkLink:
    """A link of the network: its component and the node IDs at its ends."""

    id: str
    component: object
    node_a: str
    node_b: str


@dataclass
class NetworkSolution:
    """Heads (m) and flows (m3/s) by ID, link statuses, and how they were found."""

    heads: dict
    flows: dict
    statuses: dict
    iterations: int
    status_rounds: int
    residual: float
    isolated: list = field(default_factory=list)
    seconds: float = 0.0
    z: np.ndarray = None
    p: np.ndarray = None
    emitter_flows: dict = field(default_factory=dict)


class NetworkSolver:
    """Steady-state solver for a compiled network of hydraulic library parts.

    Parameters
    ----------
    csys : CompiledSystem, built from the network (no states)
    nodes : dict id -> node component (Junction, Reservoir, Tank)
    links : list of NetworkLink
    htol, qtol : m, m3/s, dead bands of the status rules (EPANET: 0.0005 ft,
        0.0001 cfs)
    emitters : list of (junction id, Emitter), emitters joined to junctions
    """

    def __init__(self, csys, nodes, links, htol=0.0005 * 0.3048, qtol=1e-4 * 0.3048 ** 3,
                 emitters=()):
        if csys.nx:
            raise InitializationError(
                f"the network has {csys.nx} states; its steady state needs fixed tank levels",
                hint="model tanks at their current level (library Tank)")
        self.csys, self.nodes, self.links = csys, nodes, links
        self.htol, self.qtol = htol, qtol
        info = csys.info
        p_index = {path: k for k, path in enumerate(info.p_paths)}
        out_index = {path: k for k, path in enumerate(csys.output_paths)}
        self.p0 = np.array(info.p_values, dtype=float)
        self.z0 = np.array(info.z_start, dtype=float)
        self.z_scale = np.maximum(np.abs(np.asarray(info.z_nominal, dtype=float)), 1e-9)
        self.head_out = np.array([out_index[f"{n.path}.H"] for n in nodes.values()])
        self.flow_out = np.array([out_index[f"{ln.component.path}.m_flow"] for ln in links])
        self.rho = np.array([ln.component.fluid.rho for ln in links])
        self.status_p = np.array([p_index.get(f"{ln.component.path}.status", -1) for ln in links])
        self.setting_p = np.array([p_index.get(f"{ln.component.path}.setting",
                                               p_index.get(f"{ln.component.path}.speed", -1))
                                   for ln in links])
        z_index = {path: k for k, path in enumerate(info.z_paths)}
        # flows that must stay positive (constant-power pumps), as z indices
        pos = [(z_index[f"{ln.component.path}.m_flow"], self.status_p[k])
               for k, ln in enumerate(links) if getattr(ln.component, "positive_flow", False)
               and f"{ln.component.path}.m_flow" in z_index]
        self.positive = np.array([i for i, _ in pos], dtype=int)
        self.positive_status = np.array([s for _, s in pos], dtype=int)
        self.node_ids = list(nodes)
        self.node_pos = {nid: k for k, nid in enumerate(self.node_ids)}
        self.z_node = np.array([nodes[n].parameters["z"].value for n in self.node_ids])
        self.emitters = list(emitters)
        self.emitter_out = np.array([out_index[f"{e.path}.m_flow"] for _, e in self.emitters],
                                    dtype=int)
        self.gradient = GradientIteration(nodes, links, self.emitters, p_index)
        self._z_map(z_index)
        self._functions()
        self._node_equations()

    def _z_map(self, z_index):
        """How the compiled unknowns follow from node heads and link/emitter flows."""
        pos = self.node_pos
        head_of, flow_of = {}, {}  # pressure path -> node; flow path -> (flow index, sign)
        for nid, comp in self.nodes.items():
            head_of[f"{comp.path}.port.p"] = pos[nid]
            head_of[f"{comp.path}.H"] = pos[nid]
        for k, ln in enumerate(self.links):
            c = ln.component.path
            head_of[f"{c}.port_a.p"], head_of[f"{c}.port_b.p"] = pos[ln.node_a], pos[ln.node_b]
            flow_of[f"{c}.m_flow"] = flow_of[f"{c}.port_a.m_flow"] = (k, 1.0)
            flow_of[f"{c}.port_b.m_flow"] = (k, -1.0)
        for e, (jid, em) in enumerate(self.emitters):
            head_of[f"{em.path}.port.p"] = pos[jid]
            flow_of[f"{em.path}.m_flow"] = flow_of[f"{em.path}.port.m_flow"] = \
                (len(self.links) + e, 1.0)
        comps = [ln.component for ln in self.links] + [em for _, em in self.emitters]
        fluid = {nid: comp.fluid for nid, comp in self.nodes.items()}
        self._zp = [(i, node, path.endswith(".H"), fluid[self.node_ids[node]])
                    for path, i in z_index.items() if (node := head_of.get(path)) is not None]
        self._zq = [(i, k, sign * comps[k].fluid.rho) for path, i in z_index.items()
                    if (kq := flow_of.get(path)) is not None for k, sign in [kq]]
        # first flows: the parts' start values; closed links EPANET's 1e-6 cfs
        self.q_start = np.array([c.variables["m_flow"].start / c.fluid.rho for c in comps])

    def z_from(self, heads, Q, z=None):
        """Compiled unknowns at node heads ``heads`` (m) and flows ``Q`` (m3/s)."""
        z = self.z0.copy() if z is None else z.copy()
        for i, node, is_head, f in self._zp:
            z[i] = heads[node] if is_head else \
                f.p_ambient + f.rho_g * (heads[node] - self.z_node[node])
        for i, k, scale in self._zq:
            z[i] = scale * Q[k]
        return z

    def _node_equations(self):
        """Which nodes fix a head, for finding the ones closed links cut off."""
        self.fixed = np.array([isinstance(n, (Tank, Reservoir)) for n in self.nodes.values()])
        self._groups_key, self._groups, self._bridges = None, [], np.zeros(0, dtype=int)
        # open links as weak as a closed one: constant-power pumps on their blocked branch
        self.weak = np.zeros(len(self.links), dtype=bool)

    def blocked_pumps(self, flows, p):
        """Constant-power pumps whose flow is on the blocked branch (gain = 1e8 ft/cfs * Q).

        Such a pump carries (next to) no flow and joins its ends as weakly as
        EPANET's closed link: EPANET's trials give it the step ``2 Q + dH / R``
        of a positive 1e8 ft/cfs resistance, not its law's negative one. Nodes
        that only it and closed links join to the network take EPANET's heads
        when all of them take the closed-link law (see :meth:`effective`).
        """
        weak = np.zeros(len(self.links), dtype=bool)
        for k, ln in enumerate(self.links):
            comp = ln.component
            if getattr(comp, "positive_flow", False) and p[self.status_p[k]] > CLOSED:
                speed = p[self.setting_p[k]] if self.setting_p[k] >= 0 else 1.0
                weak[k] = flows[k] <= comp.blocked_flow(speed)
        return weak

    def isolated_groups(self, p):
        """Groups of nodes that no open link joins to a fixed head, at statuses ``p``."""
        key = p[self.status_p[self.status_p >= 0]].tobytes() + self.weak.tobytes()
        if key == self._groups_key:
            return self._groups
        parent = list(range(len(self.node_ids)))

        def find(i):
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        fixed = self.fixed.copy()
        for k, ln in enumerate(self.links):
            a, b = self.node_pos[ln.node_a], self.node_pos[ln.node_b]
            st = int(round(p[self.status_p[k]])) if self.status_p[k] >= 0 else OPEN
            if st <= CLOSED or self.weak[k]:
                continue
            if st == ACTIVE and isinstance(ln.component, (PRV, PSV, FCV)):
                # an active PRV fixes the head below it, a PSV the head above; an FCV only a flow
                if isinstance(ln.component, PRV):
                    fixed[b] = True
                elif isinstance(ln.component, PSV):
                    fixed[a] = True
                continue
            parent[find(a)] = find(b)
        groups = {}
        for i in range(len(parent)):
            groups.setdefault(find(i), []).append(i)
        self._groups = [g for g in groups.values() if not fixed[g].any()]
        cut = {k for g in self._groups for k in g}
        # closed links and blocked pumps around them take EPANET's closed-link law
        self._bridges = np.array([k for k, ln in enumerate(self.links) if self.status_p[k] >= 0
                                  and (p[self.status_p[k]] <= CLOSED or self.weak[k])
                                  and (self.node_pos[ln.node_a] in cut
                                       or self.node_pos[ln.node_b] in cut)], dtype=int)
        self._groups_key = key
        return self._groups

    def effective(self, p):
        """Statuses the equations see: closed links around cut-off nodes become BRIDGE.

        Closed links leave such nodes without a head; EPANET's tiny closed-link
        conductance gives them one, and the same law on just those links gives
        the same heads (see ``interfaces.BRIDGE``).
        """
        self.isolated_groups(p)
        if not self._bridges.size:
            return p
        q = p.copy()
        q[self.status_p[self._bridges]] = BRIDGE
        return q

    def _functions(self):
        c = self.csys
        t = 0.0
        x = ca.DM.zeros(0, 1)
        u = ca.DM(np.asarray(c.info.u_start, dtype=float).reshape(-1, 1))
        zs, ps = ca.SX.sym("z", c.nz), ca.SX.sym("p", c.np)
        _, alg = c.dae(x, zs, ps, u, t)
        self.F = ca.Function("F", [zs, ps], [alg])
        self.FJ = ca.Function("FJ", [zs, ps], [alg, ca.jacobian(alg, zs)])
        self.out = ca.Function("out", [zs, ps], [c.out(x, zs, ps, u, t)])

    # -- Newton -------------------------------------------------------------------
    def newton_step(self, z, p):
        """One Newton step ``z - J^-1 F`` (a flow that must stay positive is halved instead)."""
        F, J = self.FJ(z, ca.DM(self.effective(p)))
        F = np.array(F).ravel()
        J = csc_matrix(J.sparse())
        try:
            # sparse LU with a fill-reducing column order (SuperLU): the KKT
            # matrix of heads and flows has a zero block, so it needs pivoting
            dz = splu(J).solve(F)
        except RuntimeError:  # exactly singular
            dz = np.full_like(F, np.nan)
        if not np.all(np.isfinite(dz)):
            raise InitializationError(
                "the network's Jacobian is singular at the current link statuses",
                hint="a part of the network may be cut off from every reservoir and tank "
                     "while it has a demand")
        self._open = p[self.positive_status] > CLOSED if self.positive.size else None
        return self._keep_positive(z, z - dz), F

    def newton(self, z, p, max_iter=50, tol=1e-10):
        """Newton at fixed statuses until the step vanishes; ``(z, residual, iterations)``."""
        for it in range(1, max_iter + 1):  # noqa: B007 (returned below: iterations used)
            z_new, F = self.newton_step(z, p)
            step = np.max(np.abs(z_new - z) / self.z_scale) if z.size else 0.0
            z = z_new
            if step < 1e-13 or (F.size and np.max(np.abs(F)) < tol and step < 1e-9):
                break
        return z, self._norm(z, ca.DM(self.effective(p))), it

    def _keep_positive(self, z, z_new):
        """A flow that must stay positive is halved instead of crossing zero (EPANET)."""
        k = self.positive
        if k.size:
            neg = (z_new[k] < 0.0) & self._open
            z_new[k[neg]] = 0.5 * z[k[neg]]
        return z_new

    def _norm(self, z, pd):
        F = np.array(self.F(z, pd)).ravel()
        return float(np.max(np.abs(F))) if F.size else 0.0

    # -- status iterations ----------------------------------------------------------
    def solve(self, p=None, q=None, extra_rules=None, accuracy=1e-5, check_freq=2,
              max_check=10, max_iter=400, damp_limit=0.0):
        """Steady state with settled statuses, on EPANET's path and schedule.

        Parameters
        ----------
        p : parameter vector (default: as built); statuses are its discretes
        q : m3/s, first flows of the links then the emitters (default: the
            parts' start values, 1e-6 cfs in closed links)
        extra_rules : callable(solver, heads, flows, p) -> bool, applies
            caller rules (EPANET pressure controls) to ``p`` in place and says
            whether anything changed
        accuracy : -, relative flow change ``sum |dQ| / sum |Q|`` of converged trials
        check_freq, max_check : the other links' rules every ``check_freq``
            trials up to trial ``max_check`` (EPANET's CHECKFREQ, MAXCHECK)
        damp_limit : -, EPANET's DAMPLIMIT: 0, or the flow change below which
            valve rules apply and flow steps are relaxed by 0.6
        """
        wall = _clock.perf_counter()
        p = self.p0.copy() if p is None else np.array(p, dtype=float)
        Q = self.first_flows(p) if q is None else np.array(q, dtype=float)
        next_check, rounds, it, relax = check_freq, 0, 0, 1.0
        res = np.inf
        while it < max_iter:
            it += 1
            heads, Q, dq = self.gradient.step(Q, p, relax)
            qsum = np.sum(np.abs(Q))
            relerr = np.sum(np.abs(dq)) / qsum if qsum > Q_SUM_MIN else np.sum(np.abs(dq))
            flows = Q[:len(self.links)]
            relax, changed = 1.0, False
            if damp_limit <= 0.0 or relerr <= damp_limit:
                relax = 0.6 if damp_limit > 0.0 else 1.0
                changed = self.update_statuses(heads, flows, p, valves=True)
            if relerr <= accuracy:
                changed |= self.update_statuses(heads, flows, p, valves=False)
                if extra_rules is not None and extra_rules(self, heads, flows, p):
                    changed = True
                rounds += 1
                if not changed:
                    self.weak[:] = False
                    z, res, n = self.newton(self.z_from(heads, Q), p)
                    heads, flows, emitted = self.evaluate(z, p)
                    weak = self.blocked_pumps(flows, p)
                    if weak.any():  # nodes behind them may be cut off: bridge and polish again
                        self.weak = weak
                        z, res, n = self.newton(z, p)
                        heads, flows, emitted = self.evaluate(z, p)
                    if not (self.update_statuses(heads, flows, p, valves=True, final=True)
                            | self.update_statuses(heads, flows, p, valves=False)
                            | bool(extra_rules and extra_rules(self, heads, flows, p))):
                        break
                    Q = np.concatenate([flows, emitted])
                next_check = it + check_freq
            elif it <= max_check and it == next_check:
                self.update_statuses(heads, flows, p, valves=False)
                next_check += check_freq
        else:
            raise InitializationError(
                f"the network did not settle in {max_iter} iterations",
                hint="links may cycle between statuses (check valves or control valves "
                     "opening and closing in turn)")
        if not res < 1e-6:
            raise InitializationError(f"the network equations keep a residual of {res:.3g}",
                                      hint="check the network for infeasible demands")
        isolated = self.fill_isolated(heads, flows, p)
        return NetworkSolution(
            {nid: float(h) for nid, h in zip(self.node_ids, heads)},
            {ln.id: float(q) for ln, q in zip(self.links, flows)},
            {ln.id: STATUS_NAMES.get(int(p[k]), "open") if k >= 0 else "open"
             for ln, k in zip(self.links, self.status_p)},
            it, rounds, res, isolated, _clock.perf_counter() - wall, z, p,
            {jid: float(q) for (jid, _), q in zip(self.emitters, emitted)})

    def first_flows(self, p):
        """The parts' start flows, with EPANET's 1e-6 cfs in closed links."""
        Q = self.q_start.copy()
        s = self.status_p
        closed = np.zeros(Q.size, dtype=bool)
        closed[:s.size] = (s >= 0) & (p[np.maximum(s, 0)] <= CLOSED)
        Q[closed] = 1e-6 * 0.3048 ** 3
        return Q

    def evaluate(self, z, p):
        """Node heads (m), link flows and emitter outflows (m3/s) at ``z``."""
        y = np.array(self.out(z, ca.DM(self.effective(p)))).ravel()
        flows = y[self.flow_out] / self.rho
        flows[self._bridges] = 0.0  # closed: the bridge's flow (< 1e-8 m3/s) is no flow
        emitted = np.array([y[i] / em.fluid.rho
                            for i, (_, em) in zip(self.emitter_out, self.emitters)])
        return y[self.head_out], flows, emitted

    def link_state(self, k, heads, flows, p):
        ln = self.links[k]
        a, b = self.node_pos[ln.node_a], self.node_pos[ln.node_b]
        s = self.status_p[k]
        return LinkState(heads[a], heads[b], flows[k], int(round(p[s])) if s >= 0 else OPEN,
                         p[self.setting_p[k]] if self.setting_p[k] >= 0 else 0.0,
                         self.z_node[a], self.z_node[b], self.htol, self.qtol)

    def update_statuses(self, heads, flows, p, valves, final=False):
        """Apply the rules of control valves (``valves``) or of the other links.

        The other links' rules include the tank limits. True if any status
        changed; a PBV's choice between its setting and fully open is EPANET's
        choice of law, not a status change, except in the ``final`` check.
        """
        changed = False
        for k, ln in enumerate(self.links):
            s = self.status_p[k]
            if s < 0 or isinstance(ln.component, (PRV, PSV, PBV)) != valves:
                continue
            old = int(round(p[s]))
            state = self.link_state(k, heads, flows, p)
            if old in (XHEAD, TEMPCLOSED):
                state.status = OPEN  # temporary closures are re-examined
            new = ln.component.next_status(state) if hasattr(ln.component, "next_status") \
                else state.status
            state.status = new
            if not valves:
                new = self.tank_limit(ln, state, new)
            if new != old:
                p[s] = new
                changed |= final or not isinstance(ln.component, PBV)
        return changed

    def tank_limit(self, ln, s, status):
        """EPANET's tank rule: no flow into a full tank, none out of an empty one."""
        if status <= CLOSED:
            return status
        pump = isinstance(ln.component, Pump)
        for tank_end in (ln.node_a, ln.node_b):
            tank = self.nodes[tank_end]
            if not isinstance(tank, Tank):
                continue
            at_a = tank_end == ln.node_a
            H, H_other = (s.H_a, s.H_b) if at_a else (s.H_b, s.H_a)
            q_out = s.Q if at_a else -s.Q  # flow leaving the tank through this link
            z = tank.parameters["z"].value
            dh = H - H_other
            if H >= z + tank.max_level - s.htol and not tank.can_overflow:
                filling = (not at_a) if pump else (dh < -s.htol or q_out < -s.qtol)
                if filling:
                    return TEMPCLOSED
            if H <= z + tank.min_level + s.htol:
                draining = at_a if pump else (dh > s.htol and q_out >= -s.qtol)
                if draining:
                    return TEMPCLOSED
        return status

    # -- nodes with no defined head --------------------------------------------------
    def fill_isolated(self, heads, flows, p):
        """IDs of nodes cut off by closed links; heads left undefined get their neighbours' mean."""
        cut = sorted(self.node_ids[k] for g in self.isolated_groups(p) for k in g)
        bad = [k for k, h in enumerate(heads) if not np.isfinite(h)]
        if bad:
            # Laplace problem: each undefined head is the mean of its neighbours'
            pos = {k: i for i, k in enumerate(bad)}
            A, rhs = np.zeros((len(bad), len(bad))), np.zeros(len(bad))
            for ln in self.links:
                a, b = self.node_pos[ln.node_a], self.node_pos[ln.node_b]
                for x, y in ((a, b), (b, a)):
                    if x in pos:
                        A[pos[x], pos[x]] += 1.0
                        if y in pos:
                            A[pos[x], pos[y]] -= 1.0
                        else:
                            rhs[pos[x]] += heads[y]
            try:
                heads[bad] = np.linalg.solve(A, rhs)
            except np.linalg.LinAlgError:
                pass
            cut = sorted(set(cut) | {self.node_ids[k] for k in bad})
        flows[~np.isfinite(flows)] = 0.0
        return cut
