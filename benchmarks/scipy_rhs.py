"""The benchmark systems with scipy ``solve_ivp`` (BDF) and a Python right-hand side.

What a user would otherwise write: numpy-vectorized right-hand sides, the
same equations and regularizations as the hand-written CasADi models:
:class:`LadderRHS` those of :class:`handwritten.LadderDAE` (one-way parts),
:class:`LadderTwoWayRHS` those of :class:`handwritten_two_way.LadderTwoWayDAE`
(the library's default two-way parts). scipy has no DAE solver, so the
ladder's right-hand side solves the hydraulic network itself, by Newton with
a sparse Jacobian warm-started from the previous call (one residual
evaluation per call once converged); BDF gets the sparsity of the
temperature Jacobian, as a careful user would give it.

    python benchmarks/scipy_rhs.py [47,99,299]    # LadderTwoWayRHS against the floor

prints the two-way model's right-hand side against the two-way floor's at seeded
random states, and its final states after the benchmark's warm-up against the
floor's (each with its own error against the floor at rtol 1e-10).
"""

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import solve_banded
from scipy.linalg.lapack import dtbtrs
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


class _LadderScipy:
    """What both scipy ladders share: BDF from T0 on a grid with the Jacobian's sparsity,
    each run from the same network guess (:meth:`reset`), final states by path."""

    def __init__(self, n, inputs):
        self.n = n
        self.heat, self.speed, self.m_air = (inputs["heat"], inputs["pump_speed"],
                                             inputs["air_mass_flow"])
        md = LADDER["medium"]
        self.rho, self.cp = md.rho0, md.cp

    def reset(self):
        raise NotImplementedError

    def simulate(self, grid, rtol, atol):
        self.reset()
        sol = solve_ivp(self.rhs, (grid[0], grid[-1]), np.full(self.nx, T0), method="BDF",
                        t_eval=grid, rtol=rtol, atol=atol, jac_sparsity=self.sparsity)
        if not sol.success:
            raise RuntimeError(sol.message)
        return sol.y

    def final(self, y):
        return final_states(y[:, -1], self.n)


class LadderRHS(_LadderScipy):
    """The cooling ladder: states ``[T_block, T_j, T_seg(n), T_rad(n), T_byp, T_rp]``."""

    def __init__(self, n, inputs):
        super().__init__(n, inputs)
        m0 = 2e-3 * self.rho
        # network unknowns w = [m, s_1..s_(n-1), r (n), b, q_1..q_(n-1), P (n), R (n), p_in]
        self.w = np.concatenate([[m0], np.linspace(m0, m0 / n, n)[1:], np.full(n, m0 / n),
                                 [m0 / n], np.linspace(m0, m0 / n, n)[1:], np.full(n, 2e5),
                                 np.full(n, 1.6e5), [2.5e5]])
        self.nx = 2 * n + 4
        self.sparsity = self._sparsity()
        self.w0 = self.w.copy()
        # one-off setup, as a build: the network's sparsity (probed) and its colouring.
        # Done at the first Jacobian before, inside the timed run, it was 85-90 % of
        # scipy's time at 299-2,999 components
        self._groups = self._colour(self._network_sparsity())
        # the nonzeros of every column, and which of them each group's residuals give
        coo = self._net_sp.tocoo()
        self._jac_rows, self._jac_cols = coo.row, coo.col
        group_of = np.empty(len(self.w), dtype=int)
        for g, group in enumerate(self._groups):
            group_of[group] = g
        self._group_entries = [np.nonzero(group_of[coo.col] == g)[0]
                               for g in range(len(self._groups))]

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
        f0 = self.residual(w)
        vals = np.empty(len(self._jac_rows))
        for group, entries in zip(self._groups, self._group_entries):
            dw = np.zeros_like(w)
            step = h * np.maximum(np.abs(w[group]), 1e-3)
            dw[group] = step
            df = self.residual(w + dw) - f0
            # each entry (row, column) of this group's columns: df[row] / step[column]
            vals[entries] = df[self._jac_rows[entries]] / dw[self._jac_cols[entries]]
        return csc_matrix((vals, (self._jac_rows, self._jac_cols)), shape=(len(w), len(w)))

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

    def reset(self):
        self.w = self.w0.copy()


