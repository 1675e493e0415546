"""Local balance check of a component (Modelica's balanced-model rule).

A component is balanced when its equations, including those of its
subcomponents and its internal connections, number exactly its unknowns
less the flow variables and input signals of its own interface (these are
fixed by whatever it is connected to).
"""

from ..components.ports import Port, SignalPort
from ..errors import UnbalancedComponentError
from .flatten import equation_count, flatten


def interface_ports(comp):
    """Ports through which ``comp`` meets the outside: own and exposed."""
    return list(comp.ports.values()) + list(comp.exposed.values())


def balance_counts(comp):
    """Return ``(n_equations, n_unknowns, flat)`` for ``comp`` seen from outside."""
    iface = set(interface_ports(comp))
    flat = flatten(comp, interface=iface)
    n_unknown = len(flat.variables)
    for p in iface:
        if isinstance(p, Port):
            n_unknown -= 1  # its flow is set by the connection outside
        elif isinstance(p, SignalPort) and p.direction == "input":
            n_unknown -= 1
    return len(flat.equations), n_unknown, flat


def leaf_counts(comp):
    """``(n_equations, n_unknowns)`` of a component without children, counted directly."""
    n_unknown = len(comp.variables)
    for p in comp.ports.values():
        n_unknown += len(p.variables)
        if isinstance(p, Port) or p.direction == "input":
            n_unknown -= 1  # a flow, or an input: set from outside
    return equation_count(comp), n_unknown


def check_component_balance(comp):
    """Raise :class:`UnbalancedComponentError` naming ``comp`` if unbalanced."""
    if not comp.children and not comp.connections:
        n_eq, n_unk = leaf_counts(comp)  # the common case, without a flatten
        if n_eq == n_unk:
            return
    n_eq, n_unk, flat = balance_counts(comp)
    if n_eq == n_unk:
        return
    own = [v.path for v in flat.variables]
    more = "more" if n_eq > n_unk else "fewer"
    raise UnbalancedComponentError(
        f"{type(comp).__name__} '{comp.label}' has {n_eq} equations for {n_unk} unknowns "
        f"({abs(n_eq - n_unk)} {more} equations than unknowns). Unknowns: {', '.join(own[:20])}"
        + ("..." if len(own) > 20 else "")
        + ". Port flows and input signals are counted as set from outside.",
        hint="add the missing equation (or remove the extra one), or declare the class "
             "`partial = True` if it is a base meant to be extended",
        component=comp.label, n_equations=n_eq, n_unknowns=n_unk)
