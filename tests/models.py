"""Tiny physical models for core tests (broken on purpose where a test needs it)."""

from benchtwin import HYDRAULIC, Component, der


class QuadraticPipe(Component):
    """dp = K m_flow |m_flow| (K in Pa s2/kg2)."""

    def __init__(self, name, *, K):
        super().__init__(name)
        self.port_a = self.port("port_a", HYDRAULIC)
        self.port_b = self.port("port_b", HYDRAULIC)
        self.K = self.parameter("K", K, unit="Pa.s2/kg2", min=0)
        self.m_flow = self.variable("m_flow", start=1.0, unit="kg/s")

    def equations(self):
        return [self.port_a.m_flow == self.m_flow,
                self.port_a.m_flow + self.port_b.m_flow == 0,
                self.port_a.p - self.port_b.p == self.K * self.m_flow * abs(self.m_flow)]


class PressureSource(Component):
    """Fixes p at its port: a pressure reference."""

    def __init__(self, name, *, p):
        super().__init__(name)
        self.port = self.port("port", HYDRAULIC, reference=True)
        self.p = self.parameter("p", p, unit="Pa")

    def equations(self):
        return [self.port.p == self.p]


class FlowSink(Component):
    """Draws a fixed mass flow out of the network (not a reference)."""

    def __init__(self, name, *, m_flow):
        super().__init__(name)
        self.port = self.port("port", HYDRAULIC)
        self.m = self.parameter("m", m_flow, unit="kg/s")

    def equations(self):
        return [self.port.m_flow == self.m]


class Tank(Component):
    """Open tank: level h (m) as state, p = p0 + rho g h at the bottom port."""

    def __init__(self, name, *, A, h0, reference=True):
        super().__init__(name)
        self.port = self.port("port", HYDRAULIC, reference=reference)
        self.A = self.parameter("A", A, unit="m2", min=0)
        self.h = self.variable("h", start=h0, unit="m")

    def equations(self):
        return [1000.0 * self.A * der(self.h) == self.port.m_flow,
                self.port.p == 1e5 + 1000.0 * 9.81 * self.h]


class FiniteEscape(Component):
    """der(x) = x^2 from x(0) = 1: x = 1 / (1 - t) leaves every bound at t = 1 s."""

    def __init__(self, name):
        super().__init__(name)
        self.x = self.variable("x", start=1.0)

    def equations(self):
        return [der(self.x) == self.x ** 2]


def rc_circuit(name="rc"):
    """The README's circuit: 10 J/K from 400 K through 2 W/K to 300 K (tau = 5 s)."""
    import benchtwin as bt
    from benchtwin.library.thermal import FixedTemperature, HeatCapacitor, ThermalConductor
    s = bt.Component(name)
    s.mass = HeatCapacitor("mass", C=10.0, T_start=400.0)
    s.wall = ThermalConductor("wall", G=2.0)
    s.ambient = FixedTemperature("ambient", T=300.0)
    bt.connect(s.mass.port, s.wall.port_a)
    bt.connect(s.wall.port_b, s.ambient.port)
    return s
