"""A heated mass losing heat through a wall, for discovery tests.

Nominal: ``C der(T) = heat - G (T - T_amb)``. ``build(extra_loss=k)`` adds a
loss ``k (T - T_amb)^2`` (free convection steepening with temperature) that
no catalogue effect names, so discovery has to find it by regression.
"""

import numpy as np

from benchtwin import Component, Table, connect, simulate
from benchtwin.components import THERMAL
from benchtwin.library.thermal import FixedTemperature, HeatCapacitor, PrescribedHeatFlow, \
    ThermalConductor

C, G, T_AMB = 2000.0, 10.0, 298.15
INPUTS = {"heat": "heat_W"}
DISCOVERY = {"uncertain": [], "effects": []}


class QuadraticLoss(Component):
    """Q = k (port_a.T - port_b.T)^2 from a to b."""

    def __init__(self, name, *, k):
        super().__init__(name)
        self.port_a = self.port("port_a", THERMAL)
        self.port_b = self.port("port_b", THERMAL)
        self.k = self.parameter("k", k, unit="W/K2", min=0.0)

    def equations(self):
        q = self.k * (self.port_a.T - self.port_b.T) ** 2
        return [self.port_a.Q_flow == q, self.port_b.Q_flow == -q]


def build(extra_loss=0.0):
    s = Component("heated_mass")
    s.mass = HeatCapacitor("mass", C=C, T_start=T_AMB)
    s.wall = ThermalConductor("wall", G=G)
    s.ambient = FixedTemperature("ambient", T=T_AMB)
    s.heater = PrescribedHeatFlow("heater")
    connect(s.mass.port, s.wall.port_a, s.heater.port)
    connect(s.wall.port_b, s.ambient.port)
    if extra_loss:
        s.loss = QuadraticLoss("loss", k=extra_loss)
        connect(s.mass.port, s.loss.port_a)
        connect(s.loss.port_b, s.ambient.port)
    connect(s.input("heat", unit="W"), s.heater.Q_flow)
    return s


def schedule(t):
    return np.where(t < 600, 500.0, np.where(t < 1200, 1000.0, 250.0))


def run(t=None, system=None):
    t = np.arange(0.0, 1800.5, 2.0) if t is None else t
    return simulate(system or build(), t[-1], t=t, inputs={"heat": Table(t, schedule(t))},
                    rtol=1e-9, atol=1e-9)


def table(res):
    import pandas as pd
    return pd.DataFrame({"time_s": res.t, "heat_W": res["heat"], "T_mass_K": res["mass.T"]})
