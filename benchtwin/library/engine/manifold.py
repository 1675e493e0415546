"""Filling-emptying volumes (intake and exhaust manifolds) and gas boundaries.

A manifold is one well-mixed adiabatic volume ``V`` with any number of GAS
ports (give each cylinder its own port: a port shared by several branches
mixes their streams at a node without volume, which couples the branches
into an algebraic loop). States: mass ``m``, internal energy ``U`` and
fuel-derived mass ``m_Z``::

    dm/dt   = sum m_k                                 (mass balance)
    dU/dt   = sum m_k h_k                             (energy balance, h_k upwind)
    dm_Z/dt = sum m_k X_k                             (fuel-derived mass)
    p V     = m R T,   U = m u(T)

with ``h_k, X_k`` the arriving stream values where gas flows in and the
volume's own where it flows out.
"""

import casadi as ca

from ...components import GAS, Component, der
from ...errors import ModelDefinitionError
from .gas import AIR


class Manifold(Component):
    """Filling-emptying volume.

    Parameters
    ----------
    V : float, m3, > 0
        Volume.
    n_ports : int, >= 1
        Number of GAS ports ``port_1 .. port_n`` (also in ``gas_ports``).
    gas : IdealGas
        Medium (``AIR`` for intake, ``BURNED`` for exhaust).
    p_start, T_start : Pa, K
        Initial state.
    Z_start : float
        Initial fuel-derived mass fraction.
    """

    def __init__(self, name, *, V, n_ports=2, gas=AIR, p_start=1.0e5, T_start=300.0,
                 Z_start=0.0):
        super().__init__(name)
        if int(n_ports) != n_ports or n_ports < 1:
            raise ModelDefinitionError(f"{name}: n_ports must be a positive integer, got {n_ports}",
                                       hint="one port per connected branch")
        self.gas = gas
        self.gas_ports = [self.port(f"port_{k + 1}", GAS) for k in range(int(n_ports))]
        self.Vol = self.parameter("V", V, unit="m3", min=1e-9, description="volume")
        m0 = p_start * V / (gas.R * T_start)
        self.m = self.variable("m", start=m0, unit="kg", nominal=m0, description="gas mass")
        self.U = self.variable("U", start=m0 * gas.u(T_start), unit="J", nominal=m0 * 2e5,
                               description="internal energy")
        self.m_Z = self.variable("m_Z", start=m0 * Z_start, unit="kg", nominal=max(m0 * 0.05, 1e-9),
                                 description="fuel-derived mass")
        self.p = self.variable("p", start=p_start, unit="Pa", nominal=1e5, description="pressure")
        self.T = self.variable("T", start=T_start, unit="K", nominal=300.0, description="temperature")

    def equations(self):
        g = self.gas
        h, Z = g.h(self.T), self.m_Z / self.m
        H = ca.SX(0)
        M = ca.SX(0)
        MZ = ca.SX(0)
        port_eqs = []
        for port in self.gas_ports:
            mf = port.m_flow
            m_in, m_out = ca.fmax(mf, 0.0), ca.fmin(mf, 0.0)
            M += mf
            H += m_in * self.instream(port.h_outflow) + m_out * h
            MZ += m_in * self.instream(port.X_outflow) + m_out * Z
            port_eqs += [port.p == self.p, port.h_outflow == h, port.X_outflow == Z]
        return port_eqs + [
            self.T == g.T_from_u(self.U / self.m),
            self.p * self.Vol == self.m * g.R * self.T,
            # mass balance
            der(self.m) == M,
            # energy balance
            der(self.U) == H,
            # fuel-derived mass
            der(self.m_Z) == MZ,
        ]


class GasBoundary(Component):
    """Infinite reservoir at fixed pressure ``p`` (Pa), temperature ``T`` (K), composition ``Z``."""

    def __init__(self, name, *, p, T, Z=0.0, gas=AIR):
        super().__init__(name)
        self.gas = gas
        self.port = self.port("port", GAS)
        self.p = self.parameter("p", p, unit="Pa", min=0.0)
        self.T = self.parameter("T", T, unit="K", min=1.0)
        self.Z = self.parameter("Z", Z, min=0.0, max=1.0, description="fuel-derived mass fraction")

    def equations(self):
        return [self.port.p == self.p, self.port.h_outflow == self.gas.h(self.T),
                self.port.X_outflow == self.Z]


class PrescribedGasBoundary(Component):
    """Reservoir at pressure and temperature from input signals ``p`` (Pa) and ``T`` (K)."""

    def __init__(self, name, *, Z=0.0, gas=AIR):
        super().__init__(name)
        self.gas = gas
        self.port = self.port("port", GAS)
        self.p = self.input("p", unit="Pa", start=1.0e5)
        self.T = self.input("T", unit="K", start=300.0)
        self.Z = self.parameter("Z", Z, min=0.0, max=1.0, description="fuel-derived mass fraction")

    def equations(self):
        return [self.port.p == self.p, self.port.h_outflow == self.gas.h(self.T),
                self.port.X_outflow == self.Z]
