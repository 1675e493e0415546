"""Thermofluid bases (port bookkeeping) and the laws they share, as functions.

Connector: ``THERMOFLUID`` with pressure ``p`` (Pa, potential), mass flow
``m_flow`` (kg/s, flow, positive *into* the component) and the stream
``h_outflow`` (J/kg, the specific enthalpy of fluid leaving through the
port). ``instream(port.h_outflow)`` is the enthalpy arriving there.

Junctions: a connection of three or more ports is an ideal, volume-less
junction (one pressure, flows summing to zero, flow-weighted mixing of the
streams that enter it). A junction holding coolant is a
:class:`~benchtwin.library.thermofluid.junctions.MixingVolume`.

Zero and reverse flow: every law here is smooth through ``m_flow = 0``.
Quadratic losses use ``Q sqrt(Q^2 + Q_small^2)`` instead of ``Q |Q|`` (so
the Jacobian never vanishes), and upwinding uses a smooth ``max(m, 0)``.
"""

import casadi as ca

from ...components import THERMAL, THERMOFLUID, Component, der

#: default regularization flows: far below any flow of a real circuit
M_FLOW_SMALL = 1e-6   # kg/s, width of the smooth upwind switch
V_FLOW_SMALL = 1e-6   # m3/s, below it quadratic losses turn linear


def smooth_abs(x, eps):
    """``|x|`` rounded over ``|x| < eps``: ``sqrt(x^2 + eps^2)``."""
    return ca.sqrt(x * x + eps * eps)


def positive_part(m, eps=M_FLOW_SMALL):
    """Smooth ``max(m, 0)``: ``(m + sqrt(m^2 + eps^2)) / 2``; error below ``eps^2 / (4 |m|)``.

    Evaluated as ``eps^2 / (2 (sqrt(m^2 + eps^2) + |m|)) + (m + |m|) / 2``, the same
    number without the cancellation that leaves ``(m + sqrt(...))`` a few significant
    digits for ``m < 0``: that noise, in the weight of a reverse flow, made an enthalpy
    switch between its upstream values from one Newton step to the next.
    """
    a = ca.fabs(m) if isinstance(m, (ca.SX, ca.MX, ca.DM)) else abs(m)
    return 0.5 * eps * eps / (smooth_abs(m, eps) + a) + 0.5 * (m + a)


def quadratic_loss(K, Q, Q_small=V_FLOW_SMALL):
    """``K Q |Q|`` (Pa, with ``K`` in Pa s2/m6 and ``Q`` in m3/s), linear below ``Q_small``."""
    return K * Q * smooth_abs(Q, Q_small)


def upstream_mix(m_flow, h_in_a, h_in_b, eps=M_FLOW_SMALL):
    """Enthalpy of the fluid entering a two-port: ``h_in_a`` if ``m_flow > 0`` else ``h_in_b``.

    The switch is smooth (weights ``max(m, 0)`` and ``max(-m, 0)``); at zero
    flow it returns the mean of both.
    """
    wa, wb = positive_part(m_flow, eps), positive_part(-m_flow, eps)
    return (wa * h_in_a + wb * h_in_b) / (wa + wb)


def volume_energy_balance(medium, M, T, inflows, Q_flow=0.0):
    """``M cp der(T)`` of a well-mixed, incompressible volume (W).

    Parameters
    ----------
    medium : Medium
    M : SX, kg, coolant mass of the volume
    T : SX, K, its temperature (also the temperature of what leaves it)
    inflows : list of (m_flow, h_in)
        Port flows (kg/s, positive in) and the enthalpy arriving there.
        With mass conserved, ``d(M h)/dt = sum m_i h_i`` becomes
        ``M der(h) = sum max(m_i, 0) (h_in_i - h)``: only entering fluid
        changes the mixed state, and a stopped flow contributes nothing.
    Q_flow : SX, W, heat flow into the coolant

    Returns
    -------
    SX, the right-hand side ``M cp der(T)`` must equal.
    """
    h = medium.h(T)
    total = Q_flow
    for m, h_in in inflows:
        total = total + positive_part(m) * (h_in - h)
    return total


