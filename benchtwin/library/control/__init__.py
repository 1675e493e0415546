"""Causal signal blocks: regulators, sources and static blocks.

Regulators act on ``e = u_s - u_m`` and saturate their output ``y`` with
back-calculation anti-windup. The feed (power) regulator of the engine bench
is a :class:`PID` whose output is the feed factor ``g`` in [0, 1]; the speed
regulator is a :class:`PI`; a thermo-switched fan is a :class:`Hysteresis`.
"""

from .blocks import Add, FirstOrder, Gain, Limiter
from .continuous import PI, PID
from .interfaces import SISO, SignalSource
from .sources import Constant, Ramp, Sine, Step, TimeTable
from .switching import Hysteresis

__all__ = ["PID", "PI", "Constant", "Step", "Ramp", "Sine", "TimeTable", "Gain", "Add", "Limiter",
           "FirstOrder", "Hysteresis", "SISO", "SignalSource"]
