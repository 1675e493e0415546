"""Crank mechanism: slider-crank kinematics, crankshaft, flywheel, reducer, vehicle load.

Kinematics of the slider crank with crank radius ``r``, connecting-rod
length ``l`` and rod ratio ``lam = r / l``; ``theta`` is the crank angle from
top dead centre (TDC). The piston pin lies at distance
``x = r cos(theta) + sqrt(l^2 - r^2 sin^2(theta))`` from the crank axis,
so the displacement from TDC is ``s = r + l - x``. The functions take
floats, numpy arrays or CasADi expressions.
"""

import math

import casadi as ca
import numpy as np

from ...components import ROTATIONAL, Component, der
from ...errors import ModelDefinitionError
from ..mechanical import Inertia
from ..mechanical.interfaces import PartialCompliant, PartialTwoFlange


def _lib(x):
    return ca if isinstance(x, (ca.SX, ca.MX)) else np


def piston_position(theta, r, l):
    """Exact piston displacement from TDC (m): ``r (1 - cos) + l (1 - sqrt(1 - lam^2 sin^2))``.

    Examples
    --------
    >>> round(float(piston_position(math.pi, 0.043, 0.145)), 6)
    0.086
    """
    m = _lib(theta)
    lam = r / l
    return r * (1 - m.cos(theta)) + l * (1 - m.sqrt(1 - (lam * m.sin(theta)) ** 2))


def piston_velocity(theta, w, r, l):
    """Exact piston speed (m/s), the time derivative of :func:`piston_position`.

    ``v = r w sin(theta) (1 + lam cos(theta) / sqrt(1 - lam^2 sin^2(theta)))``
    """
    m = _lib(theta)
    lam = r / l
    q = m.sqrt(1 - (lam * m.sin(theta)) ** 2)
    return r * w * m.sin(theta) * (1 + lam * m.cos(theta) / q)


def piston_acceleration(theta, w, r, l, alpha=0.0):
    """Exact piston acceleration (m/s2) at crank speed ``w`` and crank acceleration ``alpha``.

    ``a = r (w^2 g'(theta) + alpha g(theta))`` with ``g = v / (r w)`` and
    ``g' = cos + lam cos(2 theta) / q + lam^3 sin^2 cos^2 / q^3``,
    ``q = sqrt(1 - lam^2 sin^2)``.
    """
    m = _lib(theta)
    lam = r / l
    s, c = m.sin(theta), m.cos(theta)
    q = m.sqrt(1 - (lam * s) ** 2)
    g = s * (1 + lam * c / q)
    dg = c + lam * m.cos(2 * theta) / q + lam ** 3 * s * s * c * c / q ** 3
    return r * (w * w * dg + alpha * g)


def piston_series(theta, w, r, l):
    """Second-order closed form ``(s, v, a)`` in the rod ratio ``lam`` (error O(lam^3)).

    ``s = r (1 - cos + lam/4 (1 - cos 2theta))``, ``v = r w (sin + lam/2 sin 2theta)``,
    ``a = r w^2 (cos + lam cos 2theta)`` at constant ``w``.
    """
    m = _lib(theta)
    lam = r / l
    s = r * (1 - m.cos(theta) + lam / 4 * (1 - m.cos(2 * theta)))
    v = r * w * (m.sin(theta) + lam / 2 * m.sin(2 * theta))
    a = r * w * w * (m.cos(theta) + lam * m.cos(2 * theta))
    return s, v, a


