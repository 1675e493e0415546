"""The benchmark systems written by hand directly in CasADi: the floor benchtwin must approach.

Same equations, parameters and regularizations as the components of
:mod:`ladder` (smooth ``Q sqrt(Q^2 + Q_small^2)`` losses, the
effectiveness-NTU radiator), written the way a careful CasADi user would:
vector expressions, a semi-explicit DAE with the branch flows, header
flows, node pressures and the enthalpy flows of the return header as
algebraic unknowns, IDAS with the sparse linear solver of benchtwin's
integrators (:data:`benchtwin.solver.compile.LINEAR_SOLVER`), the same
tolerances and output grid. Flows are positive in the benchmark, so fluid
enthalpy is carried upwind exactly; the components' smooth upwinding
differs by about ``eps^2 / (4 m)`` of a flow, except in the far branches,
which the header losses starve (1e-13 kg/s at 999 components, 1e-22 at
2,999): there the regularized heat-exchanger capacity ``cp eps`` draws heat
that the exact advection here does not bring in, and a starved radiator
ends up to 2.4e-3 K below the air temperature after the 600 s run at 999
components (benchtwin's stays at it); the flowing part agrees to 1e-5 K.

The return header mixes in its enthalpy flows ``H_i = q_i T_ret_i``
(``H_i = r_i T_rad_i + H_(i+1)``), not in its temperatures: written as
``q_i T_ret_i = ...`` the far nodes' temperatures hang on those vanishing
flows, a singular row for each, and IDAS stopped on ``IDA_CONV_FAIL`` at
999 components.

The engine is the floor for a crank-angle-resolved model: one shaft speed
and one crank angle, each cylinder's angle an offset of it.
"""

import math

import casadi as ca
import numpy as np

from ladder import ENGINE, LADDER, T0, engine_diagram
from floor import LadderFloor, ladder_states

from benchtwin.library.engine.cylinder_diagram import piecewise_linear
from benchtwin.solver.compile import LINEAR_SOLVER  # the sparse solver benchtwin's IDAS uses

G_N = 9.81
EPS_Q = 1e-6  # m3/s, V_FLOW_SMALL of the library
EPS_M = 1e-6  # kg/s, M_FLOW_SMALL


def _loss(K, Q):
    return K * Q * ca.sqrt(Q * Q + EPS_Q ** 2)


class LadderDAE(LadderFloor):
    """The cooling ladder with ``n`` branches as one CasADi DAE; ``integrator(grid)`` cached.

    Parameters ``p = [heat (W), pump speed (rpm), air mass flow (kg/s)]``.
    """

    def __init__(self, n):
        P, md = LADDER, LADDER["medium"]
        rho, cp = md.rho0, md.cp
        self.n = n
        x, T_block, T_j, T_seg, T_rad, T_byp, T_rp = ladder_states(n)
        m, b, p_in = ca.SX.sym("m"), ca.SX.sym("b"), ca.SX.sym("p_in")
        s_rest, q_rest = ca.SX.sym("s", n - 1), ca.SX.sym("q", n - 1)  # header flows 1..n-1
        r = ca.SX.sym("r", n)                                          # branch flows
        Psup, Pret = ca.SX.sym("P", n), ca.SX.sym("R", n)              # node pressures
        H = ca.SX.sym("H", n)  # enthalpy flows out of the return nodes, q_i T_ret_i (kg K/s)
        z = ca.vertcat(m, s_rest, r, b, q_rest, Psup, Pret, p_in, H)
        heat, speed, m_air = ca.SX.sym("heat"), ca.SX.sym("speed"), ca.SX.sym("m_air")
        p = ca.vertcat(heat, speed, m_air)

        s = ca.vertcat(m, s_rest, b)   # s[i]: flow into supply node i (s[n] = bypass)
        q = ca.vertcat(m, q_rest, b)   # q[i]: flow out of return node i (q[n] = bypass)
        pu, jk, sg = P["pump"], P["jacket"], P["seg"]
        # hydraulics: pump head, jacket and series segments, then the manifold
        Q = m / rho
        ratio = speed / pu["n0"]
        head = pu["H0"] * ratio ** 2 - pu["kH"] * Q * ca.sqrt(Q * Q + EPS_Q ** 2)
        p_tank = P["p_tank"]
        p_ret_end = p_tank + _loss(P["ret_pipe"]["K"], Q)  # before the return pipe
        P_up = ca.vertcat(p_in, Psup[:-1])                 # upstream of each supply hose
        R_dn = ca.vertcat(p_ret_end, Pret[:-1])            # downstream of each return hose
        alg = [
            p_in - (p_tank + rho * G_N * head - _loss(jk["K"], Q) - n * _loss(sg["K"], Q)),
            P_up - Psup - _loss(P["sup"]["K"], s[:n] / rho),
            Psup - Pret - _loss(P["rad"]["K"], r / rho),
            Pret - R_dn - _loss(P["ret"]["K"], q[:n] / rho),
            Psup[-1] - Pret[-1] - _loss(P["bypass"]["K"], b / rho),
            s[:n] - r - s[1:],              # supply node balances
            (q[:n] - r - q[1:])[1:],        # return node balances (node 0: the tank's)
        ]
        # return header mixing, q_i T_ret_i = r_i T_rad_i + q_(i+1) T_ret_(i+1), in the
        # enthalpy flows H_i = q_i T_ret_i
        alg.append(H - r * T_rad - ca.vertcat(H[1:], b * T_byp))
        # energy balances (h = cp (T - T_ref); flows positive, so upwind is the inflow side)
        T_sup = T_seg[-1]
        C_c = cp * ca.sqrt(r * r + EPS_M ** 2)
        C_a = P["rad"].get("cp_air", 1007.0) * ca.sqrt(m_air * m_air + EPS_M ** 2)
        C_min, C_max = ca.fmin(C_c, C_a), ca.fmax(C_c, C_a)
        NTU, Cr = P["rad"]["UA"] / C_min, C_min / C_max
        eff = -ca.expm1(NTU ** 0.22 / Cr * ca.expm1(-Cr * NTU ** 0.78))
        Q_rad = eff * C_min * (T_sup - T0)
        Q_wall = jk["UA"] * (T_block - T_j)
        T_seg_in = ca.vertcat(T_j, T_seg[:-1])
        ode = ca.vertcat(
            (heat - Q_wall) / jk["C_block"],
            (m * cp * (T_rp - T_j) + Q_wall) / (rho * jk["V"] * cp),
            m * (T_seg_in - T_seg) / (rho * sg["V"]),
            (r * cp * (T_sup - T_rad) - Q_rad) / (rho * P["rad"]["V"] * cp),
            b * (T_sup - T_byp) / (rho * P["bypass"]["V"]),
            (H[0] - m * T_rp) / (rho * P["ret_pipe"]["V"]),
        )
        self._set_dae(x, z, p, ode, ca.vertcat(*alg))
        # start guess: the network solved by Newton (as scipy_rhs does), mixtures at T0;
        # IDAS's calc_ic then makes it consistent
        from ladder import LADDER_INPUTS
        from scipy_rhs import LadderRHS
        w = LadderRHS(n, LADDER_INPUTS).solve_network()
        self.z0 = np.concatenate([w, np.flip(np.cumsum(np.flip(w[n:2 * n]))) * T0 + w[2 * n] * T0])

    def flowing(self, ref):
        """Paths of ``ref`` that coolant reaches: every state but the radiators carrying
        less than 100 times the regularization flow at the start."""
        r = self.z0[self.n:2 * self.n]  # branch flows of the network solved at the start
        keep = [k for k in ref if not k.startswith("rad")]
        return keep + [f"rad{i}.T" for i in range(self.n) if r[i] > 100 * EPS_M]


