"""Port domains: one connector per physical domain, chosen once.

Sign rule (every domain): a flow variable is positive when the quantity
flows *into* the component through that port. At a connection set the
potentials are equal and the flows sum to zero.

Right: a pipe from ``port_a`` to ``port_b`` carrying 1 kg/s forward has
``port_a.m_flow = +1`` and ``port_b.m_flow = -1``.
Wrong: ``port_b.m_flow = +1`` (that would be flow entering at both ends).

Stream variables (``h_outflow``, ``X_outflow``) carry the value a fluid
*would have if it left* the component through that port; the value arriving
is ``instream(port.h_outflow)``, mixed at the connection set (Modelica's
stream connector semantics).
"""

from dataclasses import dataclass, field

from .variables import Variable


@dataclass(frozen=True)
class Domain:
    """A port domain.

    Attributes
    ----------
    name : str
    potential : tuple (name, unit, nominal, start)
    flow : tuple (name, unit, nominal)
    streams : tuple of (name, unit, nominal, start)
    needs_reference : bool
        True where the potential is only defined relative to a reference (a
        hydraulic pressure level): every connected network of the domain
        must contain a port declared as reference.
    reference_hint : str
        How to fix a network without one, for the error message.
    reference_name, level_name : str
        What the error calls the reference and what it leaves undetermined
        ("pressure reference", "pressure level"; a circuit's "ground",
        "potential level").
    """

    name: str
    potential: tuple
    flow: tuple
    streams: tuple = field(default=())
    needs_reference: bool = False
    reference_hint: str = ""
    reference_name: str = "pressure reference"
    level_name: str = "pressure level"


HYDRAULIC = Domain("hydraulic", ("p", "Pa", 1e5, 1e5), ("m_flow", "kg/s", 1.0),
                   needs_reference=True,
                   reference_hint="connect a pressure reference (an expansion tank, "
                                  "reservoir or fixed-pressure boundary) to it")
#: hydraulic port carrying specific enthalpy (cooling circuits)
THERMOFLUID = Domain("thermofluid", ("p", "Pa", 1e5, 1e5), ("m_flow", "kg/s", 1.0),
                     streams=(("h_outflow", "J/kg", 1e5, 0.0),),
                     needs_reference=True, reference_hint=HYDRAULIC.reference_hint)
THERMAL = Domain("thermal", ("T", "K", 300.0, 293.15), ("Q_flow", "W", 1e3))
ROTATIONAL = Domain("rotational", ("w", "rad/s", 100.0, 0.0), ("tau", "N.m", 10.0))
TRANSLATIONAL = Domain("translational", ("v", "m/s", 1.0, 0.0), ("f", "N", 10.0))
#: a circuit's potentials are fixed only against a ground, as a network's pressures are
#: against a tank
ELECTRICAL = Domain("electrical", ("v", "V", 1.0, 0.0), ("i", "A", 1.0), needs_reference=True,
                    reference_hint="connect a Ground (benchtwin.library.electrical.Ground) "
                                   "to it", reference_name="ground",
                    level_name="potential level")
GAS = Domain("gas", ("p", "Pa", 1e5, 1e5), ("m_flow", "kg/s", 0.01),
             streams=(("h_outflow", "J/kg", 3e5, 3e5), ("X_outflow", "1", 1.0, 0.0)),
             needs_reference=False)

DOMAINS = {d.name: d for d in (HYDRAULIC, THERMOFLUID, THERMAL, ROTATIONAL,
                               TRANSLATIONAL, ELECTRICAL, GAS)}


class Port:
    """A physical port: one potential, one flow and the domain's streams.

    The variables are attributes named as in the domain (``port.p``,
    ``port.m_flow``, ``port.h_outflow``), each a CasADi symbol.
    """

    def __init__(self, name, owner, domain, reference=False, description=""):
        self.name = name
        self.owner = owner
        self.domain = domain
        self.reference = reference
        self.description = description
        self.variables = []
        pname, punit, pnom, pstart = domain.potential
        self._add(pname, punit, pnom, pstart)
        fname, funit, fnom = domain.flow
        self._add(fname, funit, fnom, 0.0).is_flow = True
        for sname, sunit, snom, sstart in domain.streams:
            self._add(sname, sunit, snom, sstart).is_stream = True

    def _add(self, var, unit, nominal, start):
        v = Variable(f"{self.name}.{var}", self.owner, start, unit, nominal)
        v.port = self
        self.variables.append(v)
        setattr(self, var, v.sym)
        return v

    @property
    def potential_var(self):
        return self.variables[0]

    @property
    def flow_var(self):
        return self.variables[1]

    @property
    def stream_vars(self):
        return self.variables[2:]

    @property
    def path(self):
        return f"{self.owner.path}.{self.name}" if self.owner.path else self.name

    def __repr__(self):
        return f"<{self.domain.name} port {self.path}>"


class SignalPort:
    """A causal signal port (``direction`` 'input' or 'output') with one variable."""

    def __init__(self, name, owner, direction, unit="1", start=0.0, nominal=1.0,
                 description=""):
        self.name = name
        self.owner = owner
        self.direction = direction
        self.domain = None
        self.reference = False
        v = Variable(name, owner, start=start, unit=unit, nominal=nominal,
                     description=description)
        v.port = self
        self.variables = [v]
        self.value = v.sym

    @property
    def var(self):
        return self.variables[0]

    @property
    def path(self):
        return f"{self.owner.path}.{self.name}" if self.owner.path else self.name

    def __repr__(self):
        return f"<signal {self.direction} {self.path}>"