class PartialTwoPort(Component):
    """Two ports, one mass flow through: ``m_flow = port_a.m_flow = -port_b.m_flow``.

    Variables: ``m_flow`` (kg/s, positive from a to b), ``dp = p_a - p_b`` (Pa).

    ``allow_flow_reversal=False`` (Modelica.Fluid's ``allowFlowReversal =
    false``) states that the coolant only ever flows from ``port_a`` to
    ``port_b``: the inlet state and the energy balance upwind exactly on
    ``port_a``, and the flows carry the bounds ``port_a.m_flow >= 0``,
    ``port_b.m_flow <= 0``, ``m_flow >= 0``, which stream mixing uses (a port
    that cannot supply its junction is left out of its means) and which the
    simulator checks on every result (a warning names a reversed flow).
    """

    partial = True

    def __init__(self, name, medium, allow_flow_reversal=True):
        super().__init__(name)
        self.medium = medium
        self.allow_flow_reversal = bool(allow_flow_reversal)
        self.port_a = self.port("port_a", THERMOFLUID, description="inlet for positive flow")
        self.port_b = self.port("port_b", THERMOFLUID, description="outlet for positive flow")
        bound = {} if self.allow_flow_reversal else {"min": 0.0}
        self.m_flow = self.variable("m_flow", unit="kg/s", nominal=1.0,
                                    description="mass flow from port_a to port_b", **bound)
        self.dp = self.variable("dp", unit="Pa", nominal=1e4, description="p_a - p_b")
        if not self.allow_flow_reversal:
            self.port_a.flow_var.min = 0.0
            self.port_b.flow_var.max = 0.0

    def equations(self):
        return [
            self.m_flow == self.port_a.m_flow,
            # mass balance: nothing is stored
            self.port_a.m_flow + self.port_b.m_flow == 0,
            self.dp == self.port_a.p - self.port_b.p,
        ]

    def isenthalpic(self):
        """Stream equations of a part holding no coolant: enthalpy passes through."""
        h_in_a = self.instream(self.port_a.h_outflow)
        if not self.allow_flow_reversal:
            # nothing leaves through port_a: its outflow value is never mixed in, so it
            # is port_b's (an alias, eliminated) instead of asking for port_b's side
            return [self.port_a.h_outflow == self.port_b.h_outflow,
                    self.port_b.h_outflow == h_in_a]
        return [self.port_a.h_outflow == self.instream(self.port_b.h_outflow),
                self.port_b.h_outflow == h_in_a]

    def inlet_h(self):
        """Enthalpy of the fluid entering (smooth upwind of both ports; ``port_a``'s
        when the flow cannot reverse)."""
        if not self.allow_flow_reversal:
            return self.instream(self.port_a.h_outflow)
        return upstream_mix(self.m_flow, self.instream(self.port_a.h_outflow),
                            self.instream(self.port_b.h_outflow))


class PartialVolumeTwoPort(PartialTwoPort):
    """A two-port holding a well-mixed coolant volume ``V`` at temperature ``T``.

    Adds the state ``T`` (K), the parameter ``V`` (m3) and the stream
    equations (fluid leaves at ``T`` through either port). A leaf writes the
    momentum law and calls :meth:`energy_balance` with its heat flows.
    """

    partial = True

    def __init__(self, name, medium, V, T_start, allow_flow_reversal=True):
        super().__init__(name, medium, allow_flow_reversal)
        self.V = self.parameter("V", V, unit="m3", min=1e-12, max=10.0,
                                description="coolant volume")
        self.T = self.variable("T", start=T_start, unit="K", nominal=300.0,
                               description="coolant temperature (well mixed)")
        self.boiling_margin = boiling_margin(self, medium)

    def energy_balance(self, Q_flow=0.0):
        """``rho V cp der(T) = sum max(m_i, 0) (h_in_i - h) + Q_flow``; with
        ``allow_flow_reversal=False``, ``m_flow (h_in_a - h) + Q_flow`` (exact upwinding)."""
        md = self.medium
        M = md.rho(self.T) * self.V
        if self.allow_flow_reversal:
            rhs = volume_energy_balance(md, M, self.T, [
                (self.port_a.m_flow, self.instream(self.port_a.h_outflow)),
                (self.port_b.m_flow, self.instream(self.port_b.h_outflow))], Q_flow)
        else:
            rhs = Q_flow + self.m_flow * (self.instream(self.port_a.h_outflow) - md.h(self.T))
        eqs = [
            self.port_a.h_outflow == md.h(self.T),
            self.port_b.h_outflow == md.h(self.T),
            # energy balance
            M * md.cp * der(self.T) == rhs,
        ]
        # at the lower pressure: where the volume's coolant would boil first
        return eqs + boiling_margin_equation(self.boiling_margin, md, self.T,
                                             ca.fmin(self.port_a.p, self.port_b.p))


def boiling_margin(component, medium, suffix=""):
    """Declare ``boiling_margin<suffix>`` (K) on ``component`` if ``medium`` has a boiling
    line (:attr:`Medium.boils`): its boiling temperature minus the coolant's, bounded
    below by 0, so a run where the coolant boils warns. Returns the symbol, or None."""
    if not medium.boils:
        return None
    return component.variable(
        "boiling_margin" + suffix, start=20.0, unit="K", nominal=10.0, min=0.0,
        description="boiling temperature at the volume's lowest pressure minus its "
                    "temperature (below 0 the coolant boils, which the model does not "
                    "resolve)")


def boiling_margin_equation(margin, medium, T, p):
    """``[margin == T_sat(p) - T]``, or ``[]`` where :func:`boiling_margin` declared none."""
    return [] if margin is None else [margin == medium.T_sat(p) - T]


def heat_port(component, name="heat_port"):
    """Declare a THERMAL port through which heat flows into the coolant."""
    return component.port(name, THERMAL, description="heat flow into the coolant")
