"""Hydraulic bases: port bookkeeping of nodes and links, fluid and status codes.

Connector: ``HYDRAULIC`` with absolute pressure ``p`` (Pa, potential) and
mass flow ``m_flow`` (kg/s, flow, positive *into* the component). Water is
incompressible and isothermal here, so a part also speaks in heads:

    H = z + (p - p_ambient) / (rho g)        [m]

A node (junction, reservoir, tank) has an elevation ``z`` and reports its
head ``H``. A link from ``port_a`` to ``port_b`` carries ``m_flow`` (kg/s,
from a to b; ``Q = m_flow / rho`` in m3/s) and knows the rise of its end
``height_ab = z_b - z_a`` (m), so its head loss is

    dH = H_a - H_b = (p_a - p_b) / (rho g) - height_ab.

Links that can switch (closed pipes, check valves, pumps, control valves)
carry a discrete ``status``: a closed link is ``m_flow = 0`` exactly, not a
large resistance. Codes (EPANET's states): ``CLOSED = 0``, ``OPEN = 1``,
``ACTIVE = 2`` (a control valve holding its setting), ``XHEAD = -1`` (a pump
that cannot deliver the head asked of it), ``TEMPCLOSED = -2`` (closed to
keep a full tank from filling or an empty one from draining), ``XFCV = 3``
(a flow control valve passed by less than its setting, fully open). Every
code ``<= 0`` is closed. ``BRIDGE = -3`` is a solver's device, not a status:
a closed link bordering nodes that closed links cut off from every fixed
head becomes ``H_a - H_b = R Q`` with EPANET's closed-link resistance, which
gives those nodes EPANET's heads (and a flow below 1e-8 m3/s, reported 0). Each switching part decides its next status with
``next_status(state)`` from a solved :class:`LinkState` (EPANET's rules,
Rossman et al. 2020, section 12.2).
"""

from dataclasses import dataclass

import casadi as ca

from ...components import HYDRAULIC, Component

CLOSED, OPEN, ACTIVE, XHEAD, TEMPCLOSED, XFCV, BRIDGE = 0, 1, 2, -1, -2, 3, -3

#: m per m3/s: resistance of a BRIDGE link, EPANET's 1e8 ft/cfs for a closed link
R_BRIDGE = 1e8 * 0.3048 / 0.3048 ** 3
STATUS_NAMES = {CLOSED: "closed", OPEN: "open", ACTIVE: "active", XHEAD: "closed (no head)",
                TEMPCLOSED: "closed (tank limit)", XFCV: "open (below setting)"}


@dataclass(frozen=True)
class Fluid:
    """Water as the hydraulic parts see it: fixed when a system is built.

    Attributes
    ----------
    rho : kg/m3, density
    g : m/s2, gravity
    p_ambient : Pa, pressure at zero gauge (the free surface of reservoirs)
    nu : m2/s, kinematic viscosity (Darcy-Weisbach only)
    """

    rho: float = 998.2
    g: float = 9.80665
    p_ambient: float = 101325.0
    nu: float = 1.004e-6

    @property
    def rho_g(self):
        return self.rho * self.g

    def unit_constants(self):
        """The properties that enter equations as plain numbers, with their units
        (what the unit check of :func:`benchtwin.check_units` cannot see in them)."""
        return {"rho": (self.rho, "kg/m3"), "g": (self.g, "m/s2"),
                "p_ambient": (self.p_ambient, "Pa"), "nu": (self.nu, "m2/s")}


WATER = Fluid()

_TEMPLATES = {}


def law_template(key, law, n):
    """``law`` (a function of ``n`` scalar SX arguments) as a CasADi Function, built once.

    A network has thousands of identical links; each CasADi operation
    written in Python costs some 30 us, so a law is traced once per ``key``
    and each part calls the Function on its own symbols, which inlines the
    same expression in one call.
    """
    f = _TEMPLATES.get(key)
    if f is None:
        args = [ca.SX.sym(f"a{k}") for k in range(n)]
        f = ca.Function("law", args, [law(*args)])
        _TEMPLATES[key] = f
    return f


