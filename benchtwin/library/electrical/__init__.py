"""Analog electrical parts (connector: potential ``v`` V, current ``i`` A into the part).

Enough to drive a cooling system's electric pump or fan, or to load an engine
with a generator: resistor (with an optional heat port), capacitor, inductor,
a variable conductance (a load bank), a switch (a relay), a diode, ground,
sources, meters, a battery and a permanent-magnet DC machine (motor or
generator).
Every circuit needs a :class:`Ground`.
"""

from .basic import EMF, Capacitor, Ground, Inductor, Resistor, Switch, VariableConductor
from .interfaces import OnePort, TwoPin
from .machines import DCMotor
from .semiconductors import Diode
from .sensors import CurrentSensor, VoltageSensor
from .sources import ConstantCurrent, ConstantVoltage, SignalCurrent, SignalVoltage
from .storage import Battery

__all__ = ["Ground", "Resistor", "VariableConductor", "Switch", "Capacitor", "Inductor", "EMF", "ConstantVoltage",
           "SignalVoltage", "ConstantCurrent", "SignalCurrent", "VoltageSensor",
           "CurrentSensor", "Battery", "DCMotor", "Diode", "OnePort", "TwoPin"]
