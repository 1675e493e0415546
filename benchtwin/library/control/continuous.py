"""PID and PI regulators with output limits and back-calculation anti-windup.

Both regulators act on the control error ``e = u_s - u_m`` (setpoint minus
measurement). The integral part ``x_i`` is kept in output units, so its start
value is the output the regulator begins from. While the output is clamped,
back-calculation drives ``x_i`` towards the value that puts the unlimited
output just on the limit, with tracking time ``Tt`` (Astrom & Hagglund,
*Advanced PID Control*, ISA 2006, sec. 3.5); with ``anti_windup`` off the
integral keeps growing as long as the error persists (windup).
"""

import math

import casadi as ca

from ...components import Component, der
from ...errors import ModelDefinitionError


def gain_unit(unit, u_unit):
    """The unit of a gain from an error in ``u_unit`` to an output in ``unit``
    (``1/(rad/s)`` for a throttle position commanded by a speed error)."""
    if u_unit in ("", "1"):
        return unit
    below = u_unit if u_unit.replace("_", "").isalnum() else f"({u_unit})"
    return f"{unit}/{below}"


class PID(Component):
    """Limited PID regulator ``y = sat(k e + x_i + d)``.

    Connectors: inputs ``u_s`` (setpoint), ``u_m`` (measurement); output ``y``.
    States: ``x_i`` integral part (output units); ``x_d`` derivative-filter
    state (only when ``Td > 0``).

    Parameters
    ----------
    k : float
        Proportional gain (output per error unit; may be negative for a
        reverse-acting loop, not zero).
    Ti : float, s
        Integral time (> 0).
    Td : float, s
        Derivative time (>= 0; 0 omits the derivative part). The derivative
        acts on the measurement only (no setpoint kick) through a first-order
        filter of time constant ``Td / Nd``.
    y_min, y_max : float
        Output limits, ``y_min < y_max``.
    Tt : float, s, optional
        Anti-windup tracking time (default ``Ti``, or ``sqrt(Ti Td)`` with D).
    anti_windup : bool
        Back-calculation on (parameter ``aw`` = 1) or off (0); it can also be
        switched between runs with ``params={"<path>.aw": 0}``.
    y_start : float
        Start value of the integral part ``x_i``.
    um_start : float
        Start value of the derivative filter state ``x_d``: give the initial
        measurement, or the derivative part kicks at the start.
    unit : str
        Unit of the output.
    """

    def __init__(self, name, *, k, Ti, y_min, y_max, Td=0.0, Nd=10.0, Tt=None,
                 anti_windup=True, y_start=0.0, um_start=0.0, unit="1", u_unit="1"):
        super().__init__(name)
        if k == 0:
            raise ModelDefinitionError(f"{name}: the gain k must not be zero",
                                       hint="use a Constant source for a fixed output")
        if not y_min < y_max:
            raise ModelDefinitionError(f"{name}: y_min ({y_min}) must be below y_max ({y_max})",
                                       hint="swap the output limits")
        if Tt is None:
            Tt = math.sqrt(Ti * Td) if Td > 0 else Ti
        self.u_s = self.input("u_s", unit=u_unit, description="setpoint")
        self.u_m = self.input("u_m", unit=u_unit, description="measurement")
        self.y = self.output("y", unit=unit, start=y_start, description="limited output")
        self.k = self.parameter("k", k, unit=gain_unit(unit, u_unit),
                                description="proportional gain")
        self.Ti = self.parameter("Ti", Ti, unit="s", min=1e-12, description="integral time")
        self.y_min = self.parameter("y_min", y_min, unit=unit, description="lower output limit")
        self.y_max = self.parameter("y_max", y_max, unit=unit, description="upper output limit")
        self.Tt = self.parameter("Tt", Tt, unit="s", min=1e-12, description="tracking time")
        self.aw = self.parameter("aw", 1.0 if anti_windup else 0.0, min=0.0, max=1.0,
                                 description="anti-windup on (1) or off (0)")
        self.x_i = self.variable("x_i", start=y_start, unit=unit, description="integral part")
        self.has_d = Td > 0
        if self.has_d:
            self.Td = self.parameter("Td", Td, unit="s", min=0.0, description="derivative time")
            self.Nd = self.parameter("Nd", Nd, min=1e-3, description="derivative filter ratio")
            self.x_d = self.variable("x_d", start=um_start, unit=u_unit,
                                     description="filtered measurement (derivative part)")

    def unlimited(self):
        """The output before the limits, ``k e + x_i + d`` (an expression)."""
        e = self.u_s - self.u_m
        v = self.k * e + self.x_i
        if self.has_d:
            # d = -k Td s/(1 + s Td/Nd) u_m, realized with the filter state x_d
            v = v - self.k * self.Nd * (self.u_m - self.x_d)
        return v

    def equations(self):
        e = self.u_s - self.u_m
        v = self.unlimited()
        eqs = [
            self.y == ca.fmin(ca.fmax(v, self.y_min), self.y_max),
            # integral part with back-calculation towards the limit
            der(self.x_i) == self.k * e / self.Ti + self.aw * (self.y - v) / self.Tt,
        ]
        if self.has_d:
            eqs.append(self.Td / self.Nd * der(self.x_d) == self.u_m - self.x_d)
        return eqs


class PI(PID):
    """Limited PI regulator: :class:`PID` without the derivative part."""

    def __init__(self, name, *, k, Ti, y_min, y_max, Tt=None, anti_windup=True,
                 y_start=0.0, unit="1", u_unit="1"):
        super().__init__(name, k=k, Ti=Ti, y_min=y_min, y_max=y_max, Td=0.0, Tt=Tt,
                         anti_windup=anti_windup, y_start=y_start, unit=unit, u_unit=u_unit)