@dataclass
class LinkState:
    """A link's solved state, for its status rule.

    Heads ``H_a``, ``H_b`` and end elevations ``z_a``, ``z_b`` in m, flow
    ``Q`` in m3/s, the current ``status`` code and ``setting`` (pump speed,
    valve setting, in the part's units); ``htol`` (m) and ``qtol`` (m3/s)
    are the dead bands of the rules.
    """

    H_a: float
    H_b: float
    Q: float
    status: int
    setting: float = 0.0
    z_a: float = 0.0
    z_b: float = 0.0
    htol: float = 0.0005 * 0.3048
    qtol: float = 0.0001 * 0.3048 ** 3


class PartialNode(Component):
    """A node at elevation ``z`` (m) with one port and its head ``H`` (m)."""

    partial = True

    def __init__(self, name, *, z, fluid=WATER, reference=False, H_start=None):
        super().__init__(name)
        self.fluid = fluid
        self.port = self.port("port", HYDRAULIC, reference=reference)
        self.z = self.parameter("z", z, unit="m", description="elevation")
        H0 = z if H_start is None else H_start
        self.H = self.variable("H", start=H0, unit="m", nominal=max(abs(H0), 1.0),
                               description="hydraulic head")
        pot = self.port.potential_var
        pot.start = fluid.p_ambient + fluid.rho_g * (H0 - z)
        pot.nominal = 1e5

    def head_equation(self):
        f = self.fluid
        return self.H == self.z + (self.port.p - f.p_ambient) / f.rho_g


class PartialLink(Component):
    """A link from ``port_a`` to ``port_b`` carrying ``m_flow`` (kg/s, a to b).

    Parameters
    ----------
    height_ab : m, elevation of ``port_b`` above ``port_a``
    Q_start : m3/s, first guess of the flow (also its nominal size)
    status : int, initial status code (see module notes)
    """

    partial = True

    def __init__(self, name, *, height_ab=0.0, fluid=WATER, Q_start=1e-3, status=None):
        super().__init__(name)
        self.fluid = fluid
        self.port_a = self.port("port_a", HYDRAULIC)
        self.port_b = self.port("port_b", HYDRAULIC)
        self.height_ab = self.parameter("height_ab", height_ab, unit="m",
                                        description="elevation of port_b above port_a")
        self.m_flow = self.variable("m_flow", start=fluid.rho * Q_start, unit="kg/s",
                                    nominal=max(abs(fluid.rho * Q_start), 1e-3),
                                    description="mass flow from port_a to port_b")
        if status is not None:
            self.status = self.discrete("status", start=status,
                                        description="status code (<= 0 closed, 1 open, 2 active)")

    @property
    def Q(self):
        """Volumetric flow from a to b (m3/s), an expression."""
        return self.m_flow / self.fluid.rho

    @property
    def dH(self):
        """Head loss from a to b, ``H_a - H_b`` (m), an expression."""
        return (self.port_a.p - self.port_b.p) / self.fluid.rho_g - self.height_ab

    def port_equations(self):
        # mass balance: what enters at a leaves at b
        return [self.port_a.m_flow == self.m_flow, self.port_b.m_flow == -self.m_flow]

    def switched(self, open_law, active_law=None):
        """Residual of the law for the current ``status``: closed is ``Q = 0``."""
        return switch_law(self.status, self.Q, self.dH, open_law, active_law)


def switch_law(status, Q, dH, open_law, active_law=None):
    """The residual a link's ``status`` selects: closed ``Q``, active or open law."""
    law = open_law if active_law is None else ca.if_else(status == ACTIVE, active_law, open_law)
    closed = ca.if_else(status == BRIDGE, dH - R_BRIDGE * Q, Q)
    return ca.if_else(status <= CLOSED, closed, law)
