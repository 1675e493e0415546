"""Heat exchangers: radiator (effectiveness-NTU), engine water jacket, circuit-to-circuit."""

import casadi as ca

from ...components import THERMAL, THERMOFLUID, Component, der
from .interfaces import (M_FLOW_SMALL, V_FLOW_SMALL, PartialVolumeTwoPort, boiling_margin,
                         boiling_margin_equation, quadratic_loss, smooth_abs,
                         volume_energy_balance)
from .media import WATER_GLYCOL

CP_AIR = 1007.0  # J/(kg K), as in the cooling benchmark


def crossflow_unmixed_effectiveness(NTU, Cr):
    """Effectiveness of a cross-flow exchanger with both fluids unmixed.

    ``eps = 1 - exp((NTU^0.22 / Cr) (exp(-Cr NTU^0.78) - 1))`` (Incropera,
    Fundamentals of Heat and Mass Transfer, Table 11.3), written with
    ``expm1`` so that it keeps its precision as ``Cr -> 0`` (where it tends
    to ``1 - exp(-NTU)``).

    Examples
    --------
    >>> round(float(crossflow_unmixed_effectiveness(1.0, 1.0)), 4)
    0.4685
    """
    return -ca.expm1(NTU ** 0.22 / Cr * ca.expm1(-Cr * NTU ** 0.78))


class Radiator(PartialVolumeTwoPort):
    """Coolant-to-air radiator: cross-flow, both fluids unmixed, coolant volume ``V``.

    Inputs ``m_flow_air`` (kg/s) and ``T_air`` (K, air inlet); output
    ``Q_flow`` (W, heat given to the air)::

        C_c = cp |m_flow|, C_a = cp_air m_flow_air, C_min, C_max, Cr = C_min/C_max
        NTU = UA / C_min,  Q_flow = eps(NTU, Cr) C_min (T_in - T_air)
        rho V cp der(T) = sum max(m_i, 0)(h_in_i - h) - Q_flow
        p_a - p_b = K Q|Q|

    ``T_in`` is the temperature of the coolant entering (upwind, either
    direction); both capacity rates are rounded below ``m_flow_small`` so
    a stopped flow gives ``Q_flow -> 0`` smoothly.

    Parameters
    ----------
    UA : float, W/K, (0, 1e7]
        Overall conductance coolant to air.
    V : float, m3
        Coolant volume.
    K : float, Pa s2/m6, [0, 1e16]
        Coolant-side loss coefficient.
    cp_air : float, J/(kg K)
    medium : Medium
    T_start : float, K
    allow_flow_reversal : bool
        False: coolant only from port_a to port_b (exact upwinding; see
        :class:`.interfaces.PartialTwoPort`).
    """

    def __init__(self, name, *, UA, V, K, cp_air=CP_AIR, medium=WATER_GLYCOL,
                 T_start=293.15, V_flow_small=V_FLOW_SMALL, m_flow_small=M_FLOW_SMALL,
                 allow_flow_reversal=True):
        super().__init__(name, medium, V, T_start, allow_flow_reversal)
        self.UA = self.parameter("UA", UA, unit="W/K", min=1e-9, max=1e7,
                                 description="conductance coolant to air")
        self.K = self.parameter("K", K, unit="Pa.s2/m6", min=0.0, max=1e16,
                                description="coolant-side loss coefficient")
        self.cp_air = self.parameter("cp_air", cp_air, unit="J/(kg.K)", min=1.0, max=1e4)
        self.V_flow_small, self.m_flow_small = float(V_flow_small), float(m_flow_small)
        self.V_flow = self.variable("V_flow", unit="m3/s", nominal=1e-3)
        self.m_flow_air = self.input("m_flow_air", unit="kg/s", start=1.0, description="air flow")
        self.T_air = self.input("T_air", unit="K", start=298.15, nominal=300.0,
                                description="air inlet temperature")
        self.Q_flow = self.output("Q_flow", unit="W", nominal=1e4,
                                  description="heat given to the air")

    def equations(self):
        md = self.medium
        C_c = md.cp * smooth_abs(self.m_flow, self.m_flow_small)
        C_a = self.cp_air * smooth_abs(self.m_flow_air, self.m_flow_small)
        C_min, C_max = ca.fmin(C_c, C_a), ca.fmax(C_c, C_a)
        eps = crossflow_unmixed_effectiveness(self.UA / C_min, C_min / C_max)
        T_in = md.T(self.inlet_h())
        return PartialVolumeTwoPort.equations(self) + [
            self.V_flow == self.m_flow / md.rho(self.T),
            self.dp == quadratic_loss(self.K, self.V_flow, self.V_flow_small),
            self.Q_flow == eps * C_min * (T_in - self.T_air),
        ] + self.energy_balance(-self.Q_flow)


