"""The two-way cooling ladder written by hand in CasADi: the floor for benchtwin's default parts.

:class:`handwritten.LadderDAE` is one-way physics (flows known positive, exact
upwinding): the floor of ``cooling_ladder(n, allow_flow_reversal=False)``.
The library's default parts allow reverse flow everywhere, and this module is
the same two-way equations written directly, the way a careful CasADi user
would: vector expressions, a semi-explicit DAE whose algebraic unknowns are
the header flows and the four chains of mixed stream temperatures, IDAS with
the sparse linear solver of benchtwin's integrators
(:data:`benchtwin.solver.compile.LINEAR_SOLVER`), the same tolerances and
output grid. Parameters ``p = [heat (W), pump speed (rpm), air mass flow
(kg/s)]``; states laid out as in :func:`ladder.final_states`.

    python benchmarks/handwritten_two_way.py [47,99,299]    # agreement with benchtwin

prints the final-state agreement with ``ladder.cooling_ladder(n)`` on every state
(the same right-hand side to 1e-13 K/s at a given state, checked in
``tests/test_handwritten_two_way.py``; what remains is integration error). A
radiator carrying less than about 0.01 kg/s has an effectiveness of 1 to
rounding (NTU above 50): it cools its inflow to the air temperature and stays
there from the start, in both models, bit for bit.

Formulas mirrored (``benchtwin/...`` paths, line numbers at commit 19f117e)
--------------------------------------------------------------------------
* smooth ``max(m, 0)``: ``library/thermofluid/interfaces.py:32-41``
  (``positive_part``, eps = ``M_FLOW_SMALL`` = 1e-6 kg/s, in its
  cancellation-free form) for every volume's upwinding
  (``interfaces.py:59-82``, ``volume_energy_balance``, called for both ports
  by ``PartialVolumeTwoPort.energy_balance``, ``interfaces.py:160-176``) and
  the radiator's inlet temperature (``upstream_mix``, ``interfaces.py:49-56``,
  via ``PartialTwoPort.inlet_h``, ``interfaces.py:134-140``);
* junction mixing: every ladder junction joins three ports, so inStream at a
  port is the mean of the other two ports' outflow values weighted by
  ``inflow_weight(m, eps)`` = smooth ``max(-m, 0)``
  (``solver/flatten.py:508-520``, the same cancellation-free form), ``eps =
  MIXING_FLOW_SMALL`` x the port flow's nominal 1 kg/s = 1e-4 kg/s
  (``flatten.py:366, 401``); the means as ``sum w h / sum w`` over the others
  (``_means_function``, ``flatten.py:460-491``; every port EITHER_WAY,
  ``_supply_kinds``, ``flatten.py:452-457``). Mixing is linear and ``h = cp
  (T - T_ref)`` (``media.py:86-92``), so it is written in temperatures;
* hoses and the pump pass enthalpy both ways (``PartialTwoPort.isenthalpic``,
  ``interfaces.py:123-132``), volumes send ``h(T)`` out of both ports
  (``interfaces.py:171-173``), the tank returns what arrives
  (``library/thermofluid/sources.py:27-29``); its flow is zero, so its weight
  at its junction is ``inflow_weight(0) = eps / 2``;
* losses ``K Q sqrt(Q^2 + Q_small^2)``, Q_small = 1e-6 m3/s
  (``interfaces.py:44-46``; ``pipes.py:49-56``; ``heat_exchangers.py:137``,
  ``:86``), pump head ``H0 (n/n0)^2 - kH Q sqrt(Q^2 + Q_small^2)``
  (``pumps.py:60-62``, a1 = 0), radiator effectiveness-NTU with
  ``C = cp sqrt(m^2 + 1e-12)`` on both sides (``heat_exchangers.py:13-26,
  77-88``), jacket wall and block (``heat_exchangers.py:133-142``).

Where it differs (mathematically the same system, arranged as written by hand)
-----------------------------------------------------------------------------
* The network is solved in loop form: node balances give ``q_i = s_i`` (the
  return-header flow equals the supply-header flow at each rung) and ``r_i =
  s_i - s_(i+1)``, so the ``n + 1`` header flows ``s_0 = m .. s_n = b`` are
  the only hydraulic unknowns, held by one loop equation each (pump loop, the
  ``n - 1`` rung loops, the bypass loop): no node pressures, a tridiagonal
  Jacobian. benchtwin solves nodes and pressures; the tank flow it computes as
  ``q_0 - m`` is zero here by construction.
* ``n`` series segments of equal ``K`` lose ``n`` times one's loss, and a
  supply and a return hose of the same rung share one ``Q sqrt(Q^2 +
  Q_small^2)`` (``(K_sup + K_ret) Q sqrt(...)``): the same numbers to rounding.
* Algebraic stream unknowns are the four header chains (each value depends on
  its neighbour's, so solving them explicitly would make each depend on a
  whole header: a dense Jacobian): ``F_i`` flowing out along the supply
  header, ``B_i`` back along it, ``RF_i`` along the return header towards the
  pump, ``RB_i`` back out along it. Every other mixed value (radiator inlets
  from both sides, the tank junction) is an explicit expression of them.
* The start guess: the loop equations solved by Newton (CasADi's rootfinder),
  every temperature at T0; IDAS's ``calc_ic`` makes it consistent.
"""