EPS_MIX = 1e-4   # kg/s, MIXING_FLOW_SMALL x nominal flow 1 kg/s: junction inflow weights
CP_AIR = 1007.0  # J/(kg K), the radiator's default


def _smooth_pair(x, eps):
    """Smooth ``(max(x, 0), max(-x, 0))`` in the cancellation-free form of
    :func:`handwritten_two_way.smooth_max0_pair` (and the library's)."""
    a = np.abs(x)
    common = 0.5 * eps * eps / (np.sqrt(x * x + eps * eps) + a)
    return common + 0.5 * (x + a), common + 0.5 * (a - x)


class LadderTwoWayRHS(_LadderScipy):
    """The two-way cooling ladder (the library's default parts): the equations of
    :class:`handwritten_two_way.LadderTwoWayDAE`, numpy-vectorized, states laid out as
    :class:`LadderRHS`'s.

    The algebraic part is solved inside the right-hand side, in the floor's loop form:
    the ``n + 1`` header flows ``s_0 = m .. s_n = b`` (``q_i = s_i``, ``r_i = s_i -
    s_(i+1)``) by Newton on the loop equations with their analytic tridiagonal Jacobian,
    warm-started from the previous call (one residual evaluation per call once
    converged); then the four stream-mixing chains (``F``, ``B`` along the supply header,
    ``RF``, ``RB`` along the return header). The chains are linear in their unknowns
    once the flows are known, each value a weighted mean of its neighbour's and a
    radiator's, so one Newton step solves them exactly from any start: they are solved
    as one unit lower-bidiagonal system (the two backward chains reversed; LAPACK's
    triangular band solver). What
    depends on the flows alone (mixing weights, radiator effectiveness) is recomputed
    only when Newton moves the flows. BDF gets the structural sparsity of the
    temperature Jacobian: every radiator sees every other through the chains, so that
    block is dense.
    """

    def __init__(self, n, inputs):
        super().__init__(n, inputs)
        m0 = 2e-3 * self.rho  # kg/s, 2 L/s: the floor's start guess
        self.s = np.linspace(m0, m0 / n, n + 1)
        self.s0 = self.s.copy()
        self.nx = 2 * n + 4
        self.sparsity = self._sparsity()
        self._coef_for = None  # the flows the cached coefficients belong to

    # -- the hydraulic network in loop form: residual, Jacobian, Newton -----------------
    def loop_residual(self, s):
        """The ``n + 1`` loop equations (Pa): pump loop, the ``n - 1`` rung loops, bypass."""
        L, rho, n = LADDER, self.rho, self.n
        pu = L["pump"]
        Q = s[0] / rho
        head = pu["H0"] * (self.speed / pu["n0"]) ** 2 - _loss(pu["kH"], Q)
        L_rad = _loss(L["rad"]["K"], (s[:n] - s[1:]) / rho)
        K_hoses = L["sup"]["K"] + L["ret"]["K"]
        f = np.empty(n + 1)
        f[0] = (rho * G_N * head - _loss(L["jacket"]["K"] + n * L["seg"]["K"] + K_hoses
                                         + L["ret_pipe"]["K"], Q) - L_rad[0])
        f[1:n] = L_rad[:n - 1] - _loss(K_hoses, s[1:n] / rho) - L_rad[1:]
        f[n] = L_rad[n - 1] - _loss(L["bypass"]["K"], s[n] / rho)
        return f

    def loop_jacobian(self, s):
        """The loop equations' tridiagonal Jacobian (Pa s/kg), as ``solve_banded``'s
        ``(1, 1)`` band matrix."""
        L, rho, n = LADDER, self.rho, self.n
        Q = s[0] / rho
        dL = _dloss(L["rad"]["K"], (s[:n] - s[1:]) / rho) / rho   # d L_rad_i / d r_i
        K_hoses = L["sup"]["K"] + L["ret"]["K"]
        ab = np.zeros((3, n + 1))
        ab[0, 1:] = dL                                             # d f_i / d s_(i+1)
        ab[2, :-1] = dL                                            # d f_(i+1) / d s_i
        ab[1, :-1] = -dL
        ab[1, 1:] -= dL
        ab[1, 0] -= (G_N * _dloss(LADDER["pump"]["kH"], Q)
                     + _dloss(L["jacket"]["K"] + n * L["seg"]["K"] + K_hoses
                              + L["ret_pipe"]["K"], Q) / rho)
        ab[1, 1:n] -= _dloss(K_hoses, s[1:n] / rho) / rho
        ab[1, n] -= _dloss(L["bypass"]["K"], s[n] / rho) / rho
        return ab

    def solve_network(self, tol=1e-9, polish=1e-10):
        """Header flows (kg/s) by Newton from the previous call's. Flows whose loop
        residuals are below ``tol`` Pa are kept as they are (the same array: what depends
        on them stays cached); otherwise Newton runs to ``polish`` Pa (the rounding floor
        of these 1.5e5 Pa sums), or until rounding stops it (a step below 1e-15 of the
        largest flow)."""
        s = self.s
        f = self.loop_residual(s)
        if np.max(np.abs(f)) < tol:
            return s
        for _ in range(50):
            step = solve_banded((1, 1), self.loop_jacobian(s), f, check_finite=False)
            s = s - step
            f = self.loop_residual(s)
            if np.max(np.abs(f)) < polish or np.max(np.abs(step)) < 1e-15 * np.max(np.abs(s)):
                break
        self.s = s
        return s

    def _coefficients(self, s):
        """What depends on the flows alone: the mixing chains' band matrix and weights,
        the junctions' and volumes' weights, the radiators' ``eff C_min / cp``."""
        n, rho, cp, L = self.n, self.rho, self.cp, LADDER
        r = s[:n] - s[1:]
        up, dn = _smooth_pair(s, EPS_MIX)    # inflow weights of ports with flow -s, +s
        ru, rdn = _smooth_pair(r, EPS_MIX)   # ... -r, +r
        c = {}
        # chains: F_i = aF F_(i-1) + kF T_rad_i (F_(-1) = T_seg_(n-1)), RB_i likewise from
        # T_rp, B_i = aB B_(i+1) + kB T_rad_i (B_n = T_byp), RF_i likewise from T_byp
        aF, kF = up[:n] / (up[:n] + rdn), rdn / (up[:n] + rdn)
        aRB, kRB = dn[:n] / (ru + dn[:n]), ru / (ru + dn[:n])
        aB, kB = dn[1:] / (rdn + dn[1:]), rdn / (rdn + dn[1:])
        aRF, kRF = up[1:] / (ru + up[1:]), ru / (ru + up[1:])
        # unknowns u = [F_0..F_(n-1), RB_0..RB_(n-1), B_(n-1)..B_0, RF_(n-1)..RF_0]
        a = np.concatenate([aF, aRB, aB[::-1], aRF[::-1]])
        c["first"] = a[::n].copy()          # the coefficient of each chain's boundary value
        ab = np.zeros((2, 4 * n), order="F")  # LAPACK's band storage; the unit diagonal
        ab[1, :-1] = -a[1:]                    # (row 0) implicit
        ab[1, n - 1::n] = 0.0                  # the chains are independent
        c["ab"] = ab
        c["k"] = np.concatenate([kF, kRB, kB[::-1], kRF[::-1]])
        # the radiators' inlets from either side: A from the supply node, B from the return
        wA = up[:n] / (up[:n] + dn[1:])
        wB = dn[:n] / (dn[:n] + up[1:])
        rf, rb = _smooth_pair(r, EPS_M)
        c.update(wA=wA, wB=wB, rf=rf, rb=rb, gA=rf / (rf + rb))
        # the tank junction: the tank (weight eps / 2, returning what arrives), the
        # return pipe (weight up_0) and the pump (dn_0)
        c.update(tank=up[0] / (up[0] + dn[0]), rp_b=0.5 * EPS_MIX / (0.5 * EPS_MIX + dn[0]),
                 pump=0.5 * EPS_MIX / (0.5 * EPS_MIX + up[0]))
        c["fw"], c["bw"] = _smooth_pair(s[0], EPS_M)
        c["byf"], c["byb"] = _smooth_pair(s[n], EPS_M)
        # radiator heat / cp = eff C_min / cp (T_in - T0): effectiveness-NTU, as the floor
        rd = L["rad"]
        C_c = cp * np.sqrt(r * r + EPS_M ** 2)
        C_a = rd.get("cp_air", CP_AIR) * math.sqrt(self.m_air ** 2 + EPS_M ** 2)
        C_min, C_max = np.minimum(C_c, C_a), np.maximum(C_c, C_a)
        NTU, Cr = rd["UA"] / C_min, C_min / C_max
        c["effC"] = -np.expm1(NTU ** 0.22 / Cr * np.expm1(-Cr * NTU ** 0.78)) * C_min / cp
        c["mass"] = {k: rho * L[k]["V"] for k in ("jacket", "seg", "rad", "bypass", "ret_pipe")}
        self._coef, self._coef_for = c, s
        return c

    # -- temperatures ---------------------------------------------------------------------
    def rhs(self, t, x):
        L, n = LADDER, self.n
        s = self.solve_network()
        c = self._coef if s is self._coef_for else self._coefficients(s)
        T_block, T_j = x[0], x[1]
        T_seg, T_rad = x[2:2 + n], x[2 + n:2 + 2 * n]
        T_byp, T_rp = x[2 + 2 * n], x[3 + 2 * n]
        # the four mixing chains, one unit lower-bidiagonal solve (LAPACK's triangular
        # band solver: solve_banded's general band LU costs 7x more here)
        T_rev = T_rad[::-1]
        rhs = c["k"] * np.concatenate([T_rad, T_rad, T_rev, T_rev])
        rhs[::n] += c["first"] * np.array([T_seg[-1], T_rp, T_byp, T_byp])
        u = dtbtrs(c["ab"], rhs[:, None], uplo="L", diag="U")[0][:, 0]
        F, RB, B, RF = u[:n], u[n:2 * n], u[2 * n:3 * n][::-1], u[3 * n:][::-1]
        F_all = np.concatenate([[T_seg[-1]], F])
        B_all = np.concatenate([B, [T_byp]])
        RF_all = np.concatenate([RF, [T_byp]])
        RB_all = np.concatenate([[T_rp], RB])
        A_rad = c["wA"] * F_all[:n] + (1.0 - c["wA"]) * B_all[1:]
        B_rad = c["wB"] * RB_all[:n] + (1.0 - c["wB"]) * RF_all[1:]
        T_rad_in = c["gA"] * A_rad + (1.0 - c["gA"]) * B_rad
        # the tank junction
        T_tank = c["tank"] * T_rp + (1.0 - c["tank"]) * T_j
        T_rp_b = c["rp_b"] * T_tank + (1.0 - c["rp_b"]) * T_j
        T_pump = c["pump"] * T_tank + (1.0 - c["pump"]) * T_rp
        fw, bw, byf, byb, M = c["fw"], c["bw"], c["byf"], c["byb"], c["mass"]
        jk = L["jacket"]
        Q_wall = jk["UA"] * (T_block - T_j)
        T_seg_a = np.concatenate([[T_j], T_seg[:-1]])
        T_seg_b = np.concatenate([T_seg[1:], [B_all[0]]])
        return np.concatenate([
            [(self.heat - Q_wall) / jk["C_block"],
             (fw * (T_pump - T_j) + bw * (T_seg[0] - T_j) + Q_wall / self.cp) / M["jacket"]],
            (fw * (T_seg_a - T_seg) + bw * (T_seg_b - T_seg)) / M["seg"],
            (c["rf"] * (A_rad - T_rad) + c["rb"] * (B_rad - T_rad)
             - c["effC"] * (T_rad_in - T0)) / M["rad"],
            [(byf * (F_all[n] - T_byp) + byb * (RB_all[n] - T_byp)) / M["bypass"],
             (fw * (RF_all[0] - T_rp) + bw * (T_rp_b - T_rp)) / M["ret_pipe"]],
        ])

    def _sparsity(self):
        """Structural: volumes see their neighbours; through the chains every radiator,
        the last segment, the bypass and the return pipe see every radiator."""
        n, nx = self.n, self.nx
        rad = np.arange(2 + n, 2 + 2 * n)
        byp, rp = 2 + 2 * n, 3 + 2 * n
        sp = lil_matrix((nx, nx), dtype=bool)
        sp[0, [0, 1]] = True
        sp[1, [0, 1, 2, rp]] = True
        for i in range(n):
            sp[2 + i, [2 + i, 1 if i == 0 else 1 + i]] = True
            if i + 1 < n:
                sp[2 + i, 3 + i] = True
        sp[1 + n, rad] = sp[1 + n, byp] = True       # the last segment's back flow: B_0
        for row in list(rad) + [byp, rp]:
            sp[row, rad] = True
        sp[rad, 1 + n] = sp[rad, byp] = sp[rad, rp] = True
        sp[byp, [1 + n, byp, rp]] = True
        sp[rp, [1, byp, rp]] = True
        return csc_matrix(sp)

    def reset(self):
        self.s, self._coef_for = self.s0.copy(), None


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


