"""The benchmark systems with scipy ``solve_ivp`` (BDF) and a Python right-hand side.

What a user would otherwise write: numpy-vectorized right-hand sides, the
same equations and regularizations as :mod:`handwritten`. scipy has no DAE
solver, so the ladder's right-hand side solves the hydraulic network
itself, by Newton with a sparse Jacobian warm-started from the previous
call (one residual evaluation per call once converged); BDF gets the
sparsity of the temperature Jacobian, as a careful user would give it.
"""

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.sparse import csc_matrix, lil_matrix
from scipy.sparse.linalg import spsolve

from ladder import ENGINE, LADDER, T0, engine_diagram, final_states

G_N = 9.81
EPS_Q = 1e-6
EPS_M = 1e-6


def _loss(K, Q):
    return K * Q * np.sqrt(Q * Q + EPS_Q ** 2)


def _dloss(K, Q):
    s = np.sqrt(Q * Q + EPS_Q ** 2)
    return K * (s + Q * Q / s)


class LadderRHS:
    """The cooling ladder: states ``[T_block, T_j, T_seg(n), T_rad(n), T_byp, T_rp]``."""

    def __init__(self, n, inputs):
        self.n = n
        self.heat, self.speed, self.m_air = (inputs["heat"], inputs["pump_speed"],
                                             inputs["air_mass_flow"])
        md = LADDER["medium"]
        self.rho, self.cp = md.rho0, md.cp
        m0 = 2e-3 * self.rho
        # network unknowns w = [m, s_1..s_(n-1), r (n), b, q_1..q_(n-1), P (n), R (n), p_in]
        self.w = np.concatenate([[m0], np.linspace(m0, m0 / n, n)[1:], np.full(n, m0 / n),
                                 [m0 / n], np.linspace(m0, m0 / n, n)[1:], np.full(n, 2e5),
                                 np.full(n, 1.6e5), [2.5e5]])
        self.nx = 2 * n + 4
        self.sparsity = self._sparsity()

    # -- the hydraulic network: residual and Jacobian ------------------------------------
    def _split(self, w):
        n = self.n
        m, s_rest, r, b = w[0], w[1:n], w[n:2 * n], w[2 * n]
        q_rest, P, R, p_in = w[2 * n + 1:3 * n], w[3 * n:4 * n], w[4 * n:5 * n], w[5 * n]
        s = np.concatenate([[m], s_rest, [b]])
        q = np.concatenate([[m], q_rest, [b]])
        return m, s, r, b, q, P, R, p_in

    def residual(self, w):
        L, rho, n = LADDER, self.rho, self.n
        m, s, r, b, q, P, R, p_in = self._split(w)
        Q = m / rho
        pu = L["pump"]
        head = pu["H0"] * (self.speed / pu["n0"]) ** 2 - pu["kH"] * Q * np.sqrt(Q * Q + EPS_Q ** 2)
        p_tank = L["p_tank"]
        p_ret_end = p_tank + _loss(L["ret_pipe"]["K"], Q)
        P_up = np.concatenate([[p_in], P[:-1]])
        R_dn = np.concatenate([[p_ret_end], R[:-1]])
        return np.concatenate([
            [p_in - (p_tank + rho * G_N * head - _loss(L["jacket"]["K"], Q)
                     - n * _loss(L["seg"]["K"], Q))],
            P_up - P - _loss(L["sup"]["K"], s[:n] / rho),
            P - R - _loss(L["rad"]["K"], r / rho),
            R - R_dn - _loss(L["ret"]["K"], q[:n] / rho),
            [P[-1] - R[-1] - _loss(L["bypass"]["K"], b / rho)],
            s[:n] - r - s[1:],
            (q[:n] - r - q[1:])[1:],
        ])

    def jacobian(self, w, h=1e-7):
        """Sparse Jacobian of :meth:`residual` by finite differences, the columns grouped
        by a greedy colouring of the known sparsity (a handful of residuals, not 5n)."""
        if not hasattr(self, "_groups"):
            self._groups = self._colour(self._network_sparsity())
        f0 = self.residual(w)
        rows, cols, vals = [], [], []
        sp = self._net_sp
        for group in self._groups:
            dw = np.zeros_like(w)
            step = h * np.maximum(np.abs(w[group]), 1e-3)
            dw[group] = step
            df = (self.residual(w + dw) - f0)
            for k, j in enumerate(group):
                rr = sp[:, j].indices
                rows.extend(rr)
                cols.extend([j] * len(rr))
                vals.extend(df[rr] / step[k])
        return csc_matrix((vals, (rows, cols)), shape=(len(w), len(w)))

    def _network_sparsity(self):
        # structural incidence by probing each unknown with a random perturbation
        n_w = len(self.w)
        rng = np.random.default_rng(0)
        f0 = self.residual(self.w)
        sp = lil_matrix((n_w, n_w), dtype=bool)
        for j in range(n_w):
            dw = np.zeros(n_w)
            dw[j] = 1e-3 * max(abs(self.w[j]), 1.0) * (1 + rng.random())
            nz = np.nonzero(self.residual(self.w + dw) != f0)[0]
            sp[nz, j] = True
        self._net_sp = csc_matrix(sp)
        return self._net_sp

    @staticmethod
    def _colour(sp):
        n = sp.shape[1]
        rows_of = [set(sp[:, j].indices) for j in range(n)]
        groups, used = [], []
        for j in range(n):
            for g, u in zip(groups, used):
                if not (rows_of[j] & u):
                    g.append(j)
                    u |= rows_of[j]
                    break
            else:
                groups.append([j])
                used.append(set(rows_of[j]))
        return [np.array(g) for g in groups]

    def solve_network(self):
        w = self.w
        for _ in range(50):
            f = self.residual(w)
            if np.max(np.abs(f)) < 1e-9 * 1e5:
                break
            w = w - spsolve(self.jacobian(w), f)
        self.w = w
        return w

    # -- temperatures ---------------------------------------------------------------------
    def rhs(self, t, x):
        L, rho, cp, n = LADDER, self.rho, self.cp, self.n
        m, s, r, b, q, P, R, p_in = self._split(self.solve_network())
        T_block, T_j = x[0], x[1]
        T_seg, T_rad = x[2:2 + n], x[2 + n:2 + 2 * n]
        T_byp, T_rp = x[2 + 2 * n], x[3 + 2 * n]
        # return header mixing, q_i T_ret_i = r_i T_rad_i + q_(i+1) T_ret_(i+1), summed
        # from the bypass end: the enthalpy flow into the return pipe (no division by
        # the vanishing flows of the far, starved nodes)
        H_ret = r @ T_rad + b * T_byp
        T_sup = T_seg[-1]
        C_c = cp * np.sqrt(r * r + EPS_M ** 2)
        C_a = 1007.0 * math.sqrt(self.m_air ** 2 + EPS_M ** 2)
        C_min, C_max = np.minimum(C_c, C_a), np.maximum(C_c, C_a)
        NTU, Cr = L["rad"]["UA"] / C_min, C_min / C_max
        eff = -np.expm1(NTU ** 0.22 / Cr * np.expm1(-Cr * NTU ** 0.78))
        Q_rad = eff * C_min * (T_sup - T0)
        jk = L["jacket"]
        Q_wall = jk["UA"] * (T_block - T_j)
        T_seg_in = np.concatenate([[T_j], T_seg[:-1]])
        return np.concatenate([
            [(self.heat - Q_wall) / jk["C_block"],
             (m * cp * (T_rp - T_j) + Q_wall) / (rho * jk["V"] * cp)],
            m * (T_seg_in - T_seg) / (rho * L["seg"]["V"]),
            (r * cp * (T_sup - T_rad) - Q_rad) / (rho * L["rad"]["V"] * cp),
            [b * (T_sup - T_byp) / (rho * L["bypass"]["V"]),
             (H_ret - m * T_rp) / (rho * L["ret_pipe"]["V"])],
        ])

    def _sparsity(self):
        n, nx = self.n, self.nx
        sp = lil_matrix((nx, nx), dtype=bool)
        sp[0, 0] = sp[0, 1] = sp[1, 0] = sp[1, 1] = sp[1, nx - 1] = True
        for i in range(n):
            sp[2 + i, 2 + i] = True
            sp[2 + i, 1 if i == 0 else 1 + i] = True
            sp[2 + n + i, 2 + n + i] = sp[2 + n + i, 1 + n] = True
        sp[2 + 2 * n, 2 + 2 * n] = sp[2 + 2 * n, 1 + n] = True
        sp[nx - 1, 2 + n:] = True  # the return pipe sees every radiator through the mixing
        return csc_matrix(sp)

    def simulate(self, grid, rtol, atol):
        sol = solve_ivp(self.rhs, (grid[0], grid[-1]), np.full(self.nx, T0), method="BDF",
                        t_eval=grid, rtol=rtol, atol=atol, jac_sparsity=self.sparsity)
        if not sol.success:
            raise RuntimeError(sol.message)
        return sol.y

    def final(self, y):
        return final_states(y[:, -1], self.n)


