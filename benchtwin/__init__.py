"""benchtwin: acausal modelling of engines and cooling systems, solved with CasADi."""

from .components import (ELECTRICAL, GAS, HYDRAULIC, ROTATIONAL, THERMAL, THERMOFLUID,
                         TRANSLATIONAL, Component, connect, der, eq, time)
from .solver import build, flatten, simulate, steady_state, structure
from .solver.dimensions import check_units
from .solver.inputs import Table

__version__ = "0.1.0"

__all__ = ["Component", "connect", "der", "eq", "time", "simulate", "build", "flatten",
           "structure", "steady_state", "check_units", "Table", "HYDRAULIC", "THERMOFLUID", "THERMAL",
           "ROTATIONAL", "TRANSLATIONAL", "ELECTRICAL", "GAS"]
