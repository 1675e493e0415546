"""A battery: open-circuit voltage falling with the state of charge, internal resistance."""

from ...components import der
from .interfaces import OnePort


class Battery(OnePort):
    """Battery with ``v = V_oc(SOC) + R_i i`` and ``der(SOC) = i / (3600 capacity)``.

    ``V_oc = V_empty + (V_full - V_empty) SOC``, linear between the empty and
    the full cell. ``i`` flows into ``p``: positive charges, negative
    discharges (a battery feeding a load has ``i < 0`` and ``v < V_oc``).

    Parameters
    ----------
    V_full, V_empty : float, V
        Open-circuit voltage at SOC = 1 and 0 (``V_empty <= V_full``).
    R_i : float, Ohm, >= 0
        Internal resistance.
    capacity : float, A.h, > 0
        Charge between empty and full.
    SOC_start : float, 1, [0, 1]

    Variables: ``v`` (V), ``i`` (A), ``SOC`` (1), ``V_oc`` (V), ``LossPower`` (W,
    ``R_i i^2``, the heat of the internal resistance).
    """

    def __init__(self, name, *, V_full, V_empty, R_i, capacity, SOC_start=1.0):
        super().__init__(name, v_start=V_full, v_nominal=max(abs(V_full), 1.0))
        self.V_full = self.parameter("V_full", V_full, unit="V", min=0.0,
                                     description="open-circuit voltage when full")
        self.V_empty = self.parameter("V_empty", V_empty, unit="V", min=0.0, max=V_full,
                                      description="open-circuit voltage when empty")
        self.R_i = self.parameter("R_i", R_i, unit="Ohm", min=0.0,
                                  description="internal resistance")
        self.capacity = self.parameter("capacity", capacity, unit="A.h", min=1e-9,
                                       description="charge from empty to full")
        self.SOC = self.variable("SOC", start=SOC_start, unit="1", fixed=True, min=0.0,
                                 max=1.0, description="state of charge")
        self.V_oc = self.variable("V_oc", start=V_full, unit="V", nominal=abs(V_full) or 1.0,
                                  description="open-circuit voltage")
        self.LossPower = self.variable("LossPower", unit="W", nominal=10.0,
                                       description="heat of the internal resistance")
        if not 0.0 <= SOC_start <= 1.0:
            from ...errors import ModelDefinitionError
            raise ModelDefinitionError(f"{name}: SOC_start = {SOC_start} is outside [0, 1]",
                                       hint="give the state of charge as a fraction")

    def equations(self):
        return OnePort.equations(self) + [
            self.V_oc == self.V_empty + (self.V_full - self.V_empty) * self.SOC,
            self.v == self.V_oc + self.R_i * self.i,
            # 3600 s per hour: capacity is in A.h
            3600.0 * self.capacity * der(self.SOC) == self.i,
            self.LossPower == self.R_i * self.i * self.i,
        ]