import casadi as ca
import numpy as np

from ladder import LADDER, LADDER_INPUTS, T0, branches_for, cooling_ladder
from floor import LadderFloor, ladder_states, radiator_heat


G_N = 9.81     # m/s2, as the library's pipes and pumps
EPS_Q = 1e-6   # m3/s, V_FLOW_SMALL: quadratic losses linear below it
EPS_M = 1e-6   # kg/s, M_FLOW_SMALL: smooth upwinding of volumes, radiator capacity rates
EPS_MIX = 1e-4  # kg/s, MIXING_FLOW_SMALL x nominal flow 1 kg/s: junction inflow weights
CP_AIR = 1007.0  # J/(kg K), the radiator's default


def loss(K, Q):
    """``K Q sqrt(Q^2 + Q_small^2)`` (Pa), Q in m3/s."""
    return K * Q * ca.sqrt(Q * Q + EPS_Q ** 2)


def smooth_max0_pair(x, eps):
    """Smooth ``(max(x, 0), max(-x, 0))``: ``(sqrt(x^2 + eps^2) +- x) / 2``, evaluated as
    ``eps^2 / (2 (sqrt(x^2 + eps^2) + |x|)) + (|x| +- x) / 2``, without the cancellation
    that leaves the plain form a few digits where it is small."""
    a = ca.fabs(x)
    common = 0.5 * eps * eps / (ca.sqrt(x * x + eps * eps) + a)
    return common + 0.5 * (x + a), common + 0.5 * (a - x)


def mean2(w1, T1, w2, T2):
    """Weighted mean of two temperatures (the radiator's upwind inlet)."""
    return (w1 * T1 + w2 * T2) / (w1 + w2)


def junction3(w1, T1, w2, T2, w3, T3):
    """The stream temperature a 3-port junction gives each port: the mean of the other
    two ports' outflow temperatures, weighted by their inflow weights ``w``."""
    wT1, wT2, wT3 = w1 * T1, w2 * T2, w3 * T3
    return ((wT2 + wT3) / (w2 + w3), (wT1 + wT3) / (w1 + w3), (wT1 + wT2) / (w1 + w2))


