"""Diagnostics on models broken on purpose: each error names the culprit."""

import pytest

import benchtwin as bt
from benchtwin import THERMAL, Component
from benchtwin.errors import (ConnectionError_, NetworkReferenceError, StructuralError,
                              UnbalancedComponentError)
from benchtwin.library.thermal import FixedTemperature, HeatCapacitor, ThermalConductor
from models import FlowSink, PressureSource, QuadraticPipe


class LeakyCapacitor(Component):
    """Wrong on purpose: two equations fix its temperature's derivative and value."""

    def __init__(self, name):
        super().__init__(name)
        self.port = self.port("port", THERMAL)
        self.T = self.variable("T", start=300.0, unit="K")

    def equations(self):
        return [self.port.T == self.T, 10 * bt.der(self.T) == self.port.Q_flow,
                self.T == 300.0]


def test_unbalanced_component_is_caught_when_placed():
    s = Component("sys")
    with pytest.raises(UnbalancedComponentError) as err:
        s.cap = LeakyCapacitor("cap")
    msg = str(err.value)
    assert "LeakyCapacitor 'cap'" in msg and "3 equations for 2 unknowns" in msg
    assert "fix:" in msg


def test_connecting_different_domains_names_both_ports():
    s = Component("sys")
    s.cap = HeatCapacitor("cap", C=1.0)
    s.pipe = QuadraticPipe("pipe", K=1.0)
    with pytest.raises(ConnectionError_) as err:
        bt.connect(s.cap.port, s.pipe.port_a)
    assert "thermal port cap.port" in str(err.value)
    assert "hydraulic port pipe.port_a" in str(err.value)


def test_connecting_two_outputs_is_an_error():
    from benchtwin.library.mechanical import SpeedSensor
    s = Component("sys")
    s.a = SpeedSensor("a")
    s.b = SpeedSensor("b")
    with pytest.raises(ConnectionError_, match="two signal outputs: a.w and b.w"):
        bt.connect(s.a.w, s.b.w)


def test_over_and_under_determined_sets_are_named():
    """Two fixed temperatures on one node over-determine it; a lone capacitor chain is fine."""
    s = Component("sys")
    s.amb1 = FixedTemperature("amb1", T=300.0)
    s.amb2 = FixedTemperature("amb2", T=310.0)
    s.wall = ThermalConductor("wall", G=1.0)
    s.cap = HeatCapacitor("cap", C=1.0)
    s.wall2 = ThermalConductor("wall2", G=1.0)
    bt.connect(s.amb1.port, s.amb2.port, s.wall.port_a)
    bt.connect(s.wall.port_b, s.cap.port)
    # wall2 hangs free: its two ports are unconnected, so its temperatures are undetermined
    with pytest.raises(StructuralError) as err:
        bt.build(s)
    msg = str(err.value)
    assert "over-determined" in msg and "under-determined" in msg
    rep = err.value.report
    assert any("amb1" in e or "amb2" in e for e in rep["over_equations"])
    assert set(rep["under_variables"]) >= {"wall2.port_a.T", "wall2.port_b.T"}


def test_hydraulic_network_without_reference():
    s = Component("sys")
    s.pipe1 = QuadraticPipe("pipe1", K=1e4)
    s.pipe2 = QuadraticPipe("pipe2", K=1e4)
    s.sink = FlowSink("sink", m_flow=0.0)
    bt.connect(s.pipe1.port_b, s.pipe2.port_a)
    bt.connect(s.pipe2.port_b, s.pipe1.port_a, s.sink.port)
    with pytest.raises(NetworkReferenceError) as err:
        bt.build(s)
    msg = str(err.value)
    assert "has no pressure reference" in msg and "pipe1" in msg and "pipe2" in msg
    assert "expansion tank" in msg


def test_floating_sub_network_is_named():
    s = Component("sys")
    s.src = PressureSource("src", p=2e5)
    s.sink = PressureSource("sink", p=1e5)
    s.main = QuadraticPipe("main", K=1e4)
    bt.connect(s.src.port, s.main.port_a)
    bt.connect(s.main.port_b, s.sink.port)
    s.loop1 = QuadraticPipe("loop1", K=1e4)
    s.loop2 = QuadraticPipe("loop2", K=1e4)
    bt.connect(s.loop1.port_b, s.loop2.port_a)
    bt.connect(s.loop2.port_b, s.loop1.port_a)
    with pytest.raises(NetworkReferenceError) as err:
        bt.build(s)
    msg = str(err.value)
    assert "floating hydraulic sub-network" in msg
    assert "loop1" in msg and "loop2" in msg and "main" not in msg.split("(the rest")[0]
    assert "src.port" in msg


def test_structural_errors_subclass_builtins():
    assert issubclass(StructuralError, ValueError)
    assert issubclass(ConnectionError_, TypeError)


def test_leaf_of_a_partial_base_is_still_checked():
    from benchtwin.library.mechanical import PartialCompliant

    class BadSpring(PartialCompliant):
        """Forgets its constitutive law: the base's three equations only."""

    s = Component("sys")
    with pytest.raises(UnbalancedComponentError, match="BadSpring 'spring'"):
        s.spring = BadSpring("spring")
