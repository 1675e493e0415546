"""Rotational sensors: ideal, take no torque."""

from ...components import Component, ROTATIONAL


class SpeedSensor(Component):
    """Output ``w`` (rad/s) = speed of ``flange``."""

    def __init__(self, name):
        super().__init__(name)
        self.flange = self.port("flange", ROTATIONAL)
        self.w = self.output("w", unit="rad/s")

    def equations(self):
        return [self.w == self.flange.w, self.flange.tau == 0]


class TorqueSensor(Component):
    """Output ``tau`` (N.m) passed from ``flange_a`` to ``flange_b``; speeds equal."""

    def __init__(self, name):
        super().__init__(name)
        self.flange_a = self.port("flange_a", ROTATIONAL)
        self.flange_b = self.port("flange_b", ROTATIONAL)
        self.tau = self.output("tau", unit="N.m")

    def equations(self):
        return [self.flange_a.w == self.flange_b.w,
                self.flange_a.tau + self.flange_b.tau == 0,
                self.tau == self.flange_a.tau]