# -- engine ------------------------------------------------------------------------------

class EngineODE:
    """``n_cyl`` diagram cylinders on one shaft: states ``w`` (rad/s) and ``theta`` (rad)."""

    def __init__(self, n_cyl):
        E = ENGINE
        from benchtwin.library.engine import cylinder_phases
        w, theta = ca.SX.sym("w"), ca.SX.sym("theta")
        g = ca.SX.sym("g")
        r, l, S = E["stroke"] / 2.0, E["conrod"], E["stroke"]
        A = math.pi / 4.0 * E["bore"] ** 2
        tables = engine_diagram().tables
        strokes = ("intake", "compression", "expansion", "exhaust")
        lam = r / l
        tau = 0
        for phase in cylinder_phases(n_cyl):
            th = theta + math.radians(360.0 - math.degrees(phase))
            sn, cs = ca.sin(th), ca.cos(th)
            root = ca.sqrt(1 - (lam * sn) ** 2)
            s_rel = (r * (1 - cs) + l * (1 - root)) / S
            dx = r * sn * (1 + lam * cs / root)          # piston travel per crank angle
            phi = ca.fmod(ca.fmod(th, 4 * math.pi) + 4 * math.pi, 4 * math.pi)
            k = ca.floor(phi / math.pi)
            pd = [piecewise_linear(s_rel, *tables[name]) for name in strokes]
            p_diag = ca.if_else(k < 1, pd[0], ca.if_else(k < 2, pd[1],
                                                         ca.if_else(k < 3, pd[2], pd[3])))
            tau = tau + (g * p_diag - 1.0e5) * A * dx
        J = E["J_crank"] + E["J_flywheel"]
        b = (E["b_friction"] + E["b_brake"]) * n_cyl
        self.ode = {"x": ca.vertcat(w, theta), "p": g,
                    "ode": ca.vertcat((tau - b * w) / J, w)}
        self.x0 = np.array([E["w_start"], 0.0])
        self._cache = {}

    def integrator(self, grid, rtol, atol, method="bdf"):
        """CVODES with BDF (Newton, sparse QR) or, ``method='adams'``, Adams-Moulton with
        fixed-point iteration, as benchtwin's ``simulate(method=...)``."""
        key = (tuple(grid), rtol, atol, method)
        if key not in self._cache:
            opts = {"reltol": rtol, "abstol": atol, "max_num_steps": 100000,
                    "linear_solver": LINEAR_SOLVER}
            if method == "adams":
                opts.update(linear_multistep_method="adams",
                            nonlinear_solver_iteration="functional")
            self._cache[key] = ca.integrator("engine", "cvodes", self.ode, grid[0],
                                             list(grid[1:]), opts)
        return self._cache[key]

    def simulate(self, grid, g, rtol, atol, method="bdf"):
        return np.array(self.integrator(grid, rtol, atol, method)(x0=self.x0, p=g)["xf"])
