"""Boundaries and sources: expansion tank, reservoir, mass-flow source, ambient, fans."""

import casadi as ca

from ...components import ROTATIONAL, THERMAL, THERMOFLUID, Component
from .interfaces import PartialTwoPort
from .media import WATER_GLYCOL
from .pumps import RPM


class ExpansionTank(Component):
    """The pressure reference of a closed circuit: ``port.p = p``, no flow in steady use.

    The port is declared ``reference=True``. The network itself makes the
    tank's flow zero (every branch flow enters one node and leaves another),
    and what it would return is what arrives (``h_outflow = instream``), so
    it never changes the mixing at its node.

    Parameters
    ----------
    p : float, Pa, (0, 1e8]
        Pressure at the connection point (default 1.5e5, a pressurized cap).
    """

    def __init__(self, name, *, p=1.5e5):
        super().__init__(name)
        self.port = self.port("port", THERMOFLUID, reference=True)
        self.p = self.parameter("p", p, unit="Pa", min=1e-3, max=1e8, description="pressure")

    def equations(self):
        return [self.port.p == self.p,
                self.port.h_outflow == self.instream(self.port.h_outflow)]


class Reservoir(Component):
    """Open boundary at fixed pressure ``p`` and temperature ``T`` (a pressure reference).

    Fluid leaving the reservoir has temperature ``T``; fluid entering it is
    taken away. MSL FluidHeatFlow calls this ``Ambient``.

    Parameters
    ----------
    p : float, Pa, [0, 1e8]
    T : float, K, (0, 1000]
    medium : Medium
    """

    def __init__(self, name, *, p, T, medium=WATER_GLYCOL):
        super().__init__(name)
        self.medium = medium
        self.port = self.port("port", THERMOFLUID, reference=True)
        self.p = self.parameter("p", p, unit="Pa", min=0.0, max=1e8)
        self.T = self.parameter("T", T, unit="K", min=1e-3, max=1000.0)
        self.T_port = self.variable("T_port", start=T, unit="K", nominal=300.0,
                                    description="temperature of the fluid arriving")

    def equations(self):
        return [self.port.p == self.p,
                self.port.h_outflow == self.medium.h(self.T),
                self.T_port == self.medium.T(self.instream(self.port.h_outflow))]


class MassFlowSource(PartialTwoPort):
    """Ideal flow source from ``port_a`` to ``port_b``: ``m_flow`` set, any pressure rise.

    With ``m_flow=None`` the flow is the input signal ``m_flow_set`` (kg/s);
    otherwise the parameter ``m_flow_fixed``. Enthalpy passes through.
    """

    def __init__(self, name, *, m_flow=None, medium=WATER_GLYCOL):
        super().__init__(name, medium)
        if m_flow is None:
            self.m_flow_set = self.input("m_flow_set", unit="kg/s", description="mass flow")
        else:
            self.m_flow_set = self.parameter("m_flow_fixed", m_flow, unit="kg/s",
                                             min=-1e4, max=1e4, description="mass flow")

    def equations(self):
        return PartialTwoPort.equations(self) + self.isenthalpic() + [
            self.m_flow == self.m_flow_set]


class Ambient(Component):
    """Surroundings at temperature ``T``: a THERMAL port and the output signal ``T_air``.

    Connect ``port`` to a part that loses heat (a hose's ``heat_port``), and
    ``T_air`` to a radiator's air inlet temperature.

    Parameters
    ----------
    T : float, K, (0, 1000]
    """

    def __init__(self, name, *, T=298.15):
        super().__init__(name)
        self.port = self.port("port", THERMAL)
        self.T = self.parameter("T", T, unit="K", min=1e-3, max=1000.0,
                                description="ambient temperature")
        self.T_air = self.output("T_air", unit="K", start=T, nominal=300.0)

    def equations(self):
        return [self.port.T == self.T, self.T_air == self.T]


class _FanLaw(Component):
    """Fan affinity laws; the leaf says where the speed comes from."""

    partial = True

    def __init__(self, name, *, m_flow_nominal, n_nominal, m_flow_ram=0.0, P_nominal=0.0):
        super().__init__(name)
        self.m_flow_nominal = self.parameter("m_flow_nominal", m_flow_nominal, unit="kg/s",
                                             min=1e-12, max=1e3)
        self.n_nominal = self.parameter("n_nominal", n_nominal, unit="rpm", min=1e-6, max=1e6)
        self.m_flow_ram = self.parameter("m_flow_ram", m_flow_ram, unit="kg/s", min=0.0, max=1e3)
        self.P_nominal = self.parameter("P_nominal", P_nominal, unit="W", min=0.0, max=1e6)
        self.m_flow = self.output("m_flow", unit="kg/s", description="air mass flow")
        self.P = self.output("P", unit="W", nominal=100.0, description="fan power")

    def speed_ratio(self):
        """``n / n_nominal`` (an expression)."""
        raise NotImplementedError


class Fan(_FanLaw):
    """Radiator fan: air flow proportional to speed (fan affinity law), power to its cube.

    ``m_flow = m_flow_ram + m_flow_nominal n / n_nominal``,
    ``P = P_nominal (n / n_nominal)^3``, the speed ``n`` (rpm) an input signal.

    Parameters
    ----------
    m_flow_nominal : float, kg/s, (0, 1e3]
    n_nominal : float, rpm, > 0
    m_flow_ram : float, kg/s, [0, 1e3]
        Air pushed through by vehicle speed (default 0).
    P_nominal : float, W, [0, 1e6]
    """

    def __init__(self, name, **kw):
        super().__init__(name, **kw)
        self.n = self.input("n", unit="rpm", nominal=1000.0, description="fan speed")

    def speed_ratio(self):
        return self.n / self.n_nominal

    def equations(self):
        r = self.speed_ratio()
        return [self.m_flow == self.m_flow_ram + self.m_flow_nominal * r,
                self.P == self.P_nominal * r * r * r]


class ShaftFan(_FanLaw):
    """Radiator fan on a shaft: the ROTATIONAL ``flange`` turns it (a motor, a belt).

    As :class:`Fan`, with ``n = w`` converted to rpm; the fan loads the shaft
    with ``flange.tau = (P_nominal / w_nominal) r |r|`` (``r = n / n_nominal``,
    ``w_nominal`` the nominal speed in rad/s), so the power it absorbs,
    ``P = tau w = P_nominal |r|^3``, is the affinity law's in either direction.
    The air pushed through adds to ``m_flow_ram`` (a fan behind the radiator
    of a moving vehicle; reverse rotation pulls air back).
    """

    def __init__(self, name, **kw):
        super().__init__(name, **kw)
        self.flange = self.port("flange", ROTATIONAL, description="fan shaft")

    def speed_ratio(self):
        return self.flange.w / (RPM * self.n_nominal)

    def equations(self):
        r = self.speed_ratio()
        torque = self.P_nominal / (RPM * self.n_nominal) * r * ca.fabs(r)
        return [self.m_flow == self.m_flow_ram + self.m_flow_nominal * r,
                self.flange.tau == torque,
                self.P == torque * self.flange.w]
