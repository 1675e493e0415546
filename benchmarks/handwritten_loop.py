"""The one-way cooling ladder written by hand in CasADi in loop form: the faster floor.

:class:`handwritten.LadderDAE` is the floor of ``cooling_ladder(n,
allow_flow_reversal=False)`` written with nodes and pressures: 6 n + 1
algebraic unknowns (header, branch and return flows, supply and return node
pressures, the pump outlet pressure, the return header's enthalpy flows).
:class:`LadderLoopDAE` is the SAME equations, the same state vector and
parameters ``p = [heat (W), pump speed (rpm), air mass flow (kg/s)]``,
written the way the two-way floor (:mod:`handwritten_two_way`) found cheaper:
the node balances solved by hand, so that only the ``n + 1`` header flows and
the ``n`` enthalpy flows of the return header are algebraic unknowns
(2 n + 1), IDAS with the sparse linear solver of benchtwin's integrators
(:data:`benchtwin.solver.compile.LINEAR_SOLVER`), the same tolerances and
output grid. It simulates the benchmark's 600 s in 1/1.7 of LadderDAE's time
at 999 components, 1/2 at 2,999 and 9,999 (medians of interleaved runs, rtol
1e-6): the floor for benchtwin's one-way ladder.

    python benchmarks/handwritten_loop.py [47,99,299,999]    # agreement with LadderDAE

prints the largest final-state difference to :class:`handwritten.LadderDAE`
on every state, beside each model's own error against this model at rtol
1e-11; ``tests/test_handwritten_loop.py`` checks the right-hand sides are the
same at random states, and the final states after a run.

What it mirrors (``benchmarks/handwritten.py``, ``LadderDAE.__init__``)
---------------------------------------------------------------------
* the pump head ``H0 (n/n0)^2 - kH Q sqrt(Q^2 + Q_small^2)``, losses ``K Q
  sqrt(Q^2 + Q_small^2)`` (Q_small = 1e-6 m3/s) of the jacket, the ``n``
  series segments (``n`` times one's loss), the supply and return hoses, the
  radiators, the bypass and the return pipe; the tank holds the pump inlet
  at ``p_tank`` and carries no flow;
* exact upwinding (flows positive): the jacket is fed by the return pipe,
  each segment by the one before, every radiator and the bypass by the last
  segment;
* the return header mixed in its enthalpy flows ``H_i = q_i T_ret_i = r_i
  T_rad_i + H_(i+1)`` (``H_n = b T_byp``), the return pipe fed by ``H_0``:
  written in temperatures, the far nodes' rows hang on vanishing flows
  (LadderDAE's docstring);
* the radiator's effectiveness-NTU with ``C = cp sqrt(m^2 + 1e-12)`` on both
  sides, air at T0; the jacket wall ``UA (T_block - T_j)``.

Where it differs (mathematically the same system, arranged by hand)
-------------------------------------------------------------------
* Loop form. The supply node balances give the branch flows ``r_i = s_i -
  s_(i+1)``, the return node balances the return header flows ``q_i = s_i``
  (LadderDAE also leaves out the tank junction's balance, so its ``q_0 = m``
  is this one), and the node pressures drop out of one loop equation per
  header flow: the pump loop (pump head against the jacket, segments, first
  hoses, first radiator, return pipe), ``n - 1`` rung loops ``L_rad_i -
  L_hoses(s_(i+1)) - L_rad_(i+1) = 0`` and the bypass loop. A tridiagonal
  Jacobian instead of the node-pressure network's 5 n + 1 rows.
* Losses in series that carry the same flow are one ``(K_1 + K_2 + ...) Q
  sqrt(Q^2 + Q_small^2)``: the same numbers to rounding.
* The enthalpy flows ``H`` stay algebraic unknowns. Solved explicitly, ``H_0
  = sum r_i T_rad_i + b T_byp`` puts a full row (every header flow and
  radiator) into the return pipe's derivative, and IDAS's sparse QR fills it
  in: 20 ms -> 380-480 ms a run at 999 components (measured).
* Sizes at 999 components (``ladder_stats.py 999 --one-way``): 497 algebraic
  unknowns against 1,489, 3.7k Jacobian nonzeros against 6.2k, 13k residual
  operations against 18k. IDAS's error test weighs the algebraic unknowns
  too, LadderDAE's pressures among them, so the two take different steps
  (172 and 195 at rtol 1e-6) and their final states agree to integration
  error, not to rounding.
* Rounding in the weak branches. LadderDAE's node pressures (up to 3e5 Pa,
  an ulp of 6e-11 Pa) leave a branch flow in the linear range of its
  radiator's loss (below about 1e-3 kg/s) uncertain by some ulps over ``K
  Q_small / rho`` = 14 Pa s/kg, 4e-12 kg/s each (measured 2.7e-11 kg/s, in a
  1.2e-4 kg/s branch at 999 components); a rung's loop residual here is of
  its own losses' size. Both resolve the far branches' flows (1.7e-19 kg/s at
  999 components) to 2e-4 of themselves. In the derivatives this is below
  1.4e-10 K/s (the tests), in the final states far below integration error.
* No ``ca.cse`` (which :mod:`handwritten_two_way` gains 4 % from): here it
  merges 3 of 13k operations and changes no timing (measured).
* The start guess: the loop equations solved by CasADi's Newton (LadderDAE
  solves its node network with :mod:`scipy_rhs`'s Newton), ``H_i = s_i T0``;
  IDAS's ``calc_ic`` makes it consistent.
"""

