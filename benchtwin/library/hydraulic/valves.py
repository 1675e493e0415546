"""Valves: pressure reducing / sustaining, flow control, throttle, general purpose, breaker.

A control valve (PRV, PSV, FCV, PBV) with a setting starts ACTIVE, holding
it (unless its status is ``fixed`` open or closed); its status rule (EPANET's, Rossman et al. 2020, section 12.2) opens it
fully when the network cannot reach the setting and closes it against
reverse flow. Fully open, every valve is a minor loss ``K v^2 / 2g`` plus
EPANET's tiny linear resistance (1e-6 ft/cfs, so that loops of lossless
valves stay regular).
"""

import casadi as ca

from .interfaces import ACTIVE, CLOSED, OPEN, WATER, XFCV, PartialLink
from .losses import minor_loss, smooth_abs

#: m per m3/s: EPANET's resistance of an open lossless valve, 1e-6 ft/cfs
R_OPEN = 1e-6 * 0.3048 / 0.3048 ** 3


class PartialValve(PartialLink):
    """Bookkeeping of valves: ``diameter`` (m), ``minor_loss`` K (-), a ``setting``."""

    partial = True
    setting_unit = "1"

    def __init__(self, name, *, diameter, setting=0.0, minor_loss=0.0, status=ACTIVE,
                 fixed=False, height_ab=0.0, fluid=WATER):
        Q0 = 0.3048 * 3.141592653589793 * diameter ** 2 / 4.0  # 1 ft/s
        super().__init__(name, height_ab=height_ab, fluid=fluid, Q_start=Q0, status=status)
        self.diameter = self.parameter("diameter", diameter, unit="m", min=1e-9)
        self.minor_loss = self.parameter("minor_loss", minor_loss, unit="1", min=0.0)
        self.setting = self.parameter("setting", setting, unit=self.setting_unit)
        #: a status set by the user (EPANET's OPEN / CLOSED in [STATUS]): no rule changes it
        self.fixed_status = bool(fixed)

    def open_loss(self, K=None):
        """Head loss (m) of the fully open valve."""
        K = self.minor_loss if K is None else K
        return minor_loss(self.Q, self.diameter, K, self.fluid.g) + R_OPEN * self.Q

    def full_open_loss(self, s, K=None):
        """``K_m Q^2`` (m) at the solved flow, as EPANET's rules use it."""
        K = self.parameters["minor_loss"].value if K is None else K
        d = self.parameters["diameter"].value
        return 8.0 * K / (self.fluid.g * 3.141592653589793 ** 2 * d ** 4) * s.Q * s.Q

    def pressure_head(self, p):
        return (p - self.fluid.p_ambient) / self.fluid.rho_g

    def equations(self):
        return self.port_equations() + [
            self.switched(self.dH - self.open_loss(), self.active_law())]

    def next_status(self, s):
        return s.status


class PRV(PartialValve):
    """Pressure reducing valve: holds the pressure head at ``port_b`` at ``setting`` (m)."""

    setting_unit = "m"

    def active_law(self):
        return self.pressure_head(self.port_b.p) - self.setting

    def next_status(self, s):
        if self.fixed_status:
            return s.status
        hset, hml = s.z_b + s.setting, self.full_open_loss(s)
        if s.status == ACTIVE:
            if s.Q < -s.qtol:
                return CLOSED
            return OPEN if s.H_a - hml < hset - s.htol else ACTIVE
        if s.status == OPEN:
            if s.Q < -s.qtol:
                return CLOSED
            return ACTIVE if s.H_b >= hset + s.htol else OPEN
        if s.status == CLOSED:
            if s.H_a >= hset + s.htol and s.H_b < hset - s.htol:
                return ACTIVE
            if s.H_a < hset - s.htol and s.H_a > s.H_b + s.htol:
                return OPEN
        return s.status


class PSV(PartialValve):
    """Pressure sustaining valve: holds the pressure head at ``port_a`` at ``setting`` (m)."""

    setting_unit = "m"

    def active_law(self):
        return self.pressure_head(self.port_a.p) - self.setting

    def next_status(self, s):
        if self.fixed_status:
            return s.status
        hset, hml = s.z_a + s.setting, self.full_open_loss(s)
        if s.status == ACTIVE:
            if s.Q < -s.qtol:
                return CLOSED
            return OPEN if s.H_b + hml > hset + s.htol else ACTIVE
        if s.status == OPEN:
            if s.Q < -s.qtol:
                return CLOSED
            return ACTIVE if s.H_a < hset - s.htol else OPEN
        if s.status == CLOSED:
            if s.H_b > hset + s.htol and s.H_a > s.H_b + s.htol:
                return OPEN
            if s.H_a >= hset + s.htol and s.H_a > s.H_b + s.htol:
                return ACTIVE
        return s.status


class FCV(PartialValve):
    """Flow control valve: limits the flow from a to b to ``setting`` (m3/s)."""

    setting_unit = "m3/s"

    def active_law(self):
        return self.Q - self.setting

    def next_status(self, s):
        if self.fixed_status or s.status <= CLOSED:
            return s.status
        if s.H_a - s.H_b < -s.htol or s.Q < -s.qtol:
            return XFCV
        if s.status == XFCV and s.Q >= s.setting:
            return ACTIVE
        return s.status


class PBV(PartialValve):
    """Pressure breaker valve: a fixed head loss ``setting`` (m) from a to b."""

    setting_unit = "m"

    def active_law(self):
        return self.dH - self.setting

    def next_status(self, s):
        if self.fixed_status or s.status <= CLOSED:
            return s.status
        return OPEN if self.full_open_loss(s) > s.setting else ACTIVE


class TCV(PartialValve):
    """Throttle control valve: a minor loss whose coefficient is ``setting`` (-).

    Throttling at its setting it is ACTIVE, as EPANET reports it; OPEN or
    CLOSED when its status is fixed (the builder passes the loss to use).
    """

    def __init__(self, name, *, diameter, setting, minor_loss=0.0, status=ACTIVE, **kw):
        super().__init__(name, diameter=diameter, setting=setting, minor_loss=minor_loss,
                         status=status, **kw)

    def equations(self):
        return self.port_equations() + [self.switched(self.dH - self.open_loss(self.setting))]


class GPV(PartialValve):
    """General purpose valve: head loss (m) against flow (m3/s) from a curve.

    ``curve`` is a pair of lists ``(flows, losses)``, piecewise linear and
    extended beyond its ends; the loss is odd in the flow.
    """

    def __init__(self, name, *, diameter, curve, minor_loss=0.0, status=OPEN, **kw):
        self.curve = (list(map(float, curve[0])), list(map(float, curve[1])))
        super().__init__(name, diameter=diameter, minor_loss=minor_loss,
                         status=OPEN if status == ACTIVE else status, **kw)

    def curve_loss(self):
        flows, hl = self.curve
        aQ = smooth_abs(self.Q)
        out = None
        for k in reversed(range(len(flows) - 1)):
            slope = max((hl[k + 1] - hl[k]) / (flows[k + 1] - flows[k]), 1e-6)
            b = hl[k] - slope * flows[k]
            h = b * self.Q / aQ + slope * self.Q  # (b + slope |Q|) sign(Q)
            out = h if out is None else ca.if_else(aQ <= flows[k + 1], h, out)
        return out

    def equations(self):
        return self.port_equations() + [self.switched(self.dH - self.curve_loss())]
