"""Pumps: a head curve scaled by speed (affinity laws), or a constant power."""

import math

import casadi as ca

from ...errors import ModelDefinitionError
from .interfaces import OPEN, WATER, XHEAD, PartialLink
from .losses import Q_SMALL, smooth_abs


#: m per m3/s: EPANET's bound on a constant-power pump's head gradient (1e8 ft/cfs)
K_BLOCKED = 1e8 * 0.3048 / 0.3048 ** 3


class PowerCurve:
    """Head curve ``h = h0 - r Q^n`` (h in m, Q in m3/s) at nominal speed.

    Examples
    --------
    EPANET's one-point curve: shutoff at 4/3 of the design head, zero head
    at twice the design flow.

    >>> c = PowerCurve.from_points(h0=40.0, h1=30.0, q1=0.1, h2=0.0, q2=0.2)
    >>> round(c.n, 4), round(c.h0 - c.r * 0.1 ** c.n, 6)
    (2.0, 30.0)
    """

    def __init__(self, h0, r, n):
        if not (h0 > 0 and r > 0 and 0 < n <= 20):
            raise ModelDefinitionError(
                f"pump curve h = h0 - r Q^n needs h0 > 0, r > 0, 0 < n <= 20; got {h0}, {r}, {n}",
                hint="give a curve whose head falls with flow")
        self.h0, self.r, self.n = float(h0), float(r), float(n)
        self.shutoff_head = self.h0
        self.design_flow = (0.5 * self.h0 / self.r) ** (1.0 / self.n)
        #: m3/s at nominal speed: the flow of zero head, beyond which EPANET warns
        self.max_flow = (self.h0 / self.r) ** (1.0 / self.n)

    @classmethod
    def from_points(cls, h0, h1, q1, h2, q2):
        """Fit through shutoff head ``h0`` and the points ``(q1, h1)``, ``(q2, h2)``."""
        if not (h0 > h1 > h2 >= 0 and 0 < q1 < q2):
            raise ModelDefinitionError(
                f"pump curve points must have falling head and rising flow; got shutoff {h0}, "
                f"({q1}, {h1}), ({q2}, {h2})", hint="check the curve's points")
        n = math.log((h0 - h2) / (h0 - h1)) / math.log(q2 / q1)
        curve = cls(h0, (h0 - h1) / q1 ** n, n)
        curve.design_flow = q1
        return curve

    def head(self, Q, speed):
        """Head gain (m) at flow ``Q`` (m3/s) and relative ``speed``."""
        return speed ** 2 * self.h0 - self.r * speed ** (2.0 - self.n) * Q \
            * smooth_abs(Q, Q_SMALL) ** (self.n - 1.0)


class PiecewiseCurve:
    """Head curve through points ``(Q_i, H_i)`` (m3/s, m), linear between them.

    Beyond the first and last points the end segments are extended. At
    speed ``s`` the curve is scaled by the affinity laws, ``H(Q) = s^2
    H_1(Q / s)``, the segment being chosen by ``|Q| / s``.
    """

    def __init__(self, flows, heads):
        flows, heads = [float(q) for q in flows], [float(h) for h in heads]
        if len(flows) < 2 or len(flows) != len(heads) or any(
                b <= a for a, b in zip(flows, flows[1:])):
            raise ModelDefinitionError(
                "a piecewise pump curve needs two or more points with rising flows",
                hint="list the points in order of flow")
        if any(b >= a for a, b in zip(heads, heads[1:])):
            raise ModelDefinitionError("a pump curve's head must fall as flow rises",
                                       hint="check the curve's head values")
        self.flows, self.heads = flows, heads
        self.shutoff_head = heads[0]
        self.design_flow = 0.5 * (flows[0] + flows[-1])
        #: m3/s at nominal speed: the last point's flow, beyond which EPANET warns
        self.max_flow = flows[-1]

    def head(self, Q, speed):
        x = smooth_abs(Q, Q_SMALL) / ca.fmax(speed, 1e-6)
        out = None
        # segment k joins points k and k+1; pick the first whose end reaches x
        for k in reversed(range(len(self.flows) - 1)):
            q1, q2 = self.flows[k], self.flows[k + 1]
            slope = (self.heads[k + 1] - self.heads[k]) / (q2 - q1)
            h = speed ** 2 * (self.heads[k] - slope * q1) + speed * slope * Q
            out = h if out is None else ca.if_else(x <= q2, h, out)
        return out


class Pump(PartialLink):
    """A pump lifting water from ``port_a`` to ``port_b``.

    Give either ``curve`` (a :class:`PowerCurve` or :class:`PiecewiseCurve`)
    or ``power`` (W, a constant hydraulic power: ``H = power / (rho g Q)``
    for ``Q > 0``; the flow of such a pump must stay positive, which
    :attr:`positive_flow` tells a solver).
    ``speed`` (-) scales the curve; speed 0 is a stopped (closed) pump.
    A pump asked for more than its shutoff head closes (status XHEAD).
    """

    def __init__(self, name, *, curve=None, power=None, speed=1.0, status=OPEN,
                 height_ab=0.0, fluid=WATER):
        if (curve is None) == (power is None):
            raise ModelDefinitionError(f"{name}: give a pump either curve= or power=",
                                       hint="curve=PowerCurve(...) or power=<W>")
        self.curve = curve
        q0 = curve.design_flow if curve is not None else 0.028317  # EPANET: 1 cfs
        super().__init__(name, height_ab=height_ab, fluid=fluid, Q_start=max(speed, 0.1) * q0,
                         status=status if speed > 0 else min(status, 0))
        self.speed = self.parameter("speed", speed, unit="1", min=0.0,
                                    description="relative speed")
        self.power = None
        self.positive_flow = power is not None
        if power is not None:
            self.power = self.parameter("power", power, unit="W", min=1e-9,
                                        description="hydraulic power")

    def equations(self):
        gain = -self.dH
        if self.power is not None:
            # energy: rho g Q H = P; below the flow where dH/dQ reaches
            # K_BLOCKED the head falls linearly to zero, as EPANET does, so a
            # pump against a closed valve has a (near-zero) flow
            c = self.speed ** 3 * self.power / self.fluid.rho_g
            q_star = ca.sqrt(c / K_BLOCKED)
            law = ca.if_else(self.Q > q_star, gain - c / ca.fmax(self.Q, q_star),
                             gain - K_BLOCKED * self.Q)
        else:
            law = gain - self.curve.head(self.Q, self.speed)
        return self.port_equations() + [self.switched(law)]

    def blocked_flow(self, speed):
        """m3/s: a constant-power pump's flow below which its head is ``K_BLOCKED * Q``."""
        if self.power is None:
            return 0.0
        c = speed ** 3 * self.parameters["power"].value / self.fluid.rho_g
        return math.sqrt(c / K_BLOCKED)

    def next_status(self, s):
        """XHEAD when the head asked of an open pump exceeds its shutoff head."""
        speed = s.setting
        if s.status not in (OPEN, XHEAD) or speed <= 0:
            return s.status
        if self.curve is None:
            return OPEN
        hmax = speed ** 2 * self.curve.shutoff_head
        return XHEAD if (s.H_b - s.H_a) > hmax + s.htol else OPEN
