"""Rotational bases: port bookkeeping only; leaves state the law.

Connector: ``ROTATIONAL`` with angular speed ``w`` (rad/s, potential) and
torque ``tau`` (N.m, flow, positive into the component).
"""

from ...components import ROTATIONAL, Component


class PartialTwoFlange(Component):
    """Two flanges ``flange_a``, ``flange_b``."""

    partial = True

    def __init__(self, name):
        super().__init__(name)
        self.flange_a = self.port("flange_a", ROTATIONAL, description="driving side")
        self.flange_b = self.port("flange_b", ROTATIONAL, description="driven side")


class PartialCompliant(PartialTwoFlange):
    """Relative speed ``w_rel = w_b - w_a``, torque ``tau`` through the element."""

    partial = True

    def __init__(self, name):
        super().__init__(name)
        self.tau = self.variable("tau", unit="N.m", nominal=10.0,
                                 description="torque transmitted from a to b")
        self.w_rel = self.variable("w_rel", unit="rad/s", description="w_b - w_a")

    def equations(self):
        return [
            self.w_rel == self.flange_b.w - self.flange_a.w,
            self.flange_b.tau == self.tau,
            self.flange_a.tau == -self.tau,
        ]
