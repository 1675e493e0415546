"""Subsystems exposing inner ports; stream (enthalpy) mixing at connection sets."""

import numpy as np
import pytest

import benchtwin as bt
from benchtwin import THERMOFLUID, Component
from benchtwin.errors import UnbalancedComponentError
from models import PressureSource, QuadraticPipe


class Branch(Component):
    """Two pipes in series, seen from outside as one two-port."""

    def __init__(self, name, *, K1, K2):
        super().__init__(name)
        self.first = QuadraticPipe("first", K=K1)
        self.second = QuadraticPipe("second", K=K2)
        bt.connect(self.first.port_b, self.second.port_a)
        self.port_a = self.first.port_a
        self.port_b = self.second.port_b


def test_subsystems_expose_inner_ports_and_compose():
    s = Component("net")
    s.src = PressureSource("src", p=2e5)
    s.sink = PressureSource("sink", p=1e5)
    s.left = Branch("left", K1=1e4, K2=3e4)
    s.right = Branch("right", K1=2e4, K2=2e4)
    bt.connect(s.src.port, s.left.port_a, s.right.port_a)
    bt.connect(s.left.port_b, s.right.port_b, s.sink.port)
    st = bt.steady_state(s)
    assert st["left.first.m_flow"] == pytest.approx(np.sqrt(1e5 / 4e4), rel=1e-10)
    assert st["right.second.m_flow"] == pytest.approx(np.sqrt(1e5 / 4e4), rel=1e-10)
    assert st["left.first.port_b.p"] == pytest.approx(2e5 - 1e4 * 1e5 / 4e4, rel=1e-10)


class BrokenBranch(Component):
    """A subsystem whose inner pipe end is left open *and* not exposed, plus an extra equation."""

    def __init__(self, name):
        super().__init__(name)
        self.pipe = QuadraticPipe("pipe", K=1.0)
        self.port_a = self.pipe.port_a
        self.extra = self.variable("extra")

    def equations(self):
        return [self.extra == 1.0, self.extra == 2.0]


def test_unbalanced_subsystem_is_named():
    s = Component("sys")
    with pytest.raises(UnbalancedComponentError, match="BrokenBranch 'b'"):
        s.b = BrokenBranch("b")


class FlowSource(Component):
    """Pushes ``m`` kg/s of fluid at enthalpy ``h`` into the node (out of its port)."""

    def __init__(self, name, *, m, h):
        super().__init__(name)
        self.port = self.port("port", THERMOFLUID)
        self.m = self.parameter("m", m, unit="kg/s")
        self.h = self.parameter("h", h, unit="J/kg")

    def equations(self):
        return [self.port.m_flow == -self.m, self.port.h_outflow == self.h]


class Outlet(Component):
    """Pressure boundary taking whatever arrives; reports the arriving enthalpy."""

    def __init__(self, name):
        super().__init__(name)
        self.port = self.port("port", THERMOFLUID, reference=True)
        self.h_in = self.variable("h_in", unit="J/kg")

    def equations(self):
        return [self.port.p == 1e5, self.port.h_outflow == 0.0,
                self.h_in == self.instream(self.port.h_outflow)]


def test_stream_mixing_is_flow_weighted():
    s = Component("mix")
    s.hot = FlowSource("hot", m=2.0, h=3e5)
    s.cold = FlowSource("cold", m=1.0, h=6e4)
    s.out = Outlet("out")
    bt.connect(s.hot.port, s.cold.port, s.out.port)
    st = bt.steady_state(s)
    assert st["out.h_in"] == pytest.approx((2 * 3e5 + 1 * 6e4) / 3, rel=1e-9)
    assert st["out.port.m_flow"] == pytest.approx(3.0, rel=1e-12)