class EngineJacket(PartialVolumeTwoPort):
    """Engine water jacket: a coolant volume around a lumped metal block.

    The THERMAL port ``heat_port`` is the block (connect the combustion heat
    to it)::

        C_block der(T_block) = heat_port.Q_flow - Q_wall,   heat_port.T = T_block
        Q_wall = UA (T_block - T)
        rho V cp der(T) = sum max(m_i, 0)(h_in_i - h) + Q_wall
        p_a - p_b = K Q|Q|

    Parameters
    ----------
    V : float, m3
        Coolant volume in the jacket.
    K : float, Pa s2/m6, [0, 1e16]
    UA : float, W/K, [0, 1e7]
        Block-to-coolant conductance.
    C_block : float, J/K, (0, 1e9]
        Heat capacity of the block.
    T_start, T_block_start : float, K
    allow_flow_reversal : bool
        False: coolant only from port_a to port_b (see :class:`.interfaces.PartialTwoPort`).
    """

    def __init__(self, name, *, V, K, UA, C_block, medium=WATER_GLYCOL, T_start=293.15,
                 T_block_start=None, V_flow_small=V_FLOW_SMALL, allow_flow_reversal=True):
        super().__init__(name, medium, V, T_start, allow_flow_reversal)
        self.K = self.parameter("K", K, unit="Pa.s2/m6", min=0.0, max=1e16)
        self.UA = self.parameter("UA", UA, unit="W/K", min=0.0, max=1e7,
                                 description="block-to-coolant conductance")
        self.C_block = self.parameter("C_block", C_block, unit="J/K", min=1e-9, max=1e9,
                                      description="block heat capacity")
        self.V_flow_small = float(V_flow_small)
        self.heat_port = self.port("heat_port", THERMAL, description="the engine block")
        self.T_block = self.variable("T_block", unit="K", nominal=300.0,
                                     start=T_start if T_block_start is None else T_block_start,
                                     description="block temperature")
        self.V_flow = self.variable("V_flow", unit="m3/s", nominal=1e-3)
        self.Q_wall = self.variable("Q_wall", unit="W", nominal=1e4,
                                    description="heat from block to coolant")

    def equations(self):
        md = self.medium
        return PartialVolumeTwoPort.equations(self) + [
            self.V_flow == self.m_flow / md.rho(self.T),
            self.dp == quadratic_loss(self.K, self.V_flow, self.V_flow_small),
            self.heat_port.T == self.T_block,
            self.Q_wall == self.UA * (self.T_block - self.T),
            # energy balance of the block
            self.C_block * der(self.T_block) == self.heat_port.Q_flow - self.Q_wall,
        ] + self.energy_balance(self.Q_wall)


