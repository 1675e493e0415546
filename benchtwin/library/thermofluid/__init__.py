"""Cooling circuits: incompressible coolant with enthalpy streams (THERMOFLUID ports).

Connector: pressure ``p`` (Pa), mass flow ``m_flow`` (kg/s, positive into the
part), stream ``h_outflow`` (J/kg, ``h = cp (T - T_ref)``). Every network
needs a pressure reference (:class:`ExpansionTank` or :class:`Reservoir`);
three or more connected ports form an ideal mixing junction.
"""

from .friction import colebrook, darcy_weisbach_dp, friction_factor  # noqa: F401
from .heat_exchangers import (EngineJacket, HeatExchanger, Radiator,  # noqa: F401
                              crossflow_unmixed_effectiveness)
from .interfaces import PartialTwoPort, PartialVolumeTwoPort  # noqa: F401
from .junctions import MixingVolume  # noqa: F401
from .media import UNIT_MEDIUM, WATER_GLYCOL, WATER_GLYCOL_VARIABLE, Medium  # noqa: F401
from .saturation import (WATER_MOLE_FRACTION_50_50, water_saturation_pressure,  # noqa: F401
                         water_saturation_temperature)
from .pipes import Hose, Pipe  # noqa: F401
from .pumps import Pump, ShaftPump  # noqa: F401
from .sensors import TemperatureSensor, VolumeFlowSensor  # noqa: F401
from .sources import (Ambient, ExpansionTank, Fan, MassFlowSource, Reservoir,  # noqa: F401
                      ShaftFan)
from .valves import CheckValve, Thermostat, Valve  # noqa: F401
