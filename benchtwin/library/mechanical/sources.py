"""Rotational sources: torque from a signal, constant speed."""

from ...components import Component, ROTATIONAL


class Torque(Component):
    """Torque ``tau`` (N.m, input signal) driving ``flange`` (against a support at rest)."""

    def __init__(self, name):
        super().__init__(name)
        self.flange = self.port("flange", ROTATIONAL)
        self.tau = self.input("tau", unit="N.m", description="driving torque")

    def equations(self):
        return [self.flange.tau == -self.tau]


class ConstantSpeed(Component):
    """Forces ``flange`` to turn at ``w_fixed`` (rad/s)."""

    def __init__(self, name, *, w_fixed):
        super().__init__(name)
        self.flange = self.port("flange", ROTATIONAL)
        self.w_fixed = self.parameter("w_fixed", w_fixed, unit="rad/s")

    def equations(self):
        return [self.flange.w == self.w_fixed]