class HeatExchanger(Component):
    """Two coolant circuits exchanging heat through a wall: two well-mixed volumes.

    Circuit 1 flows ``port_a -> port_b``, circuit 2 ``port_c -> port_d``;
    the circuits are hydraulically separate (``circuits`` below), so each
    needs its own pressure reference::

        Q_flow = UA (T_1 - T_2)                        (from circuit 1 to 2)
        rho_1 V_1 cp_1 der(T_1) = sum max(m, 0)(h_in - h_1) - Q_flow
        rho_2 V_2 cp_2 der(T_2) = sum max(m, 0)(h_in - h_2) + Q_flow
        p_a - p_b = K_1 Q_1|Q_1|,  p_c - p_d = K_2 Q_2|Q_2|

    Parameters
    ----------
    UA : float, W/K, [0, 1e8]
    V_1, V_2 : float, m3
    K_1, K_2 : float, Pa s2/m6, [0, 1e16]
    medium_1, medium_2 : Medium
    T_start_1, T_start_2 : float, K
    """

    def __init__(self, name, *, UA, V_1, V_2, K_1, K_2, medium_1=WATER_GLYCOL,
                 medium_2=WATER_GLYCOL, T_start_1=293.15, T_start_2=293.15,
                 V_flow_small=V_FLOW_SMALL):
        super().__init__(name)
        self.media = (medium_1, medium_2)
        self.V_flow_small = float(V_flow_small)
        self.port_a = self.port("port_a", THERMOFLUID, description="circuit 1 inlet")
        self.port_b = self.port("port_b", THERMOFLUID, description="circuit 1 outlet")
        self.port_c = self.port("port_c", THERMOFLUID, description="circuit 2 inlet")
        self.port_d = self.port("port_d", THERMOFLUID, description="circuit 2 outlet")
        self.circuits = [["port_a", "port_b"], ["port_c", "port_d"]]
        self.UA = self.parameter("UA", UA, unit="W/K", min=0.0, max=1e8)
        self.V_1 = self.parameter("V_1", V_1, unit="m3", min=1e-12, max=10.0)
        self.V_2 = self.parameter("V_2", V_2, unit="m3", min=1e-12, max=10.0)
        self.K_1 = self.parameter("K_1", K_1, unit="Pa.s2/m6", min=0.0, max=1e16)
        self.K_2 = self.parameter("K_2", K_2, unit="Pa.s2/m6", min=0.0, max=1e16)
        self.T_1 = self.variable("T_1", start=T_start_1, unit="K", nominal=300.0)
        self.T_2 = self.variable("T_2", start=T_start_2, unit="K", nominal=300.0)
        self.m_flow_1 = self.variable("m_flow_1", unit="kg/s", description="a -> b")
        self.m_flow_2 = self.variable("m_flow_2", unit="kg/s", description="c -> d")
        self.Q_flow = self.variable("Q_flow", unit="W", nominal=1e3,
                                    description="heat from circuit 1 to circuit 2")
        self.boiling_margin_1 = boiling_margin(self, medium_1, "_1")
        self.boiling_margin_2 = boiling_margin(self, medium_2, "_2")

    def _side(self, md, a, b, m, V, K, T, Q, margin):
        rho = md.rho(T)
        rhs = volume_energy_balance(md, rho * V, T, [
            (a.m_flow, self.instream(a.h_outflow)), (b.m_flow, self.instream(b.h_outflow))], Q)
        return [
            m == a.m_flow,
            a.m_flow + b.m_flow == 0,
            a.p - b.p == quadratic_loss(K, m / rho, self.V_flow_small),
            a.h_outflow == md.h(T), b.h_outflow == md.h(T),
            rho * V * md.cp * der(T) == rhs,
        ] + boiling_margin_equation(margin, md, T, ca.fmin(a.p, b.p))

    def equations(self):
        m1, m2 = self.media
        return [self.Q_flow == self.UA * (self.T_1 - self.T_2)] + \
            self._side(m1, self.port_a, self.port_b, self.m_flow_1, self.V_1, self.K_1,
                       self.T_1, -self.Q_flow, self.boiling_margin_1) + \
            self._side(m2, self.port_c, self.port_d, self.m_flow_2, self.V_2, self.K_2,
                       self.T_2, self.Q_flow, self.boiling_margin_2)
