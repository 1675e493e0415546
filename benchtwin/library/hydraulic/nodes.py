"""Network nodes: junctions that draw a demand, reservoirs and tanks that fix a head."""

import casadi as ca

from .interfaces import WATER, PartialNode, law_template


class Junction(PartialNode):
    """A node at elevation ``z`` (m) drawing ``demand`` (m3/s) out of the network.

    A negative demand is an inflow. The head ``H`` (m) is an unknown.
    """

    def __init__(self, name, *, z, demand=0.0, fluid=WATER, H_start=None):
        super().__init__(name, z=z, fluid=fluid, H_start=H_start)
        self.demand = self.parameter("demand", demand, unit="m3/s",
                                     description="water drawn from the network")

    def law(self, H, z, p, m_flow, demand):
        f = self.fluid
        return ca.vertcat(
            H - z - (p - f.p_ambient) / f.rho_g,  # head
            m_flow - f.rho * demand)              # mass balance: the demand leaves here

    def equations(self):
        args = (self.H, self.z, self.port.p, self.port.m_flow, self.demand)
        return [law_template(("junction", self.fluid), self.law, len(args))(*args)]


class Reservoir(PartialNode):
    """An infinite source or sink at a fixed ``head`` (m): the network's pressure reference.

    ``z`` (m, default ``head``) is the elevation the links' ``height_ab``
    refer to; the port pressure is ``p_ambient + rho g (head - z)``.
    """

    def __init__(self, name, *, head, z=None, fluid=WATER):
        z = head if z is None else z
        super().__init__(name, z=z, fluid=fluid, reference=True, H_start=head)
        self.head = self.parameter("head", head, unit="m", description="fixed head")

    def equations(self):
        return [self.head_equation(), self.H == self.head]


class Tank(PartialNode):
    """A storage tank seen at one instant: its water level fixes the head.

    Parameters
    ----------
    z : m, elevation of the bottom
    level : m, water level above the bottom (``H = z + level``)
    min_level, max_level : m, the levels at which the tank counts as empty
        or full (links that would drain an empty or fill a full tank close)
    diameter : m, for reports and volumes
    can_overflow : bool, a full tank spills instead of closing its inflows
    """

    def __init__(self, name, *, z, level, min_level=0.0, max_level=None, diameter=1.0,
                 can_overflow=False, fluid=WATER):
        super().__init__(name, z=z, fluid=fluid, reference=True, H_start=z + level)
        self.level = self.parameter("level", level, unit="m", min=0.0,
                                    description="water level above the bottom")
        self.min_level = float(min_level)
        self.max_level = float(level if max_level is None else max_level)
        self.diameter = float(diameter)
        self.can_overflow = bool(can_overflow)

    def equations(self):
        return [self.head_equation(), self.H == self.z + self.level]