def cylinder_phases(n_cylinders, firing_order=None, strokes=4):
    """Crank angle (rad) at which each cylinder (1-based, in numbering order) fires.

    Firing TDCs are spread evenly over one cycle (``strokes / 2`` turns): the
    k-th cylinder of ``firing_order`` fires at ``k * pi * strokes / n``.

    Examples
    --------
    >>> [round(math.degrees(p)) for p in cylinder_phases(4, (1, 3, 4, 2))]
    [0, 540, 180, 360]
    """
    order = tuple(firing_order) if firing_order is not None else tuple(range(1, n_cylinders + 1))
    if sorted(order) != list(range(1, n_cylinders + 1)):
        raise ModelDefinitionError(
            f"firing order {order} is not a permutation of cylinders 1..{n_cylinders}",
            hint="list every cylinder number once, e.g. (1, 3, 4, 2)")
    if strokes not in (2, 4):
        raise ModelDefinitionError(f"strokes must be 2 or 4, got {strokes}")
    phases = [0.0] * n_cylinders
    for k, cyl in enumerate(order):
        phases[cyl - 1] = k * math.pi * strokes / n_cylinders
    return phases


class Crankshaft(PartialTwoFlange):
    """Crankshaft (with whatever flywheel its ``J`` includes) and its crank angle.

    States: ``w`` (rad/s) and, with ``angle=True`` (the default when cylinders
    are given), ``phi``, the crank angle of cylinder 1 from its firing TDC
    (rad). With ``n_cylinders``, ``r`` and ``l`` given it also reports each
    piston's displacement from TDC, ``x1 ... xn`` (m), from
    :func:`piston_position`. Without the angle the crankshaft has a steady
    state (an ever-growing angle has none).

    Parameters
    ----------
    J : kg m2 (> 0), crankshaft plus flywheel
    w_start : rad/s; phi_start : rad
    angle : bool, optional, track the crank angle ``phi``
    n_cylinders : int, optional; firing_order : tuple, optional (default 1, 2, ...)
    r, l : m, crank radius and rod length (``l > r``)
    strokes : 2 or 4
    """

    def __init__(self, name, *, J, w_start=0.0, phi_start=0.0, n_cylinders=0,
                 firing_order=None, r=None, l=None, strokes=4, angle=None):
        super().__init__(name)
        if angle is None:
            angle = bool(n_cylinders)
        if n_cylinders and not angle:
            raise ModelDefinitionError(f"{name}: piston positions need the crank angle",
                                       hint="leave angle=None or pass angle=True")
        self.J = self.parameter("J", J, unit="kg.m2", min=1e-12, description="moment of inertia")
        self.w = self.variable("w", start=w_start, unit="rad/s", nominal=100.0,
                               description="crankshaft speed")
        self.has_angle = angle
        if angle:
            self.phi = self.variable("phi", start=phi_start, unit="rad", nominal=10.0,
                                     description="crank angle of cylinder 1")
        self.pistons = []
        if n_cylinders:
            if r is None or l is None:
                raise ModelDefinitionError(f"{name}: give r and l with n_cylinders",
                                           hint="crank radius r and rod length l in m")
            if not l > r > 0:
                raise ModelDefinitionError(f"{name}: need l > r > 0, got r = {r}, l = {l}",
                                           hint="the rod must be longer than the crank radius")
            self.phases = cylinder_phases(n_cylinders, firing_order, strokes)
            self.r = self.parameter("r", r, unit="m", min=1e-6, description="crank radius")
            self.l = self.parameter("l", l, unit="m", min=1e-6, description="rod length")
            self.pistons = [self.variable(f"x{k + 1}", unit="m", nominal=0.05,
                                          description=f"piston {k + 1} displacement from TDC")
                            for k in range(n_cylinders)]

    def theta(self, k):
        """Crank angle of cylinder ``k`` (1-based) from its own firing TDC (expression)."""
        return self.phi - self.phases[k - 1]

    def equations(self):
        eqs = [
            self.flange_a.w == self.w,
            self.flange_b.w == self.w,
            # angular momentum balance
            self.J * der(self.w) == self.flange_a.tau + self.flange_b.tau,
        ]
        if self.has_angle:
            eqs.append(der(self.phi) == self.w)
        for k, x in enumerate(self.pistons):
            eqs.append(x == piston_position(self.theta(k + 1), self.r, self.l))
        return eqs


