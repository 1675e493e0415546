"""Mixture formation: fuel dosing into the intake air, air-fuel ratio.

An injector sits in the gas path without volume or pressure loss
(``port_a`` air side, ``port_b`` mixture side) and adds fuel vapour to the
gas leaving through ``port_b``::

    m_a + m_b + m_fuel = 0                                   (mass balance)
    X_b = (m_a+ X_a + m_fuel) / (m_a+ + m_fuel)              (fuel-derived fraction)
    h_b = h_a - m_fuel h_vap / (m_a+ + m_fuel)               (energy: evaporation cools)

with ``m_a+ = max(m_a, 0)`` the air arriving at ``port_a`` and ``X`` the
fuel-derived mass fraction of :mod:`.cylinder_physical`. Air-fuel ratio
``AFR = m_air / m_fuel`` and ``lambda = AFR / AFR_st`` are outputs.
Gas flowing back (b to a) passes unchanged.
"""

import casadi as ca

from ...components import GAS, Component

#: kg/s added to denominators so a standing engine gives no 0/0
EPS_FLOW = 1e-9


class PartialInjector(Component):
    """Ports, mixing and air-fuel ratio; leaves define the fuel flow ``m_fuel``."""

    partial = True

    def __init__(self, name, *, AFR_st=14.7, h_vap=0.0):
        super().__init__(name)
        self.port_a = self.port("port_a", GAS, description="air side")
        self.port_b = self.port("port_b", GAS, description="mixture side")
        self.AFR_st = self.parameter("AFR_st", AFR_st, min=1.0,
                                     description="stoichiometric air-fuel mass ratio")
        self.h_vap = self.parameter("h_vap", h_vap, unit="J/kg", min=0.0,
                                    description="heat of vaporization taken from the air")
        self.AFR = self.output("AFR", unit="1", start=14.7, description="air-fuel mass ratio")
        self.lambda_ = self.output("lambda_", unit="1", start=1.0, description="AFR / AFR_st")

    def mixing_equations(self, m_fuel):
        m_air_in = ca.fmax(self.port_a.m_flow, 0.0)
        h_a, X_a = self.instream(self.port_a.h_outflow), self.instream(self.port_a.X_outflow)
        total = m_air_in + m_fuel + EPS_FLOW
        air = m_air_in * (1.0 - X_a)
        return [
            # mass balance: fuel joins the flow leaving through port_b
            self.port_a.m_flow + self.port_b.m_flow + m_fuel == 0,
            self.port_a.p == self.port_b.p,
            self.port_b.X_outflow == (m_air_in * X_a + m_fuel) / total,
            # energy balance: the fuel takes its heat of vaporization from the air
            self.port_b.h_outflow == h_a - m_fuel * self.h_vap / total,
            self.port_a.h_outflow == self.instream(self.port_b.h_outflow),
            self.port_a.X_outflow == self.instream(self.port_b.X_outflow),
            self.AFR == air / (m_fuel + EPS_FLOW),
            self.lambda_ == self.AFR / self.AFR_st,
        ]


class FuelInjector(PartialInjector):
    """Fuel flow from the command input ``m_flow_fuel`` (kg/s, >= 0).

    Parameters
    ----------
    AFR_st : float
        Stoichiometric air-fuel ratio (14.7 for gasoline).
    h_vap : J/kg
        Heat of vaporization (about 3.5e5 for gasoline; 0: fuel enters as
        vapour at the air's enthalpy).
    """

    def __init__(self, name, *, AFR_st=14.7, h_vap=0.0):
        super().__init__(name, AFR_st=AFR_st, h_vap=h_vap)
        self.m_flow_fuel = self.input("m_flow_fuel", unit="kg/s", start=0.0,
                                      description="fuel command")

    def equations(self):
        return self.mixing_equations(ca.fmax(self.m_flow_fuel, 0.0))


class LambdaInjector(PartialInjector):
    """Fuel dosed to the air flowing through: ``m_fuel = m_air / (lambda_target AFR_st)``.

    The ideal lambda control of a bench: input ``lambda_target`` (> 0);
    output ``m_fuel`` (kg/s) is the resulting fuel flow.
    """

    def __init__(self, name, *, AFR_st=14.7, h_vap=0.0):
        super().__init__(name, AFR_st=AFR_st, h_vap=h_vap)
        self.lambda_target = self.input("lambda_target", unit="1", start=1.0)
        self.m_fuel = self.variable("m_fuel", unit="kg/s", nominal=1e-3, description="fuel flow")

    def equations(self):
        air = ca.fmax(self.port_a.m_flow, 0.0) * (1.0 - self.instream(self.port_a.X_outflow))
        return self.mixing_equations(self.m_fuel) + [
            self.m_fuel == air / (ca.fmax(self.lambda_target, 1e-3) * self.AFR_st)]