class LadderTwoWayDAE(LadderFloor):
    """The two-way cooling ladder with ``n`` branches as one CasADi DAE; integrators cached.

    Parameters
    ----------
    n : int, >= 1
        Series segments and radiator branches (``ladder.cooling_ladder(n)``).

    Attributes
    ----------
    dae : dict of SX, the DAE for ``ca.integrator`` (x, z, p, ode, alg)
    nx, nz : int, numbers of states (2 n + 4) and algebraic unknowns (5 n + 1)
    x0, z0 : ndarray, start values (K; kg/s and K)
    """

    integrator_name = "ladder2"

    def __init__(self, n):
        P, md = LADDER, LADDER["medium"]
        rho, cp = md.rho0, md.cp
        pu, jk, sg, rd = P["pump"], P["jacket"], P["seg"], P["rad"]
        self.n = n
        x, T_block, T_j, T_seg, T_rad, T_byp, T_rp = ladder_states(n)
        # algebraic unknowns (kg/s; K): the flow into supply node i (s_0 the pump's, s_n the
        # bypass's) and what each header junction i sends on: F[i] into sup_(i+1) (or the
        # bypass) outwards, B[i] back into sup_i, RF[i] into ret_i towards the pump, RB[i]
        # outwards into ret_(i+1) (or the bypass)
        s = ca.SX.sym("s", n + 1)
        F, B, RF, RB = (ca.SX.sym(k, n) for k in ("F", "B", "RF", "RB"))
        z = ca.vertcat(s, F, B, RF, RB)
        heat, speed, m_air = ca.SX.sym("heat"), ca.SX.sym("speed"), ca.SX.sym("m_air")
        p = ca.vertcat(heat, speed, m_air)

        m, b = s[0], s[n]
        r = s[:n] - s[1:]            # branch flows (supply node balances)
        # -- hydraulics: one loop equation per header flow (return flow q_i = s_i)
        Q, Qs, Qr = m / rho, s[1:n] / rho, r / rho
        head = pu["H0"] * (speed / pu["n0"]) ** 2 - pu["kH"] * Q * ca.sqrt(Q * Q + EPS_Q ** 2)
        L_rad = loss(rd["K"], Qr)
        K_hoses = P["sup"]["K"] + P["ret"]["K"]
        alg = [
            # pump loop: tank, pump, jacket, segments, first rung, return pipe
            rho * G_N * head - loss(jk["K"] + n * sg["K"] + K_hoses + P["ret_pipe"]["K"], Q)
            - L_rad[0],
            # between supply and return node i: rung i, or sup_(i+1), rung i+1, ret_(i+1)
            L_rad[:n - 1] - loss(K_hoses, Qs) - L_rad[1:],
            # the last rung and the bypass
            L_rad[n - 1] - loss(P["bypass"]["K"], b / rho),
        ]
        # -- junction mixing: inflow weights smooth max(-m, 0) of each port's flow m
        up, dn = smooth_max0_pair(s, EPS_MIX)    # of a port whose flow into its part is -s, +s
        ru, rdn = smooth_max0_pair(r, EPS_MIX)   # ... -r, +r
        F_all = ca.vertcat(T_seg[-1], F)    # F_all[i]: sup_i's outflow into supply node i
        B_all = ca.vertcat(B, T_byp)        # B_all[i+1]: what node i's next port sends back
        RF_all = ca.vertcat(RF, T_byp)      # RF_all[i+1]: what the far port sends into node i
        RB_all = ca.vertcat(T_rp, RB)       # RB_all[i]: ret_i's outflow into return node i
        # supply node i: sup_i (port_b), rad_i (port_a), sup_(i+1) or the bypass (port_a)
        to_sup, A_rad, to_next = junction3(up[:n], F_all[:n], rdn, T_rad, dn[1:], B_all[1:])
        # return node i: rad_i (port_b), ret_i (port_a), ret_(i+1) or the bypass (port_b)
        B_rad, to_ret, to_far = junction3(ru, T_rad, dn[:n], RB_all[:n], up[1:], RF_all[1:])
        alg += [F - to_next, B - to_sup, RF - to_ret, RB - to_far]
        # tank junction: the tank (no flow: weight eps/2; it returns what arrives), the
        # return pipe (port_b), the pump (port_a, which receives the jacket's outflow)
        T_tank = mean2(up[0], T_rp, dn[0], T_j)
        _, T_rp_b, T_pump = junction3(0.5 * EPS_MIX, T_tank, up[0], T_rp, dn[0], T_j)

        # -- energy balances: rho V der(T) = sum max(m_i, 0) (T_in_i - T) + Q / cp
        fw, bw = smooth_max0_pair(m, EPS_M)
        rf, rb = smooth_max0_pair(r, EPS_M)
        byf, byb = smooth_max0_pair(b, EPS_M)
        T_rad_in = mean2(rf, A_rad, rb, B_rad)
        Q_rad = radiator_heat(r, T_rad_in, m_air, rd, cp, EPS_M, CP_AIR)
        Q_wall = jk["UA"] * (T_block - T_j)
        T_seg_a = ca.vertcat(T_j, T_seg[:-1])
        T_seg_b = ca.vertcat(T_seg[1:], B_all[0])
        ode = ca.vertcat(
            (heat - Q_wall) / jk["C_block"],
            (fw * (T_pump - T_j) + bw * (T_seg[0] - T_j) + Q_wall / cp) / (rho * jk["V"]),
            (fw * (T_seg_a - T_seg) + bw * (T_seg_b - T_seg)) / (rho * sg["V"]),
            (rf * (A_rad - T_rad) + rb * (B_rad - T_rad) - Q_rad / cp) / (rho * rd["V"]),
            (byf * (F_all[n] - T_byp) + byb * (RB_all[n] - T_byp)) / (rho * P["bypass"]["V"]),
            (fw * (RF_all[0] - T_rp) + bw * (T_rp_b - T_rp)) / (rho * P["ret_pipe"]["V"]),
        )
        # one evaluation of what the expressions above share (|r|, r^2, ...): 4 % faster
        ode, alg_all = ca.cse([ode, ca.vertcat(*alg)])
        self._set_dae(x, z, p, ode, alg_all)
        self._header_flow_solver(s, p, alg_all[:n + 1])  # start: flows solved, streams at T0

    def start(self, inputs):
        """Algebraic start guess (``z``) for ``inputs``: header flows solved, streams at T0."""
        flows = self._header_flows(inputs)
        return np.concatenate([flows, np.full(self.nz - flows.size, T0)])


