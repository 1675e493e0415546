"""Cylinder port layout and slider-crank kinematics, shared by both cylinder modes.

Crank angle convention: ``theta`` (rad) grows with the flange speed;
``phi = theta mod 4 pi`` is the angle within the four-stroke cycle, 0 at
top dead centre of gas exchange (start of the intake stroke), so firing TDC
is at 360 deg:

==========  ===============  ==================
stroke      phi (deg)        piston
==========  ===============  ==================
intake      0 -- 180         TDC -> BDC
compression 180 -- 360       BDC -> TDC
expansion   360 -- 540       TDC -> BDC
exhaust     540 -- 720       BDC -> TDC
==========  ===============  ==================

Ports (same for both modes): ``intake`` and ``exhaust`` (GAS, flow positive
into the cylinder), ``flange`` (ROTATIONAL, the crankpin: the gas torque
drives it), ``wall`` (THERMAL, heat from the gas to the block leaves here).

Kinematics reuse :func:`.crankshaft.piston_position` (displacement from
TDC). On a multi-cylinder :class:`.crankshaft.Crankshaft` whose cylinder k
fires at shaft angle ``cylinder_phases(...)[k]``, give that cylinder
``theta_start = 360 - degrees(phase_k) + degrees(shaft phi_start)`` so its
firing TDC (360 deg of its own cycle) falls where the shaft expects it.
"""

import math


from ...components import GAS, ROTATIONAL, THERMAL, Component, der
from ...errors import ModelDefinitionError
from .crankshaft import piston_position, piston_velocity
from .valves import wrap_angle

CYCLE = 4.0 * math.pi  # rad, one four-stroke cycle


def dx_dtheta(theta, crank_radius, conrod):
    """Piston displacement per crank angle, m/rad (piston speed at unit crank speed)."""
    return piston_velocity(theta, 1.0, crank_radius, conrod)


def cylinder_volume(theta, bore, stroke, conrod, compression_ratio):
    """Slider-crank volume ``V(theta) = Vc + A x(theta)``, m3 (``Vc = Vd / (r_c - 1)``)."""
    area = math.pi / 4.0 * bore * bore
    Vc = area * stroke / (compression_ratio - 1.0)
    return Vc + area * piston_position(theta, stroke / 2.0, conrod)


class PartialCylinder(Component):
    """Ports, geometry parameters and the crank angle; leaves add the gas law.

    Parameters
    ----------
    bore, stroke, conrod : float, m
        Cylinder bore, piston stroke (twice the crank radius) and connecting
        rod length (centre to centre, > stroke / 2).
    compression_ratio : float, > 1
        ``(Vd + Vc) / Vc``.
    theta_start : float, deg
        Crank angle at t = 0 (0 = TDC of gas exchange).
    p_crankcase : float, Pa
        Pressure under the piston (its torque averages to zero over a cycle).
    """

    partial = True

    def __init__(self, name, *, bore, stroke, conrod, compression_ratio, theta_start=0.0,
                 p_crankcase=1.0e5):
        super().__init__(name)
        if not conrod > stroke / 2.0:
            raise ModelDefinitionError(f"{name}: conrod must be longer than stroke/2 "
                                       f"({stroke / 2.0} m), got {conrod} m",
                                       hint="give the rod length centre to centre, in m")
        self.intake = self.port("intake", GAS, description="to the intake manifold")
        self.exhaust = self.port("exhaust", GAS, description="to the exhaust manifold")
        self.flange = self.port("flange", ROTATIONAL, description="crankpin")
        self.wall = self.port("wall", THERMAL, description="cylinder wall (block)")
        self.bore = self.parameter("bore", bore, unit="m", min=1e-3, description="bore")
        self.stroke = self.parameter("stroke", stroke, unit="m", min=1e-3, description="stroke")
        self.conrod = self.parameter("conrod", conrod, unit="m", min=1e-3,
                                     description="connecting rod length")
        self.compression_ratio = self.parameter("compression_ratio", compression_ratio,
                                                min=1.0 + 1e-6, description="(Vd + Vc) / Vc")
        self.p_crankcase = self.parameter("p_crankcase", p_crankcase, unit="Pa", min=0.0,
                                          description="pressure under the piston")
        self.theta = self.variable("theta", start=math.radians(theta_start), unit="rad",
                                   nominal=10.0, description="crank angle (unbounded)")
        self.phi = self.variable("phi", unit="deg", nominal=360.0,
                                 description="crank angle in the cycle, 0..720 deg")
        self.V = self.variable("V", start=1e-4, unit="m3", nominal=1e-4,
                               description="cylinder volume")
        self.tau_gas = self.variable("tau_gas", unit="N.m", nominal=10.0,
                                     description="torque of the gas on the crank")

    # geometry as expressions of the parameters (locals, not unknowns)
    @property
    def piston_area(self):
        return math.pi / 4.0 * self.bore * self.bore

    @property
    def displacement(self):
        return self.piston_area * self.stroke

    @property
    def clearance_volume(self):
        return self.displacement / (self.compression_ratio - 1.0)

    def cycle_angle(self):
        """``theta mod 4 pi`` as an expression, rad."""
        return wrap_angle(self.theta, CYCLE)

    def dV_dtheta(self):
        return self.piston_area * dx_dtheta(self.theta, self.stroke / 2.0,
                                                             self.conrod)

    def kinematic_equations(self, p):
        """Crank angle, volume and gas torque for cylinder pressure ``p`` (Pa)."""
        volume = self.clearance_volume + self.piston_area * piston_position(
            self.theta, self.stroke / 2.0, self.conrod)
        return [
            der(self.theta) == self.flange.w,
            self.phi == self.cycle_angle() * (180.0 / math.pi),
            self.V == volume,
            # power balance of the piston: tau w = (p - p_cc) dV/dt
            self.tau_gas == (p - self.p_crankcase) * self.dV_dtheta(),
            self.flange.tau == -self.tau_gas,
        ]