import casadi as ca
import numpy as np

from ladder import LADDER, LADDER_INPUTS, T0, branches_for
from floor import LadderFloor, ladder_states, radiator_heat


G_N = 9.81       # m/s2, as the library's pipes and pumps
EPS_Q = 1e-6     # m3/s, V_FLOW_SMALL: quadratic losses linear below it
EPS_M = 1e-6     # kg/s, M_FLOW_SMALL: the radiator's regularized capacity rates
CP_AIR = 1007.0  # J/(kg K), the radiator's default


def loss(K, Q):
    """``K Q sqrt(Q^2 + Q_small^2)`` (Pa), Q in m3/s."""
    return K * Q * ca.sqrt(Q * Q + EPS_Q ** 2)


class LadderLoopDAE(LadderFloor):
    """The one-way cooling ladder with ``n`` branches as one CasADi DAE in loop form.

    Parameters
    ----------
    n : int, >= 2
        Series segments and radiator branches (``ladder.cooling_ladder(n,
        allow_flow_reversal=False)``).

    Attributes
    ----------
    dae : dict of SX, the DAE for ``ca.integrator`` (x, z, p, ode, alg)
    nx, nz : int, numbers of states (2 n + 4) and algebraic unknowns (2 n + 1)
    x0, z0 : ndarray, start values (K; kg/s and kg K/s)
    """

    integrator_name = "ladder_loop"

    def __init__(self, n):
        if n < 2:  # CasADi slices an empty vector 1 x 0, which vertcat cannot join
            raise ValueError(f"LadderLoopDAE needs n >= 2 branches, got {n} "
                             "(LadderDAE cannot be built with n = 1 either)")
        P, md = LADDER, LADDER["medium"]
        rho, cp = md.rho0, md.cp
        pu, jk, sg, rd = P["pump"], P["jacket"], P["seg"], P["rad"]
        self.n = n
        x, T_block, T_j, T_seg, T_rad, T_byp, T_rp = ladder_states(n)
        # algebraic unknowns: s[i] the flow into supply node i (kg/s; s_0 the pump's, s_n
        # the bypass's, s_i also the flow out of return node i), H[i] the enthalpy flow out
        # of return node i towards the pump (kg K/s)
        s, H = ca.SX.sym("s", n + 1), ca.SX.sym("H", n)
        z = ca.vertcat(s, H)
        heat, speed, m_air = ca.SX.sym("heat"), ca.SX.sym("speed"), ca.SX.sym("m_air")
        p = ca.vertcat(heat, speed, m_air)

        m, b = s[0], s[n]
        r = s[:n] - s[1:]            # branch flows (supply node balances)
        # -- hydraulics: one loop equation per header flow
        Q = m / rho
        head = pu["H0"] * (speed / pu["n0"]) ** 2 - pu["kH"] * Q * ca.sqrt(Q * Q + EPS_Q ** 2)
        L_rad = loss(rd["K"], r / rho)
        K_hoses = P["sup"]["K"] + P["ret"]["K"]
        alg = [
            # pump loop: tank, pump, jacket, segments, first hoses and rung, return pipe
            rho * G_N * head - loss(jk["K"] + n * sg["K"] + K_hoses + P["ret_pipe"]["K"], Q)
            - L_rad[0],
            # rung i against sup_(i+1), rung i+1 and ret_(i+1)
            L_rad[:n - 1] - loss(K_hoses, s[1:n] / rho) - L_rad[1:],
            # the last rung and the bypass
            L_rad[n - 1] - loss(P["bypass"]["K"], b / rho),
            # return header mixing in enthalpy flows: H_i = r_i T_rad_i + H_(i+1)
            H - r * T_rad - ca.vertcat(H[1:], b * T_byp),
        ]
        # -- energy balances (h = cp (T - T_ref); flows positive: upwind is the inflow side)
        T_sup = T_seg[-1]
        Q_rad = radiator_heat(r, T_sup, m_air, rd, cp, EPS_M, CP_AIR)
        Q_wall = jk["UA"] * (T_block - T_j)
        T_seg_in = ca.vertcat(T_j, T_seg[:-1])
        ode = ca.vertcat(
            (heat - Q_wall) / jk["C_block"],
            (m * cp * (T_rp - T_j) + Q_wall) / (rho * jk["V"] * cp),
            m * (T_seg_in - T_seg) / (rho * sg["V"]),
            (r * cp * (T_sup - T_rad) - Q_rad) / (rho * rd["V"] * cp),
            b * (T_sup - T_byp) / (rho * P["bypass"]["V"]),
            (H[0] - m * T_rp) / (rho * P["ret_pipe"]["V"]),
        )
        alg_all = ca.vertcat(*alg)
        self._set_dae(x, z, p, ode, alg_all)
        self._header_flow_solver(s, p, alg_all[:n + 1])  # start: flows solved, H = s T0

    def start(self, inputs):
        """Algebraic start guess (``z``) for ``inputs``: header flows solved, ``H_i = s_i T0``."""
        flows = self._header_flows(inputs)
        return np.concatenate([flows, flows[:self.n] * T0])

    def flowing(self, ref):
        """Paths of ``ref`` that coolant reaches: every state but the radiators carrying
        less than 100 times the regularization flow at the start (as LadderDAE's)."""
        s = self.z0[:self.n + 1]
        r = s[:-1] - s[1:]
        keep = [k for k in ref if not k.startswith("rad")]
        return keep + [f"rad{i}.T" for i in range(self.n) if r[i] > 100 * EPS_M]


