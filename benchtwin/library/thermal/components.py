"""Heat capacitor, conductor, fixed and prescribed temperatures and heat flows."""

from ...components import THERMAL, Component, der


class HeatCapacitor(Component):
    """Lumped thermal mass: ``C der(T) = port.Q_flow``.

    Parameters: ``C`` heat capacity (J/K, > 0), ``T_start`` (K).
    """

    def __init__(self, name, *, C, T_start=293.15):
        super().__init__(name)
        self.port = self.port("port", THERMAL)
        self.C = self.parameter("C", C, unit="J/K", min=1e-12, description="heat capacity")
        self.T = self.variable("T", start=T_start, unit="K", nominal=300.0,
                               description="temperature")

    def equations(self):
        return [
            self.port.T == self.T,
            # energy balance
            self.C * der(self.T) == self.port.Q_flow,
        ]


class ThermalConductor(Component):
    """Linear conduction: ``Q_flow = G (port_a.T - port_b.T)``, G in W/K (>= 0)."""

    def __init__(self, name, *, G):
        super().__init__(name)
        self.port_a = self.port("port_a", THERMAL)
        self.port_b = self.port("port_b", THERMAL)
        self.G = self.parameter("G", G, unit="W/K", min=0.0, description="thermal conductance")
        self.Q_flow = self.variable("Q_flow", unit="W", nominal=1e3,
                                    description="heat flow from a to b")

    def equations(self):
        return [
            self.port_a.Q_flow == self.Q_flow,
            self.port_b.Q_flow == -self.Q_flow,
            self.Q_flow == self.G * (self.port_a.T - self.port_b.T),
        ]


class FixedTemperature(Component):
    """Boundary at a constant temperature ``T`` (K)."""

    def __init__(self, name, *, T):
        super().__init__(name)
        self.port = self.port("port", THERMAL)
        self.T = self.parameter("T", T, unit="K", min=0.0)

    def equations(self):
        return [self.port.T == self.T]


class PrescribedTemperature(Component):
    """Boundary at the temperature given by input signal ``T`` (K)."""

    def __init__(self, name):
        super().__init__(name)
        self.port = self.port("port", THERMAL)
        self.T = self.input("T", unit="K", start=293.15)

    def equations(self):
        return [self.port.T == self.T]


class FixedHeatFlow(Component):
    """Constant heat flow ``Q_flow`` (W) into whatever ``port`` is connected to."""

    def __init__(self, name, *, Q_flow):
        super().__init__(name)
        self.port = self.port("port", THERMAL)
        self.Q_flow = self.parameter("Q_flow", Q_flow, unit="W")

    def equations(self):
        return [self.port.Q_flow == -self.Q_flow]


class PrescribedHeatFlow(Component):
    """Heat flow from input signal ``Q_flow`` (W) into whatever ``port`` is connected to."""

    def __init__(self, name):
        super().__init__(name)
        self.port = self.port("port", THERMAL)
        self.Q_flow = self.input("Q_flow", unit="W")

    def equations(self):
        return [self.port.Q_flow == -self.Q_flow]
