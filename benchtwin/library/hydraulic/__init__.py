"""Isothermal water networks (connector ``HYDRAULIC``: pressure ``p`` Pa, ``m_flow`` kg/s into the part).

Nodes fix or balance heads, links carry flow between two nodes; switching
links (check valves, pumps, control valves) have a discrete ``status``;
emitters discharge from junctions to the open air.
"""

from .interfaces import (ACTIVE, CLOSED, OPEN, STATUS_NAMES, TEMPCLOSED, WATER, XFCV,  # noqa: F401
                         XHEAD, Fluid, LinkState, PartialLink, PartialNode)
from .emitters import Emitter  # noqa: F401
from .nodes import Junction, Reservoir, Tank  # noqa: F401
from .pipes import Pipe  # noqa: F401
from .pumps import PiecewiseCurve, PowerCurve, Pump  # noqa: F401
from .valves import FCV, GPV, PBV, PRV, PSV, TCV, PartialValve  # noqa: F401
