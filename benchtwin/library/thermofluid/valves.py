"""Valves: a throttle driven by a signal, a smooth check valve, a wax thermostat."""

import casadi as ca

from ...components import THERMOFLUID, Component, der
from ...errors import ModelDefinitionError
from .interfaces import V_FLOW_SMALL, PartialTwoPort, positive_part, quadratic_loss
from .media import WATER_GLYCOL


def effective_opening(y, leakage):
    """Opening clipped to [0, 1] and floored at ``leakage`` (a shut valve still leaks)."""
    return leakage + (1.0 - leakage) * ca.fmin(ca.fmax(y, 0.0), 1.0)


def smoothstep(x):
    """``3x^2 - 2x^3`` on [0, 1], 0 below, 1 above: a C1 opening curve."""
    x = ca.fmin(ca.fmax(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


class Valve(PartialTwoPort):
    """Throttle valve with opening signal ``y`` (1: fully open).

    ``dp y_eff^2 = K Q sqrt(Q^2 + Q_small^2)``, ``y_eff = leakage + (1 - leakage) y``:
    the flow coefficient is linear in the opening; fully open ``dp = K Q|Q|``.

    Parameters
    ----------
    K : float, Pa s2/m6, (0, 1e16]
        Loss coefficient when fully open.
    leakage : float, 1, (0, 1)
        Relative flow coefficient when shut (default 1e-4), so that a shut
        valve still fixes its pressure drop.
    medium : Medium
    """

    def __init__(self, name, *, K, leakage=1e-4, medium=WATER_GLYCOL, V_flow_small=V_FLOW_SMALL):
        super().__init__(name, medium)
        self.K = self.parameter("K", K, unit="Pa.s2/m6", min=1e-12, max=1e16,
                                description="loss coefficient fully open")
        self.leakage = self.parameter("leakage", leakage, unit="1", min=1e-12, max=0.999,
                                      description="relative flow coefficient when shut")
        self.V_flow_small = float(V_flow_small)
        self.V_flow = self.variable("V_flow", unit="m3/s", nominal=1e-3)
        self.y = self.input("y", unit="1", start=1.0, description="opening, 0 shut to 1 open")

    def equations(self):
        y = effective_opening(self.y, self.leakage)
        return PartialTwoPort.equations(self) + self.isenthalpic() + [
            self.V_flow == self.m_flow / self.medium.rho(),
            self.dp * y * y == quadratic_loss(self.K, self.V_flow, self.V_flow_small),
        ]


class CheckValve(PartialTwoPort):
    """Non-return valve, smooth: open for forward pressure, shut (leaking) for reverse.

    The flow is a monotone, continuously differentiable function of ``dp``::

        Q = s(dp / dp_crack) dp / sqrt(K sqrt(dp^2 + dp_small^2)) + G_leak dp
        s(x) = 3x^2 - 2x^3 on [0, 1], 0 below, 1 above

    so below ``dp = 0`` only the leakage ``G_leak dp`` flows, above
    ``dp_crack`` the valve is a quadratic loss ``dp = K Q|Q|``, and it
    opens gradually in between. (An event-switched valve stalls the event
    locator at the sqrt-shaped flow zero of a pump-driven circuit; the
    smooth law needs no events.)

    Parameters
    ----------
    K : float, Pa s2/m6, (0, 1e16]
        Loss coefficient when open.
    dp_crack : float, Pa, (0, 1e7]
        Pressure difference at which it is fully open (default 1000 Pa).
    G_leak : float, m3/(s Pa), [0, 1e-3]
        Leakage conductance (default 1e-12).
    """

    def __init__(self, name, *, K, dp_crack=1e3, G_leak=1e-12, medium=WATER_GLYCOL,
                 dp_small=1.0):
        super().__init__(name, medium)
        self.K = self.parameter("K", K, unit="Pa.s2/m6", min=1e-12, max=1e16)
        self.dp_crack = self.parameter("dp_crack", dp_crack, unit="Pa", min=1e-6, max=1e7,
                                       description="pressure difference fully open")
        self.G_leak = self.parameter("G_leak", G_leak, unit="m3/(s.Pa)", min=0.0, max=1e-3,
                                     description="leakage conductance when shut")
        self.dp_small = float(dp_small)
        self.V_flow = self.variable("V_flow", unit="m3/s", nominal=1e-3)
        self.opening = self.variable("opening", unit="1", start=1.0,
                                     description="0 shut to 1 fully open")

    def equations(self):
        dp = self.dp
        q_open = dp / ca.sqrt(self.K * ca.sqrt(dp * dp + self.dp_small ** 2))
        return PartialTwoPort.equations(self) + self.isenthalpic() + [
            self.V_flow == self.m_flow / self.medium.rho(),
            self.opening == smoothstep(dp / self.dp_crack),
            self.V_flow == self.opening * q_open + self.G_leak * dp,
        ]


class Thermostat(Component):
    """Wax-element thermostat splitting the flow from ``port_a`` into radiator and bypass.

    The wax follows the coolant arriving at ``port_a`` with a first-order
    lag, and its temperature sets the radiator-path opening::

        tau der(T_wax) = T_in - T_wax
        y = s((T_wax - T_open) / (T_full - T_open)),  s(x) = 3x^2 - 2x^3 on [0, 1]
        p_a - p_b = K_radiator Q_b|Q_b| / y_b^2,  y_b = leak + (1 - leak) y
        p_a - p_c = K_bypass   Q_c|Q_c| / y_c^2,  y_c = leak + (1 - leak)(1 - y)

    with ``Q_b``, ``Q_c`` the flows out through ``port_b`` (radiator) and
    ``port_c`` (bypass). Inside it is an ideal junction (no volume).

    Parameters
    ----------
    T_open, T_full : float, K
        Start of opening and fully open (``T_open < T_full``).
    tau : float, s, (0, 1e4]
        Time constant of the wax element.
    K_radiator, K_bypass : float, Pa s2/m6, (0, 1e16]
        Loss coefficients of each path fully open.
    leakage : float, 1, (0, 1)
        Relative opening of a shut path (default 1e-3).
    """

    def __init__(self, name, *, T_open=355.15, T_full=368.15, tau=20.0, K_radiator=1e9,
                 K_bypass=1e9, leakage=1e-3, medium=WATER_GLYCOL, T_start=293.15,
                 V_flow_small=V_FLOW_SMALL):
        super().__init__(name)
        if not T_full > T_open:
            raise ModelDefinitionError(
                f"{name}: T_full ({T_full} K) must be above T_open ({T_open} K)",
                hint="the thermostat opens between T_open and T_full")
        self.medium = medium
        self.V_flow_small = float(V_flow_small)
        self.port_a = self.port("port_a", THERMOFLUID, description="inlet from the engine")
        self.port_b = self.port("port_b", THERMOFLUID, description="to the radiator")
        self.port_c = self.port("port_c", THERMOFLUID, description="to the bypass")
        self.T_open = self.parameter("T_open", T_open, unit="K", min=200.0, max=500.0)
        self.T_full = self.parameter("T_full", T_full, unit="K", min=200.0, max=500.0)
        self.tau = self.parameter("tau", tau, unit="s", min=1e-6, max=1e4,
                                  description="wax element time constant")
        self.K_radiator = self.parameter("K_radiator", K_radiator, unit="Pa.s2/m6", min=1e-12,
                                         max=1e16)
        self.K_bypass = self.parameter("K_bypass", K_bypass, unit="Pa.s2/m6", min=1e-12,
                                       max=1e16)
        self.leakage = self.parameter("leakage", leakage, unit="1", min=1e-12, max=0.999)
        self.T_wax = self.variable("T_wax", start=T_start, unit="K", nominal=300.0,
                                   description="wax element temperature")
        self.y = self.variable("y", start=0.0, unit="1", description="radiator-path opening")

    def equations(self):
        md = self.medium
        a, b, c = self.port_a, self.port_b, self.port_c
        rho = md.rho()
        Qb, Qc = -b.m_flow / rho, -c.m_flow / rho
        yb = effective_opening(self.y, self.leakage)
        yc = effective_opening(1.0 - self.y, self.leakage)
        ins = {p: self.instream(p.h_outflow) for p in (a, b, c)}
        w = {p: positive_part(p.m_flow) for p in (a, b, c)}

        def mix(out):  # ideal junction: what leaves through `out` is the mix of the rest
            rest = [p for p in (a, b, c) if p is not out]
            return sum(w[p] * ins[p] for p in rest) / sum(w[p] for p in rest)

        T_in = md.T(ins[a])
        return [
            # mass balance
            a.m_flow + b.m_flow + c.m_flow == 0,
            (a.p - b.p) * yb * yb == quadratic_loss(self.K_radiator, Qb, self.V_flow_small),
            (a.p - c.p) * yc * yc == quadratic_loss(self.K_bypass, Qc, self.V_flow_small),
            a.h_outflow == mix(a), b.h_outflow == mix(b), c.h_outflow == mix(c),
            # wax element: first-order lag, then the opening curve
            self.tau * der(self.T_wax) == T_in - self.T_wax,
            self.y == smoothstep((self.T_wax - self.T_open) / (self.T_full - self.T_open)),
        ]
