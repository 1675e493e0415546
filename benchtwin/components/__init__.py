"""The modelling language: declarations, port domains, components, connect()."""

from .component import Component, Equation, Event, connect, eq, set_parameters
from .ports import (DOMAINS, ELECTRICAL, GAS, HYDRAULIC, ROTATIONAL, THERMAL, THERMOFLUID,
                    TRANSLATIONAL, Domain, Port, SignalPort)
from .variables import Discrete, Parameter, Variable, der, time

__all__ = ["Component", "Equation", "Event", "connect", "eq", "set_parameters", "der", "time", "Domain",
           "Port", "SignalPort", "Parameter", "Variable", "Discrete", "DOMAINS", "HYDRAULIC",
           "THERMOFLUID", "THERMAL", "ROTATIONAL", "TRANSLATIONAL", "ELECTRICAL", "GAS"]
