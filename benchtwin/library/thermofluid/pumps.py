"""Centrifugal pumps: a head curve scaled by the affinity laws.

Head at speed ``n`` (rpm) and volume flow ``Q`` (m3/s), from the curve
measured at ``n0``::

    H(Q, n) = H0 (n/n0)^2 - a1 Q (n/n0) - kH Q sqrt(Q^2 + Q_small^2)     [m]

This is ``(n/n0)^2 H_n0(Q n0/n)`` for the curve ``H_n0(Q) = H0 - a1 Q - kH Q^2``
(affinity laws: flow ~ n, head ~ n^2, power ~ n^3). It stays defined at zero
speed (a quadratic resistance) and for reverse flow (head above H0). The
pump holds no coolant and adds no heat (``h_out = h_in``): its shaft work,
a few hundred watts against tens of kilowatts, is not put into the coolant.
"""

import math

import casadi as ca

from ...components import ROTATIONAL
from .interfaces import V_FLOW_SMALL, PartialTwoPort, smooth_abs
from .media import WATER_GLYCOL
from .pipes import G_N

RPM = 2.0 * math.pi / 60.0  # rad/s per rpm


class _PumpLaw(PartialTwoPort):
    """Head curve, hydraulic and shaft power; the leaf says where ``n`` comes from."""

    partial = True

    def __init__(self, name, *, H0, n0, kH, a1=0.0, eta=0.7, medium=WATER_GLYCOL,
                 V_flow_small=V_FLOW_SMALL, allow_flow_reversal=True, NPSH_r=0.0):
        super().__init__(name, medium, allow_flow_reversal)
        self.H0 = self.parameter("H0", H0, unit="m", min=0.0, max=1e4,
                                 description="shut-off head at n0")
        self.n0 = self.parameter("n0", n0, unit="rpm", min=1e-6, max=1e6,
                                 description="speed of the head curve")
        self.kH = self.parameter("kH", kH, unit="s2/m5", min=0.0, max=1e14,
                                 description="quadratic head-curve coefficient")
        self.a1 = self.parameter("a1", a1, unit="s/m2", min=0.0, max=1e10,
                                 description="linear head-curve coefficient")
        self.eta = self.parameter("eta", eta, unit="1", min=1e-3, max=1.0,
                                  description="efficiency, hydraulic power / shaft power")
        self.V_flow_small = float(V_flow_small)
        self.V_flow = self.variable("V_flow", unit="m3/s", nominal=1e-3,
                                    description="volume flow from port_a to port_b")
        self.head = self.variable("head", unit="m", nominal=10.0, description="head p_b - p_a")
        self.P_shaft = self.variable("P_shaft", unit="W", nominal=100.0,
                                     description="shaft power (hydraulic power / eta)")
        self.NPSH_margin = None
        if medium.boils:
            # with a boiling line the suction side can cavitate: NPSH available minus
            # required, bounded by 0 so that a run where the pump cavitates warns
            self.NPSH_r = self.parameter("NPSH_r", NPSH_r, unit="m", min=0.0, max=1e3,
                                         description="net positive suction head required")
            self.NPSH_margin = self.variable(
                "NPSH_margin", start=5.0, unit="m", nominal=1.0, min=0.0,
                description="net positive suction head available minus required: (suction "
                            "pressure - vapour pressure) / (rho g) - NPSH_r (below 0 the "
                            "pump cavitates, which the model does not resolve)")

    def speed_rpm(self):
        raise NotImplementedError

    def equations(self):
        md = self.medium
        rho = md.rho(None if md.constant_density else md.T(self.inlet_h()))
        Q, r = self.V_flow, self.speed_rpm() / self.n0
        eqs = PartialTwoPort.equations(self) + self.isenthalpic() + [
            self.V_flow == self.m_flow / rho,
            # head curve with affinity scaling
            self.head == self.H0 * r * r - self.a1 * Q * r
            - self.kH * Q * smooth_abs(Q, self.V_flow_small),
            -self.dp == rho * G_N * self.head,
            self.P_shaft * self.eta == -self.dp * Q,
        ]
        if self.NPSH_margin is not None:
            # the suction side is the lower pressure, whichever way the coolant flows
            suction = ca.fmin(self.port_a.p, self.port_b.p)
            eqs.append(self.NPSH_margin == (suction - md.p_sat(md.T(self.inlet_h())))
                       / (rho * G_N) - self.NPSH_r)
        return eqs


class Pump(_PumpLaw):
    """Pump whose speed is the input signal ``n`` (rpm).

    Parameters
    ----------
    H0 : float, m, [0, 1e4]
        Shut-off head at ``n0``.
    n0 : float, rpm, > 0
        Speed at which the curve is given.
    kH : float, s2/m5, [0, 1e14]
        Quadratic coefficient: ``H = H0 - kH Q^2`` at ``n0``.
    a1 : float, s/m2, [0, 1e10]
        Linear coefficient (default 0).
    eta : float, 1, [1e-3, 1]
        Efficiency (constant).
    medium : Medium
    allow_flow_reversal : bool
        False: flow only from port_a to port_b (see :class:`.interfaces.PartialTwoPort`).
    NPSH_r : float, m, [0, 1e3]
        Net positive suction head the pump requires (default 0: cavitation margin to the
        vapour pressure itself). Only with a medium that has a boiling line
        (``Medium(water_mole_fraction=...)``), which gives the pump ``NPSH_margin``.

    Variables: ``V_flow`` (m3/s), ``head`` (m), ``P_shaft`` (W), ``dp`` (Pa); with a
    boiling medium ``NPSH_margin`` (m): ``(p_suction - p_sat(T_in)) / (rho g) - NPSH_r``,
    bounded below by 0, so a run where the pump cavitates warns.
    """

    def __init__(self, name, **kw):
        super().__init__(name, **kw)
        self.n = self.input("n", unit="rpm", start=0.0, nominal=1000.0, description="pump speed")

    def speed_rpm(self):
        return self.n


class ShaftPump(_PumpLaw):
    """Pump driven through the ROTATIONAL port ``flange`` (e.g. by the crankshaft).

    Speed ``n = ratio w`` (w in rad/s, n in rpm after conversion); the pump
    loads the shaft with ``flange.tau = P_shaft w / (w^2 + w_small^2)``, which
    is ``P_shaft / w`` above ``w_small`` and vanishes smoothly at standstill.

    Parameters: as :class:`Pump`, plus ``ratio`` (pump speed / shaft speed,
    (0, 100], default 1) and ``w_small`` (rad/s, default 1e-3).
    """

    def __init__(self, name, *, ratio=1.0, w_small=1e-3, **kw):
        super().__init__(name, **kw)
        self.flange = self.port("flange", ROTATIONAL, description="drive shaft")
        self.ratio = self.parameter("ratio", ratio, unit="1", min=1e-6, max=100.0,
                                    description="pump speed / shaft speed")
        self.w_small = float(w_small)

    def speed_rpm(self):
        return self.ratio * self.flange.w / RPM

    def equations(self):
        w = self.flange.w
        return super().equations() + [
            # shaft power balance: P_shaft = tau w
            self.flange.tau == self.P_shaft * w / (w * w + self.w_small ** 2),
        ]
