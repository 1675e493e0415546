"""Ideal meters: a voltmeter draws no current, an ammeter drops no voltage."""

from .interfaces import TwoPin


class VoltageSensor(TwoPin):
    """Output ``v`` (V) = ``p.v - n.v``; no current through the sensor."""

    def __init__(self, name):
        super().__init__(name)
        self.v = self.output("v", unit="V", nominal=10.0, description="measured voltage")

    def equations(self):
        return [self.v == self.voltage(), self.p.i == 0, self.n.i == 0]


class CurrentSensor(TwoPin):
    """Output ``i`` (A) flowing from ``p`` through the sensor to ``n``; in series, no
    voltage drop."""

    def __init__(self, name):
        super().__init__(name)
        self.i = self.output("i", unit="A", description="measured current")

    def equations(self):
        return [self.p.v == self.n.v, self.p.i + self.n.i == 0, self.i == self.p.i]
