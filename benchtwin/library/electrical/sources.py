"""Ideal voltage and current sources, constant or from an input signal.

A source's ``i`` flows from ``p`` through the source to ``n``; a source that
delivers power has ``i < 0`` (the current leaves at ``p``), as in Modelica.
"""

from .interfaces import TwoPin


class _VoltageSource(TwoPin):
    partial = True

    def __init__(self, name):
        super().__init__(name)
        self.i = self.variable("i", unit="A", description="current from p through the source to n")

    def source_voltage(self):
        raise NotImplementedError

    def equations(self):
        return [
            self.voltage() == self.source_voltage(),
            self.p.i == self.i,
            self.p.i + self.n.i == 0,
        ]


class ConstantVoltage(_VoltageSource):
    """``p.v - n.v = V`` (V), whatever current the circuit draws."""

    def __init__(self, name, *, V):
        super().__init__(name)
        self.V = self.parameter("V", V, unit="V", description="source voltage")

    def source_voltage(self):
        return self.V


class SignalVoltage(_VoltageSource):
    """``p.v - n.v`` (V) given by the input signal ``v``: a controlled supply, or the
    average output of a PWM motor driver."""

    def __init__(self, name):
        super().__init__(name)
        self.v = self.input("v", unit="V", nominal=10.0, description="source voltage")

    def source_voltage(self):
        return self.v


class _CurrentSource(TwoPin):
    partial = True

    def __init__(self, name):
        super().__init__(name)
        self.v = self.variable("v", unit="V", nominal=10.0, description="voltage p.v - n.v")

    def source_current(self):
        raise NotImplementedError

    def equations(self):
        return [
            self.v == self.voltage(),
            self.p.i == self.source_current(),
            self.p.i + self.n.i == 0,
        ]


class ConstantCurrent(_CurrentSource):
    """Current ``I`` (A) from ``p`` through the source to ``n``, whatever the voltage."""

    def __init__(self, name, *, I):  # noqa: E741 (the standard symbol)
        super().__init__(name)
        self.I = self.parameter("I", I, unit="A", description="source current")

    def source_current(self):
        return self.I


class SignalCurrent(_CurrentSource):
    """Current (A) from ``p`` through the source to ``n`` given by the input signal ``i``."""

    def __init__(self, name):
        super().__init__(name)
        self.i = self.input("i", unit="A", description="source current")

    def source_current(self):
        return self.i
