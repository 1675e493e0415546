"""Signal-block bases: port bookkeeping only (causal inputs ``u``, output ``y``)."""

from ...components import Component


class SISO(Component):
    """One input ``u``, one output ``y`` (units given by the leaf)."""

    partial = True

    def __init__(self, name, unit="1", y_start=0.0):
        super().__init__(name)
        self.u = self.input("u", unit=unit, description="input signal")
        self.y = self.output("y", unit=unit, start=y_start, description="output signal")


class SignalSource(Component):
    """One output ``y``."""

    partial = True

    def __init__(self, name, unit="1", y_start=0.0):
        super().__init__(name)
        self.y = self.output("y", unit=unit, start=y_start, description="source signal")
