"""Pipes and hoses: friction, elevation, optional fluid inertia, volume and heat loss."""

import math

from ...components import der
from ...errors import ModelDefinitionError
from .friction import darcy_weisbach_dp
from .interfaces import V_FLOW_SMALL, PartialTwoPort, PartialVolumeTwoPort
from .interfaces import heat_port as declare_heat_port
from .interfaces import quadratic_loss
from .media import WATER_GLYCOL

G_N = 9.81  # m/s2, as in the cooling benchmark


class _PipeLaw:
    """Momentum law shared by the pipe with and without a volume."""

    def _declare_law(self, K, L, D, roughness, dz, inertia, V_flow_small):
        if K is None and (L is None or D is None):
            raise ModelDefinitionError(
                f"{self.name}: give either K (dp = K Q|Q|) or the geometry L and D "
                "(Darcy-Weisbach)", hint="e.g. Pipe('hose', K=5e9) or Pipe('hose', L=1.2, D=0.025)")
        if inertia and (L is None or D is None):
            raise ModelDefinitionError(f"{self.name}: fluid inertia needs the length L and diameter D",
                                       hint="pass L= and D= (m) with inertia=True")
        self.use_K = K is not None
        if self.use_K:
            self.K = self.parameter("K", K, unit="Pa.s2/m6", min=0.0, max=1e16,
                                    description="quadratic loss coefficient, dp = K Q|Q|")
        if L is not None:
            self.L = self.parameter("L", L, unit="m", min=1e-6, max=1e5, description="length")
            self.D = self.parameter("D", D, unit="m", min=1e-5, max=10.0,
                                    description="inner diameter")
        if not self.use_K:
            self.roughness = self.parameter("roughness", roughness, unit="m", min=0.0, max=0.1,
                                            description="absolute wall roughness")
        self.dz = self.parameter("dz", dz, unit="m", min=-1e4, max=1e4,
                                 description="height of port_b above port_a")
        self.inertia = bool(inertia)
        self.V_flow_small = float(V_flow_small)
        self.V_flow = self.variable("V_flow", unit="m3/s", nominal=1e-3,
                                    description="volume flow from port_a to port_b")

    def _law(self, T):
        md = self.medium
        rho = md.rho(T)
        if self.use_K:
            dp_f = quadratic_loss(self.K, self.V_flow, self.V_flow_small)
        else:
            dp_f = darcy_weisbach_dp(self.V_flow, self.D, self.L, self.roughness, rho, md.mu(T))
        # momentum balance: friction, gravity and (optionally) acceleration
        rhs = dp_f + rho * G_N * self.dz
        if self.inertia:
            rhs = rhs + self.L / (math.pi * self.D ** 2 / 4.0) * der(self.m_flow)
        return [self.V_flow == self.m_flow / rho, self.dp == rhs]


class Pipe(PartialVolumeTwoPort, _PipeLaw):
    """Pipe or hose holding a well-mixed coolant volume.

    Equations (Q = V_flow in m3/s, positive from a to b)::

        p_a - p_b = dp_friction(Q) + rho g dz [+ L/A der(m_flow)]
        dp_friction = K Q sqrt(Q^2 + Q_small^2)              (K given)
                    = f(Re, eps/D) (L/D) rho v|v|/2            (L, D given)
        rho V cp der(T) = sum max(m_i, 0) (h_in_i - h) + Q_wall
        Q_wall = UA (heat_port.T - T)     (heat_port with UA)
               = heat_port.Q_flow, heat_port.T = T   (heat_port, UA=None)

    Parameters
    ----------
    name : str
    V : float, m3, (0, 10]
        Coolant volume (use :class:`Hose` for a part without one).
    K : float, Pa s2/m6, [0, 1e16], optional
        Quadratic loss coefficient; otherwise give ``L`` and ``D``.
    L, D : float, m
        Length (1e-6 to 1e5) and inner diameter (1e-5 to 10): Darcy-Weisbach
        friction (:mod:`.friction`) when ``K`` is None; needed for inertia.
    roughness : float, m, [0, 0.1]
        Absolute wall roughness (default 1.5e-6, drawn tube).
    dz : float, m
        Height of port_b above port_a.
    inertia : bool
        Include the fluid's inertia ``L/A der(m_flow)`` (m_flow becomes a state).
    heat_port : bool
        Add a THERMAL port ``heat_port`` for heat into the coolant.
    UA : float, W/K, >= 0, optional
        Wall conductance between ``heat_port`` and the coolant; None puts
        the port at the coolant temperature.
    medium : Medium
    T_start : float, K
    allow_flow_reversal : bool
        False: the flow only goes from port_a to port_b (exact upwinding, flow
        bounds checked on results; see :class:`.interfaces.PartialTwoPort`).
    """

    def __init__(self, name, *, V, K=None, L=None, D=None, roughness=1.5e-6, dz=0.0,
                 inertia=False, heat_port=False, UA=None, medium=WATER_GLYCOL,
                 T_start=293.15, m_flow_start=0.0, V_flow_small=V_FLOW_SMALL,
                 allow_flow_reversal=True):
        PartialVolumeTwoPort.__init__(self, name, medium, V, T_start, allow_flow_reversal)
        self._declare_law(K, L, D, roughness, dz, inertia, V_flow_small)
        if inertia:
            self.variables["m_flow"].start = float(m_flow_start)
        if UA is not None and not heat_port:
            raise ModelDefinitionError(f"{name}: UA is given but heat_port is False",
                                       hint="pass heat_port=True to exchange heat through UA")
        self.has_heat_port = bool(heat_port)
        if heat_port:
            self.heat_port = declare_heat_port(self)
            self.UA = None if UA is None else self.parameter(
                "UA", UA, unit="W/K", min=0.0, max=1e8, description="wall conductance")

    def equations(self):
        eqs = PartialTwoPort.equations(self) + self._law(self.T)
        Q = 0.0
        if self.has_heat_port:
            if self.UA is None:
                eqs.append(self.heat_port.T == self.T)
            else:
                eqs.append(self.heat_port.Q_flow == self.UA * (self.heat_port.T - self.T))
            Q = self.heat_port.Q_flow
        return eqs + self.energy_balance(Q)


class Hose(PartialTwoPort, _PipeLaw):
    """Pipe without a coolant volume: friction, elevation, inertia; enthalpy passes through.

    Same momentum law and parameters as :class:`Pipe` (without ``V``,
    ``heat_port``, ``UA``; with ``allow_flow_reversal``); the fluid leaves
    with the enthalpy it came in with.
    """

    def __init__(self, name, *, K=None, L=None, D=None, roughness=1.5e-6, dz=0.0,
                 inertia=False, medium=WATER_GLYCOL, V_flow_small=V_FLOW_SMALL,
                 allow_flow_reversal=True):
        PartialTwoPort.__init__(self, name, medium, allow_flow_reversal)
        self._declare_law(K, L, D, roughness, dz, inertia, V_flow_small)

    def equations(self):
        T_in = None if self.medium.constant else self.medium.T(self.inlet_h())
        return PartialTwoPort.equations(self) + self._law(T_in) + self.isenthalpic()
