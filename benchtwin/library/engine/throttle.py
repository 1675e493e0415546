"""Restrictions in the gas path: a fixed orifice and the throttle valve.

Both pass the gas isenthalpically (no storage) with the compressible
orifice law of :func:`.valves.orifice_mass_flow`, choked or not; the
upstream temperature is recovered from the arriving stream enthalpy.
"""

import math

import casadi as ca

from ...components import GAS, Component
from .gas import AIR
from .valves import orifice_mass_flow


class PartialRestriction(Component):
    """Two GAS ports and the orifice law; leaves give ``area()`` (effective, m2).

    ``m_flow`` (kg/s) is positive from a to b.
    """

    partial = True

    def __init__(self, name, gas=AIR):
        super().__init__(name)
        self.gas = gas
        self.port_a = self.port("port_a", GAS)
        self.port_b = self.port("port_b", GAS)
        self.m_flow = self.variable("m_flow", unit="kg/s", nominal=0.01,
                                    description="mass flow from a to b")

    def equations(self):
        g = self.gas
        h_a, h_b = self.instream(self.port_a.h_outflow), self.instream(self.port_b.h_outflow)
        T_a, T_b = g.T_from_h(h_a), g.T_from_h(h_b)
        m = orifice_mass_flow(self.area(), (self.port_a.p, T_a, g.R, g.gamma(T_a)),
                              (self.port_b.p, T_b, g.R, g.gamma(T_b)))
        return [
            self.m_flow == m,
            # mass balance (no storage)
            self.port_a.m_flow == self.m_flow,
            self.port_b.m_flow == -self.m_flow,
            # isenthalpic, composition unchanged
            self.port_a.h_outflow == h_b,
            self.port_b.h_outflow == h_a,
            self.port_a.X_outflow == self.instream(self.port_b.X_outflow),
            self.port_b.X_outflow == self.instream(self.port_a.X_outflow),
        ]


class Orifice(PartialRestriction):
    """Fixed restriction of effective area ``CdA`` (m2) between ``port_a`` and ``port_b``."""

    def __init__(self, name, *, CdA, gas=AIR):
        super().__init__(name, gas)
        self.CdA = self.parameter("CdA", CdA, unit="m2", min=0.0, description="effective area")

    def area(self):
        return self.CdA


class Throttle(PartialRestriction):
    """Butterfly throttle driven by input ``position`` (0 closed .. 1 wide open).

    Plate area law ``A = pi D^2 / 4 (1 - cos(alpha) / cos(alpha_0))`` with the
    plate angle ``alpha = alpha_0 + position (90 deg - alpha_0)``; ``alpha_0``
    is the closed angle (the plate then seals but for ``A_leak``).

    Parameters
    ----------
    diameter : m
    Cd : discharge coefficient
    alpha_closed : deg, plate angle at position 0
    A_leak : m2, leakage area of the closed throttle
    """

    def __init__(self, name, *, diameter, Cd=0.8, alpha_closed=5.0, A_leak=1e-7, gas=AIR):
        super().__init__(name, gas)
        self.diameter = self.parameter("diameter", diameter, unit="m", min=1e-4)
        self.Cd = self.parameter("Cd", Cd, min=0.0, max=1.0)
        self.alpha_closed = self.parameter("alpha_closed", alpha_closed, unit="deg", min=0.0,
                                           max=89.0)
        self.A_leak = self.parameter("A_leak", A_leak, unit="m2", min=0.0)
        self.position = self.input("position", unit="1", start=1.0,
                                   description="throttle opening 0..1")

    def area(self):
        a0 = self.alpha_closed * math.pi / 180.0
        pos = ca.fmin(ca.fmax(self.position, 0.0), 1.0)
        alpha = a0 + pos * (math.pi / 2.0 - a0)
        plate = math.pi / 4.0 * self.diameter ** 2 * (1.0 - ca.cos(alpha) / ca.cos(a0))
        return self.Cd * plate + self.A_leak