def two_way_floor_rhs(floor, x, inputs):
    """The two-way floor's temperature derivatives (K/s) at states ``x``: its algebraic
    unknowns solved by Newton (CasADi's rootfinder, from its start ``z0``) to 1e-12 or
    as far as rounding lets it; returns ``(derivatives, z, largest residual left)``."""
    import casadi as ca
    d, p = floor.dae, floor.parameters(inputs)
    g = ca.Function("g", [d["z"]], [ca.substitute(d["alg"], ca.vertcat(d["x"], d["p"]),
                                                  ca.vertcat(x, p))])
    z = np.array(ca.rootfinder("z", "newton", g, {"abstol": 1e-12, "max_iter": 50,
                                                  "error_on_fail": False})(floor.z0)).ravel()
    left = float(np.max(np.abs(np.array(g(z)).ravel())))
    ode = ca.Function("f", [d["x"], d["z"], d["p"]], [d["ode"]])(x, z, p)
    return np.array(ode).ravel(), z, left


def agreement(components=(47, 99, 299), seeds=(6, 7, 8), t_end=600.0, n_out=61,
              rtol=1e-6):
    """Print :class:`LadderTwoWayRHS` against the two-way floor: the right-hand sides at
    seeded random states (every state 0-15 K above T0), and the final states after the
    benchmark's warm-up at ``rtol`` (= atol), with each model's own error against the
    floor at rtol 1e-10."""
    from handwritten_two_way import LadderTwoWayDAE
    from ladder import LADDER_INPUTS, branches_for
    grid = np.linspace(0.0, t_end, n_out)
    for comp in components:
        n = branches_for(comp)
        floor = LadderTwoWayDAE(n)
        rel = absd = 0.0
        for seed in seeds:
            x = T0 + np.random.default_rng(seed).uniform(0.0, 15.0, floor.nx)
            ref, _, _ = two_way_floor_rhs(floor, x, LADDER_INPUTS)
            got = LadderTwoWayRHS(n, LADDER_INPUTS).rhs(0.0, x)
            absd = max(absd, np.max(np.abs(got - ref)))
            rel = max(rel, np.max(np.abs(got - ref)) / np.max(np.abs(ref)))
        fine = floor.final(floor.simulate(grid, LADDER_INPUTS, 1e-10, 1e-10))
        hw = floor.final(floor.simulate(grid, LADDER_INPUTS, rtol, rtol))
        sp = LadderTwoWayRHS(n, LADDER_INPUTS)
        fin = sp.final(sp.simulate(grid, rtol, rtol))
        diff = {k: abs(fin[k] - hw[k]) for k in hw}
        worst = max(diff, key=diff.get)
        print(f"{4 * n + 7:>5} components: right-hand side within {absd:.1e} K/s ({rel:.1e} "
              f"of the largest) at {len(seeds)} random states; final states (rtol {rtol:.0e}) "
              f"within {diff[worst]:.1e} K ({worst}); errors against the floor at rtol "
              f"1e-10: scipy {max(abs(fin[k] - fine[k]) for k in hw):.1e}, floor "
              f"{max(abs(hw[k] - fine[k]) for k in hw):.1e}", flush=True)


__all__ = ["LadderRHS", "LadderTwoWayRHS", "EngineRHS"]


if __name__ == "__main__":
    import sys
    agreement([int(c) for c in sys.argv[1].split(",")] if len(sys.argv) > 1 else (47, 99, 299))
