"""Rotational components: inertia, damper, spring, spring-damper, ideal gear, fixed."""

from ...components import Component, ROTATIONAL, der
from .interfaces import PartialCompliant, PartialTwoFlange


class Inertia(PartialTwoFlange):
    """Rigid rotating mass.

    States: ``w`` (rad/s). Parameters: ``J`` (kg m2, > 0).
    ``J der(w) = flange_a.tau + flange_b.tau``.
    """

    def __init__(self, name, *, J, w_start=0.0):
        super().__init__(name)
        self.J = self.parameter("J", J, unit="kg.m2", min=1e-12, description="moment of inertia")
        self.w = self.variable("w", start=w_start, unit="rad/s", nominal=100.0,
                               description="angular speed")

    def equations(self):
        return [
            self.flange_a.w == self.w,
            self.flange_b.w == self.w,
            # angular momentum balance
            self.J * der(self.w) == self.flange_a.tau + self.flange_b.tau,
        ]


class Damper(PartialCompliant):
    """Linear viscous damper: ``tau = d w_rel`` (d in N.m.s/rad, >= 0)."""

    def __init__(self, name, *, d):
        super().__init__(name)
        self.d = self.parameter("d", d, unit="N.m.s/rad", min=0.0, description="damping")

    def equations(self):
        return super().equations() + [self.tau == self.d * self.w_rel]


class Spring(PartialCompliant):
    """Linear torsional spring: ``tau = c (phi_rel - phi_rel0)``, ``der(phi_rel) = w_rel``.

    The twist ``phi_rel`` (rad, ``phi_b - phi_a``) is the spring's state: the
    connector carries speeds, so the spring integrates their difference.

    Parameters: ``c`` stiffness (N.m/rad, >= 0), ``phi_rel0`` unstretched
    twist (rad, default 0), ``phi_rel_start`` (rad, default 0).
    """

    def __init__(self, name, *, c, phi_rel0=0.0, phi_rel_start=0.0):
        super().__init__(name)
        self.c = self.parameter("c", c, unit="N.m/rad", min=0.0, description="stiffness")
        self.phi_rel0 = self.parameter("phi_rel0", phi_rel0, unit="rad",
                                       description="unstretched twist")
        self.phi_rel = self.variable("phi_rel", start=phi_rel_start, unit="rad",
                                     description="twist phi_b - phi_a")

    def spring_torque(self):
        return self.c * (self.phi_rel - self.phi_rel0)

    def equations(self):
        return super().equations() + [
            der(self.phi_rel) == self.w_rel,
            self.tau == self.spring_torque(),
        ]


class SpringDamper(Spring):
    """Spring and damper in parallel: ``tau = c (phi_rel - phi_rel0) + d w_rel``.

    An elastic coupling (engine flywheel to dynamometer, a rubber damper):
    parameters as :class:`Spring` plus ``d`` (N.m.s/rad, >= 0).
    """

    def __init__(self, name, *, c, d, phi_rel0=0.0, phi_rel_start=0.0):
        super().__init__(name, c=c, phi_rel0=phi_rel0, phi_rel_start=phi_rel_start)
        self.d = self.parameter("d", d, unit="N.m.s/rad", min=0.0, description="damping")

    def spring_torque(self):
        return super().spring_torque() + self.d * self.w_rel


class IdealGear(PartialTwoFlange):
    """Lossless gear: ``w_a = ratio w_b``, ``tau_b = -ratio tau_a``."""

    def __init__(self, name, *, ratio):
        super().__init__(name)
        self.ratio = self.parameter("ratio", ratio, unit="1", description="w_a / w_b")

    def equations(self):
        return [
            self.flange_a.w == self.ratio * self.flange_b.w,
            self.flange_b.tau == -self.ratio * self.flange_a.tau,
        ]


class Fixed(Component):
    """Housing: the flange does not rotate (``w = 0``)."""

    def __init__(self, name):
        super().__init__(name)
        self.flange = self.port("flange", ROTATIONAL)

    def equations(self):
        return [self.flange.w == 0]