def agreement(components=(47, 99, 299), rtols=(1e-8, 1e-6), t_end=600.0, n_out=61):
    """Print the largest final-state difference to benchtwin's two-way ladder over every
    state (and over the radiators starved below 100 x M_FLOW_SMALL), with each model's
    own error against this model at rtol 1e-11: what integration error explains."""
    import benchtwin as bt
    grid = np.linspace(0.0, t_end, n_out)
    print(f"two-way ladder, {t_end:.0f} s: final states, benchtwin against the hand-written "
          "model (K)")
    for comp in components:
        n = branches_for(comp)
        hw, system = LadderTwoWayDAE(n), None
        fine = hw.final(hw.simulate(grid, LADDER_INPUTS, 1e-11, 1e-11))
        for rtol in rtols:
            ref = hw.final(hw.simulate(grid, LADDER_INPUTS, rtol, rtol))
            system = system or cooling_ladder(n)
            res = bt.simulate(system, t_end, t=grid, inputs=LADDER_INPUTS, rtol=rtol, atol=rtol)
            diff = {k: abs(res.final(k) - v) for k, v in ref.items()}
            worst = max(diff, key=diff.get)
            starved = [f"rad{i}.T" for i in range(n) if res.final(f"rad{i}.m_flow") < 100 * EPS_M]
            print(f"  {4 * n + 7:>5} components, rtol {rtol:.0e}: every state {diff[worst]:.1e} "
                  f"({worst}), {len(starved)} starved radiators "
                  f"{max((diff[k] for k in starved), default=0.0):.1e}; errors against rtol 1e-11:"
                  f" hand-written {max(abs(ref[k] - fine[k]) for k in ref):.1e}, benchtwin "
                  f"{max(abs(res.final(k) - fine[k]) for k in ref):.1e}", flush=True)


if __name__ == "__main__":
    import sys
    agreement([int(c) for c in sys.argv[1].split(",")] if len(sys.argv) > 1 else (47, 99, 299))