class Flywheel(Inertia):
    """Flywheel: a rigid inertia ``J`` (kg m2) joined to the crankshaft by its flanges."""


class Reducer(PartialTwoFlange):
    """Lossless reducer (gearbox) ``w_a = ratio w_b``, ``tau_b = -ratio tau_a``.

    ``flange_a`` is the crankshaft side, ``flange_b`` the running axle. The
    gear ratio is the parameter ``ratio``, or, with ``ratio=None``, the input
    signal ``ratio`` (the method counts the reducer's ratio among the engine's
    controls). A rigid reducer between two inertias is a higher-index
    problem: put a compliant :class:`Driveshaft` between it and the load.
    """

    def __init__(self, name, *, ratio=None):
        super().__init__(name)
        if ratio is None:
            self.ratio = self.input("ratio", start=1.0, description="gear ratio w_a / w_b")
        else:
            self.ratio = self.parameter("ratio", ratio, min=1e-9,
                                        description="gear ratio w_a / w_b")

    def equations(self):
        return [
            self.flange_a.w == self.ratio * self.flange_b.w,
            # power balance: tau_a w_a + tau_b w_b = 0
            self.flange_b.tau == -self.ratio * self.flange_a.tau,
        ]


class Driveshaft(PartialCompliant):
    """Torsionally compliant shaft ``tau = c phi_rel + d w_rel`` (c in N.m/rad, d in N.m.s/rad)."""

    def __init__(self, name, *, c, d):
        super().__init__(name)
        self.c = self.parameter("c", c, unit="N.m/rad", min=0.0, description="stiffness")
        self.d = self.parameter("d", d, unit="N.m.s/rad", min=0.0, description="damping")
        self.phi_rel = self.variable("phi_rel", unit="rad", description="twist, b minus a")

    def equations(self):
        return super().equations() + [
            der(self.phi_rel) == self.w_rel,
            self.tau == self.c * self.phi_rel + self.d * self.w_rel,
        ]


class VehicleLoad(Component):
    """Vehicle on the running axle: its mass, rolling resistance and air drag.

    ``m der(v) = flange.tau / r_w - c_rr m g tanh(v / 0.01) - 0.5 rho cdA v |v|``,
    ``flange.w = v / r_w``. State: ``v`` (m/s).

    Parameters
    ----------
    m : kg; r_w : m wheel radius; c_rr : 1 rolling-resistance coefficient;
    cdA : m2 drag area; rho : kg/m3 air density; v_start : m/s
    """

    def __init__(self, name, *, m, r_w, c_rr=0.01, cdA=0.7, rho=1.2, v_start=0.0):
        super().__init__(name)
        self.flange = self.port("flange", ROTATIONAL, description="running axle")
        self.m = self.parameter("m", m, unit="kg", min=1e-9, description="vehicle mass")
        self.r_w = self.parameter("r_w", r_w, unit="m", min=1e-6, description="wheel radius")
        self.c_rr = self.parameter("c_rr", c_rr, min=0.0, description="rolling resistance")
        self.cdA = self.parameter("cdA", cdA, unit="m2", min=0.0, description="drag area")
        self.rho = self.parameter("rho", rho, unit="kg/m3", min=0.0, description="air density")
        self.v = self.variable("v", start=v_start, unit="m/s", nominal=10.0,
                               description="vehicle speed")

    def road_force(self):
        """Resistance (N) at the current speed: rolling (smoothed sign) plus drag."""
        return (self.c_rr * self.m * 9.81 * ca.tanh(self.v / 0.01)
                + 0.5 * self.rho * self.cdA * self.v * ca.fabs(self.v))

    def equations(self):
        return [
            self.flange.w == self.v / self.r_w,
            # momentum balance of the vehicle
            self.m * der(self.v) == self.flange.tau / self.r_w - self.road_force(),
        ]
