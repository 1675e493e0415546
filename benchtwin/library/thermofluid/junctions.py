"""Junctions. A connection of three or more ports is already an ideal junction
(``connect(a, b, c)``: one pressure, flows sum to zero, flow-weighted mixing);
:class:`MixingVolume` is a junction that also holds coolant."""

from ...components import THERMOFLUID, Component, der
from ...errors import ModelDefinitionError
from .interfaces import boiling_margin, boiling_margin_equation, volume_energy_balance
from .media import WATER_GLYCOL


class MixingVolume(Component):
    """Well-mixed coolant volume with ``n`` ports ``port_1 ... port_n`` at one pressure.

    ``sum m_i = 0``, every port leaves at ``T``, and
    ``rho V cp der(T) = sum max(m_i, 0)(h_in_i - h)``.

    Parameters
    ----------
    n : int, >= 1
    V : float, m3, (0, 10]
    medium : Medium
    T_start : float, K
    """

    def __init__(self, name, *, n, V, medium=WATER_GLYCOL, T_start=293.15):
        super().__init__(name)
        if int(n) != n or n < 1:
            raise ModelDefinitionError(f"{name}: n must be a positive integer, got {n}")
        self.medium = medium
        self.n_ports = int(n)
        self.port_list = [self.port(f"port_{i + 1}", THERMOFLUID) for i in range(self.n_ports)]
        self.V = self.parameter("V", V, unit="m3", min=1e-12, max=10.0)
        self.T = self.variable("T", start=T_start, unit="K", nominal=300.0)
        self.p = self.variable("p", start=1e5, unit="Pa", nominal=1e5)
        self.boiling_margin = boiling_margin(self, medium)

    def equations(self):
        md = self.medium
        ports = self.port_list
        M = md.rho(self.T) * self.V
        rhs = volume_energy_balance(md, M, self.T,
                                    [(q.m_flow, self.instream(q.h_outflow)) for q in ports])
        return ([q.p == self.p for q in ports]
                + [sum(q.m_flow for q in ports) == 0]
                + [q.h_outflow == md.h(self.T) for q in ports]
                + [M * md.cp * der(self.T) == rhs]
                + boiling_margin_equation(self.boiling_margin, md, self.T, self.p))
