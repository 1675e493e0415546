"""Electrical bases: pin bookkeeping only; leaves state the law.

Connector: ``ELECTRICAL`` with potential ``v`` (V) and current ``i`` (A, flow,
positive into the component). A two-pin part's voltage is ``p.v - n.v`` and
its current ``i`` flows from ``p`` through the part to ``n``, as in
``Modelica.Electrical.Analog.Interfaces.OnePort``: a part that delivers power
(a source, a discharging battery) carries ``v i < 0``.
"""

from ...components import ELECTRICAL, Component


class TwoPin(Component):
    """Pins ``p`` (positive) and ``n`` (negative), nothing else."""

    partial = True

    def __init__(self, name):
        super().__init__(name)
        self.p = self.port("p", ELECTRICAL, description="positive pin")
        self.n = self.port("n", ELECTRICAL, description="negative pin")

    def voltage(self):
        """``p.v - n.v`` (V), an expression."""
        return self.p.v - self.n.v


class OnePort(TwoPin):
    """Two pins, voltage ``v = p.v - n.v`` (V) and current ``i`` (A) from p to n.

    The current leaving at ``n`` equals the one entering at ``p``: no charge
    is stored between the pins.
    """

    partial = True

    def __init__(self, name, *, v_start=0.0, i_start=0.0, v_nominal=10.0, i_nominal=1.0):
        super().__init__(name)
        self.v = self.variable("v", start=v_start, unit="V", nominal=v_nominal,
                               description="voltage p.v - n.v")
        self.i = self.variable("i", start=i_start, unit="A", nominal=i_nominal,
                               description="current from p through the part to n")

    def equations(self):
        return [
            self.v == self.voltage(),
            self.p.i == self.i,
            # charge conservation between the pins
            self.p.i + self.n.i == 0,
        ]