class EngineRHS:
    """``n_cyl`` diagram cylinders on one shaft, numpy right-hand side; states ``w, theta``."""

    def __init__(self, n_cyl, g):
        from benchtwin.library.engine import cylinder_phases
        E = ENGINE
        self.g = g
        self.offsets = np.radians([360.0 - math.degrees(ph) for ph in cylinder_phases(n_cyl)])
        self.r, self.l, self.S = E["stroke"] / 2.0, E["conrod"], E["stroke"]
        self.A = math.pi / 4.0 * E["bore"] ** 2
        self.tables = [engine_diagram().tables[k]
                       for k in ("intake", "compression", "expansion", "exhaust")]
        self.J = E["J_crank"] + E["J_flywheel"]
        self.b = (E["b_friction"] + E["b_brake"]) * n_cyl
        self.x0 = np.array([E["w_start"], 0.0])

    def rhs(self, t, x):
        w, theta = x
        th = theta + self.offsets
        lam = self.r / self.l
        sn, cs = np.sin(th), np.cos(th)
        root = np.sqrt(1 - (lam * sn) ** 2)
        s_rel = (self.r * (1 - cs) + self.l * (1 - root)) / self.S
        dx = self.r * sn * (1 + lam * cs / root)
        k = np.minimum(np.floor(np.mod(th, 4 * math.pi) / math.pi).astype(int), 3)
        p = np.array([np.interp(si, *self.tables[ki]) for si, ki in zip(s_rel, k)])
        tau = np.sum((self.g * p - 1.0e5) * self.A * dx)
        return [(tau - self.b * w) / self.J, w]

    def simulate(self, grid, rtol, atol, method="BDF"):
        """solve_ivp with ``method`` (BDF, what the issue prescribes; RK45 suits this
        non-stiff ODE better)."""
        sol = solve_ivp(self.rhs, (grid[0], grid[-1]), self.x0, method=method, t_eval=grid,
                        rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(sol.message)
        return sol.y


__all__ = ["LadderRHS", "EngineRHS"]
