"""Emitters: a sprinkler, hydrant or leak discharging from a junction to the open air.

An emitter on a junction at elevation ``z`` passes

    Q = C p^gamma,     p = H - z   (pressure head, m)

out of the network (Rossman et al. 2020, section 3.1 "Emitters"; EPANET's
EMITTER EXPONENT is ``gamma``, 0.5 by default, an orifice). EPANET 2.2
writes it as a head loss through a fictitious pipe from the junction to a
reservoir at the junction's elevation, ``p = K Q |Q|^(n - 1)`` with ``n =
1 / gamma`` and ``K = C^-n`` (``hydcoeffs.c:emitterheadloss``), and so does
this part: the law is odd in ``Q``, so a junction under negative
pressure draws air-side water *in* (EPANET 2.2 has no backflow switch;
2.3 added one).

Near zero flow ``|Q|`` is rounded as in the pipe laws (``losses.smooth_abs``).
"""

from ...components import HYDRAULIC, Component
from .interfaces import WATER
from .losses import smooth_abs

#: m3/s, EPANET's first guess of an emitter's flow (1 cfs)
Q_FIRST_GUESS = 0.3048 ** 3


class Emitter(Component):
    """An outflow ``Q = C p^gamma`` (m3/s) at the pressure head ``p`` (m) of the node it joins.

    Connect ``port`` to a junction's port. ``m_flow`` (kg/s) is the mass
    flow from the junction into the emitter (out of the network).

    Parameters
    ----------
    coefficient : m3/s per m^gamma, discharge coefficient ``C`` (> 0)
    exponent : -, pressure exponent ``gamma`` (> 0; 0.5 for an orifice)
    Q_start : m3/s, first guess of the flow
    """

    def __init__(self, name, *, coefficient, exponent=0.5, fluid=WATER, Q_start=Q_FIRST_GUESS):
        super().__init__(name)
        self.fluid = fluid
        self.port = self.port("port", HYDRAULIC)
        self.coefficient = self.parameter("coefficient", coefficient, unit="m3/s/m^gamma",
                                          min=1e-300, description="discharge coefficient C")
        self.exponent = self.parameter("exponent", exponent, unit="1", min=1e-6,
                                       description="pressure exponent gamma")
        self.m_flow = self.variable("m_flow", start=fluid.rho * Q_start, unit="kg/s",
                                    nominal=max(fluid.rho * Q_start, 1e-3),
                                    description="mass flow out of the network")

    @property
    def Q(self):
        """Volumetric outflow (m3/s), an expression."""
        return self.m_flow / self.fluid.rho

    def equations(self):
        f = self.fluid
        n = 1.0 / self.exponent
        Q = self.Q
        # pressure head = C^-n Q |Q|^(n-1): EPANET's emitter head loss
        loss = self.coefficient ** (-n) * Q * smooth_abs(Q) ** (n - 1.0)
        return [self.port.m_flow == self.m_flow,
                (self.port.p - f.p_ambient) / f.rho_g - loss]
