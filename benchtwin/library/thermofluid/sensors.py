"""Sensors: temperature at a node, volume flow through a branch."""

from ...components import THERMOFLUID, Component
from .interfaces import PartialTwoPort
from .media import WATER_GLYCOL


class TemperatureSensor(Component):
    """Temperature (K) of the fluid arriving at ``port``; draws no flow.

    Its ``h_outflow`` is what arrives, so it never changes the mixing at
    the node it is connected to.
    """

    def __init__(self, name, *, medium=WATER_GLYCOL):
        super().__init__(name)
        self.medium = medium
        self.port = self.port("port", THERMOFLUID)
        self.T = self.output("T", unit="K", start=293.15, nominal=300.0)

    def equations(self):
        h_in = self.instream(self.port.h_outflow)
        return [self.port.m_flow == 0,
                self.port.h_outflow == h_in,
                self.T == self.medium.T(h_in)]


class VolumeFlowSensor(PartialTwoPort):
    """Volume flow (m3/s) from ``port_a`` to ``port_b``; no pressure drop, no volume."""

    def __init__(self, name, *, medium=WATER_GLYCOL):
        super().__init__(name, medium)
        self.V_flow = self.output("V_flow", unit="m3/s", nominal=1e-3)

    def equations(self):
        return PartialTwoPort.equations(self) + self.isenthalpic() + [
            self.dp == 0, self.V_flow == self.m_flow / self.medium.rho()]
