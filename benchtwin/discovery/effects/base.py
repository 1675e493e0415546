"""What a catalogue effect is: a named physical hypothesis that modifies a model.

An :class:`Effect` says whether and where it attaches to a system
(:meth:`Effect.attach`, an :class:`Attachment` naming components and ports),
how it changes the model (build ``options`` the example understands, or a
``graft`` onto the built component tree: new components connected to
existing ports), and which few parameters it brings (:meth:`Effect.free`,
with physical start values and bounds). The workflow adds it, recalibrates
and scores it against the others.
"""

import inspect
from dataclasses import dataclass, field


@dataclass
class Attachment:
    """Where an effect goes in the component graph."""

    where: str                        # one sentence for the report
    components: list = field(default_factory=list)
    ports: list = field(default_factory=list)

    def as_dict(self):
        return {"where": self.where, "components": self.components, "ports": self.ports}


class Effect:
    """Base of every catalogue effect.

    Class attributes
    ----------------
    id : str
        Catalogue name (``radiator_fouling``).
    title : str
    physics : str
        What the hypothesis says, with the law it adds.
    signals : tuple of str
        Kinds of measured signal it changes: ``temperature``, ``flow``, ``speed``.
    """

    id = ""
    title = ""
    physics = ""
    signals = ()

    def attach(self, subject):
        """An :class:`Attachment` if the effect applies to ``subject``, else None."""
        raise NotImplementedError

    def options(self, subject):
        """Build options that add the effect (``{}`` if it is grafted or a parameter)."""
        return {}

    def graft(self, system, subject):
        """Modify the built component tree in place (default: nothing)."""

    def free(self, subject, info):
        """The effect's parameters to estimate: a list of :class:`~..model.Free`."""
        raise NotImplementedError

    def readout(self, values, subject):
        """Derived quantities for the report from the fitted ``values`` ({path: value})."""
        return {}

    def describe(self):
        return {"id": self.id, "title": self.title, "physics": self.physics,
                "signals": list(self.signals)}


def accepts_option(module, name):
    """True if ``module.build`` takes the keyword ``name``."""
    try:
        sig = inspect.signature(module.build)
    except (TypeError, ValueError):
        return False
    return name in sig.parameters


def find_components(system, class_names):
    """``[(path, component)]`` of the components whose class name is in ``class_names``."""
    names = set(class_names)
    return [(c.path, c) for c in system.walk() if type(c).__name__ in names and c.path]


def parameter_value(component, name):
    decl = component.parameters.get(name)
    return None if decl is None else float(decl.value)


def connected_to(system, port):
    """Paths of the ports joined to ``port`` anywhere in ``system``."""
    out = []
    for comp in system.walk():
        for group in comp.connections:
            if any(p is port for p in group):
                out += [p.path for p in group if p is not port]
    return out


def column_kind(column):
    """Signal kind of a measured column from its unit suffix."""
    if column.endswith("_K"):
        return "temperature"
    if column.endswith("_m3_s") or column.endswith("_kg_s"):
        return "flow"
    if column.endswith("_rad_s") or column.endswith("_rpm"):
        return "speed"
    return "other"
