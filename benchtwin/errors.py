"""Errors raised by benchtwin.

Every error carries a short code (``BT1xx`` modelling, ``BT2xx`` structure,
``BT3xx`` numerics, ``BT4xx`` input files) and a message that names the
component, port, variable or file line involved and says how to fix it.
Each class also subclasses the matching builtin, so ``except ValueError``
keeps working.
"""


class BenchtwinError(Exception):
    """Base class of every benchtwin error."""

    code = "BT000"

    def __init__(self, message, *, hint=None, **details):
        self.details = details
        self.message, self.hint = message, hint
        text = f"[{self.code}] {message}"
        if hint:
            text += f"\n  fix: {hint}"
        super().__init__(text)


class ModelDefinitionError(BenchtwinError, ValueError):
    """A component, parameter or variable is declared wrongly."""

    code = "BT101"


class ParameterRangeError(ModelDefinitionError):
    """A parameter value lies outside its declared valid range."""

    code = "BT102"


class ConnectionError_(BenchtwinError, TypeError):
    """Ports that cannot be joined (different domains, two outputs...)."""

    code = "BT103"


class UnbalancedComponentError(ModelDefinitionError):
    """A non-partial component has more or fewer equations than unknowns."""

    code = "BT104"


class StructuralError(BenchtwinError, ValueError):
    """The flat system is structurally singular (over- or under-determined)."""

    code = "BT201"

    def __init__(self, message, *, report=None, **kw):
        self.report = report
        super().__init__(message, **kw)


class NetworkReferenceError(StructuralError):
    """A potential network (e.g. hydraulic) has no reference (e.g. pressure)."""

    code = "BT202"


class IndexReductionError(StructuralError):
    """Index reduction failed to produce an index-1 system."""

    code = "BT203"


class InitializationError(BenchtwinError, RuntimeError):
    """No consistent initial point was found."""

    code = "BT301"


class SimulationError(BenchtwinError, RuntimeError):
    """The integrator failed."""

    code = "BT302"


class BoundWarning(UserWarning):
    """A result leaves the bounds a model declared for a variable (a flow declared
    one-way, ``allow_flow_reversal=False``, that reverses): the model's assumption
    does not hold there, so its equations do not describe what was simulated."""


class RebuildWarning(UserWarning):
    """A simulation failed with the fast structure and was rerun with the robust one
    (potentials kept as algebraic unknowns, ``structure(..., keep_potentials=True)``):
    the result is valid; the warning says why the run took longer."""


class InitialValueWarning(UserWarning):
    """A variable's ``fixed`` asks what the build cannot give: ``fixed=True`` on a variable
    that an equation determines (its start is only a guess), or ``fixed=False`` on a state
    (its start is its initial value all the same: benchtwin has no initial equations)."""


class OpenInputWarning(UserWarning):
    """An input of a component inside the system is connected to nothing and the run was
    given no value for it: it holds its start value throughout (a pump's speed left at
    0 rpm). Connect it, or give it by path in ``inputs=``."""


class EventWarning(UserWarning):
    """A steady state lies past the zero of an event's condition (a thermo-switch's
    coolant above its switch-on temperature with the switch still off): a run reaching
    it would have fired that event, so it holds only for the discrete values as given."""


class NaNWarning(UserWarning):
    """A result holds NaN values: an expression was evaluated outside its domain (a
    square root or logarithm of a negative number) where the integrator does not look."""


class HydraulicWarning(UserWarning):
    """A steady network's solution that EPANET warns of: a pump or a valve short of what
    it was set to do (EPANET's warnings 4 and 5), negative pressures (6)."""


class NegativePressureWarning(HydraulicWarning):
    """A steady network has junctions with a demand whose head is below their elevation:
    the supply cannot lift the water there (EPANET's warning 6, "Negative pressures")."""


class InputError(BenchtwinError, ValueError):
    """Inputs or parameters given to a simulation are wrong."""

    code = "BT303"


def wrong_kind(call, takes, value, hint="pass the system object itself"):
    """The :class:`InputError` of ``call`` given ``value`` where it ``takes`` another kind
    of object ("build() takes a Component, got int 42")."""
    return InputError(f"{call} takes {takes}, got {type(value).__name__} {value!r:.40}",
                      hint=hint)


class DataFileError(BenchtwinError, ValueError):
    """A data or network file cannot be read (names file and line)."""

    code = "BT401"

    def __init__(self, message, *, path=None, line=None, **kw):
        self.path = path
        self.line = line
        where = ""
        if path is not None:
            where = f"{path}"
            if line is not None:
                where += f":{line}"
            where += ": "
        super().__init__(where + message, **kw)