def agreement(components=(47, 99, 299, 999), rtols=(1e-8, 1e-6), t_end=600.0, n_out=61):
    """Print the largest final-state difference to :class:`handwritten.LadderDAE` over
    every state (and the starved radiators, below 100 x M_FLOW_SMALL), with each model's
    error against this model at rtol 1e-11: what integration error explains."""
    import handwritten
    grid = np.linspace(0.0, t_end, n_out)
    print(f"one-way ladder, {t_end:.0f} s: final states, loop form against LadderDAE (K)")
    for comp in components:
        n = branches_for(comp)
        loop, nodes = LadderLoopDAE(n), handwritten.LadderDAE(n)
        fine = loop.final(loop.simulate(grid, LADDER_INPUTS, 1e-11, 1e-11))
        starved = [k for k in fine if k not in loop.flowing(fine)]
        for rtol in rtols:
            a = loop.final(loop.simulate(grid, LADDER_INPUTS, rtol, rtol))
            b = nodes.final(nodes.simulate(grid, LADDER_INPUTS, rtol, rtol))
            diff = {k: abs(a[k] - b[k]) for k in a}
            worst = max(diff, key=diff.get)
            print(f"  {4 * n + 7:>5} components, rtol {rtol:.0e}: every state {diff[worst]:.1e} "
                  f"({worst}), {len(starved)} starved radiators "
                  f"{max((diff[k] for k in starved), default=0.0):.1e}; errors against rtol "
                  f"1e-11: loop {max(abs(a[k] - fine[k]) for k in a):.1e}, LadderDAE "
                  f"{max(abs(b[k] - fine[k]) for k in a):.1e}", flush=True)


if __name__ == "__main__":
    import sys
    agreement([int(c) for c in sys.argv[1].split(",")] if len(sys.argv) > 1
              else (47, 99, 299, 999))
