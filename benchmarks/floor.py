"""What the hand-written ladder floors share: IDAS over a grid, the inputs as parameters,
final states by benchtwin path, and the header-flow start of the loop-form floors.

Each floor writes its own equations (``handwritten.LadderDAE``,
``handwritten_loop.LadderLoopDAE``, ``handwritten_two_way.LadderTwoWayDAE``); that
they are written independently is what makes their agreement with benchtwin and with
each other a check. Only the plumbing around the equations lives here.
"""

import casadi as ca
import numpy as np

from ladder import LADDER, LADDER_INPUTS, T0, final_states

# the sparse solver benchtwin's IDAS uses, and its error test (states only): the floors
# run with benchtwin's integrator settings (the error test changes none of their steps)
from benchtwin.solver.compile import LINEAR_SOLVER, error_test_options, state_tolerance_scale


def ladder_states(n):
    """The state symbols of a ladder with ``n`` branches, in :func:`ladder.final_states`'
    order: ``(x, T_block, T_j, T_seg, T_rad, T_byp, T_rp)`` (K)."""
    T_block, T_j, T_byp, T_rp = (ca.SX.sym(k) for k in ("T_block", "T_j", "T_byp", "T_rp"))
    T_seg, T_rad = ca.SX.sym("T_seg", n), ca.SX.sym("T_rad", n)
    return ca.vertcat(T_block, T_j, T_seg, T_rad, T_byp, T_rp), \
        T_block, T_j, T_seg, T_rad, T_byp, T_rp


def radiator_heat(r, T_in, m_air, rd, cp, eps_m, cp_air):
    """Heat (W) the radiators take from coolant flows ``r`` (kg/s) entering at ``T_in`` (K)
    into air at the ladder's T0: effectiveness-NTU of the unmixed cross-flow, both
    capacity rates regularized as ``cp sqrt(m^2 + eps_m^2)`` (the library's radiator;
    ``rd`` its parameters, ``cp_air`` the air's heat capacity where ``rd`` has none).
    The two loop-form floors share it; LadderDAE writes its own, so that the loop floor's
    agreement with it stays a check."""
    C_c = cp * ca.sqrt(r * r + eps_m ** 2)
    C_a = rd.get("cp_air", cp_air) * ca.sqrt(m_air * m_air + eps_m ** 2)
    C_min, C_max = ca.fmin(C_c, C_a), ca.fmax(C_c, C_a)
    NTU, Cr = rd["UA"] / C_min, C_min / C_max
    eff = -ca.expm1(NTU ** 0.22 / Cr * ca.expm1(-Cr * NTU ** 0.78))
    return eff * C_min * (T_in - T0)                  # air enters at T0


class LadderFloor:
    """Base of a hand-written ladder: a subclass sets ``self.n``, ``self.dae`` (a CasADi
    DAE dict with ``p = [heat (W), pump speed (rpm), air mass flow (kg/s)]``), ``self.x0``
    and ``self.z0`` (the start for :data:`ladder.LADDER_INPUTS`), and may override
    :meth:`start` for other inputs."""

    #: name of the CasADi integrators (shows in IDAS's messages)
    integrator_name = "ladder"

    def integrator(self, grid, rtol, atol):
        """IDAS over ``grid`` (s), cached by grid and tolerances; ``calc_ic`` makes the
        algebraic start consistent."""
        cache = self.__dict__.setdefault("_cache", {})
        key = (tuple(grid), rtol, atol)
        if key not in cache:
            # benchtwin's error test: the states' RMS (see state_tolerance_scale)
            k = state_tolerance_scale(self.nx, self.nz)
            opts = {"reltol": rtol * k, "abstol": atol * k, "max_num_steps": 100000,
                    "linear_solver": LINEAR_SOLVER, "calc_ic": True, **error_test_options()}
            cache[key] = ca.integrator(self.integrator_name, "idas", self.dae, grid[0],
                                       list(grid[1:]), opts)
        return cache[key]

    @staticmethod
    def parameters(inputs):
        """``p`` of the DAE for ``inputs`` (as :data:`ladder.LADDER_INPUTS`)."""
        return [inputs["heat"], inputs["pump_speed"], inputs["air_mass_flow"]]

    def start(self, inputs):
        """Algebraic start guess for ``inputs``; the base keeps ``z0``."""
        return self.z0

    def simulate(self, grid, inputs, rtol, atol):
        """States on ``grid`` (array nx by len(grid)-1); ``inputs`` as LADDER_INPUTS."""
        same = all(inputs[k] == LADDER_INPUTS[k] for k in LADDER_INPUTS)
        z0 = self.z0 if same else self.start(inputs)
        F = self.integrator(grid, rtol, atol)
        return np.array(F(x0=self.x0, z0=z0, p=self.parameters(inputs))["xf"])

    def final(self, xf):
        """Final values by benchtwin path, for comparison."""
        return final_states(xf[:, -1], self.n)

    def _set_dae(self, x, z, p, ode, alg):
        """The DAE dict, its sizes, and every state starting at the ladder's T0."""
        self.dae = {"x": x, "z": z, "p": p, "ode": ode, "alg": alg}
        self.nx, self.nz = x.numel(), z.numel()
        self.x0 = np.full(self.nx, T0)

    # -- loop form: the n + 1 header flows are the hydraulic unknowns -------------------
    def _header_flow_solver(self, s, p, loop_residuals):
        """Newton on the loop equations ``loop_residuals`` (symbols ``s``, the header flows,
        and ``p``: they depend on the flows and the pump speed only), started from a flow
        falling linearly along the header; then ``z0`` for :data:`ladder.LADDER_INPUTS`."""
        network = ca.Function("network", [s, p], [loop_residuals])
        self._network = ca.rootfinder("network", "newton", network, {
            "linear_solver": LINEAR_SOLVER, "abstol": 1e-9, "max_iter": 100})
        m_guess = 2e-3 * LADDER["medium"].rho0  # kg/s, 2 L/s
        self._s_guess = np.linspace(m_guess, m_guess / self.n, self.n + 1)
        self.z0 = self.start(LADDER_INPUTS)

    def _header_flows(self, inputs):
        """The n + 1 header flows (kg/s) that solve the loop equations for ``inputs``."""
        return np.array(self._network(self._s_guess, self.parameters(inputs))).ravel()
