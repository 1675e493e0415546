"""A switch with hysteresis: a thermo-switch, a pressure switch, a relay."""

from ...components import Component
from ...errors import ModelDefinitionError


class Hysteresis(Component):
    """Two-level output switched by its input with hysteresis.

    ``y = y_on`` from the moment ``u`` rises through ``u_high`` until it falls
    through ``u_low``, ``y_off`` otherwise. Each switch is an event located
    by the integrator, so ``y`` changes exactly at the thresholds; between
    switches the output is constant. Discrete ``on`` (0 or 1) holds the state.

    Parameters
    ----------
    u_low, u_high : float
        Switch-off and switch-on thresholds, ``u_low < u_high``, in ``u_unit``.
    y_off, y_on : float
        The output's two levels, in ``unit`` (default 0 and 1).
    on_start : bool
        The state at the start (default off). Started on with ``u`` below
        ``u_low`` (or off above ``u_high``), it keeps its state until the next
        threshold crossing.
    unit, u_unit : str
        Units of the output and the input.
    """

    def __init__(self, name, *, u_low, u_high, y_off=0.0, y_on=1.0, on_start=False, unit="1",
                 u_unit="1"):
        super().__init__(name)
        if not u_low < u_high:
            raise ModelDefinitionError(
                f"{name}: u_low ({u_low}) must be below u_high ({u_high})",
                hint="give the switch-off threshold below the switch-on threshold")
        self.u = self.input("u", unit=u_unit, description="switching signal")
        self.y = self.output("y", unit=unit, start=y_on if on_start else y_off,
                             description="y_on while on, y_off while off")
        self.u_low = self.parameter("u_low", u_low, unit=u_unit, description="switch-off level")
        self.u_high = self.parameter("u_high", u_high, unit=u_unit, description="switch-on level")
        self.y_off = self.parameter("y_off", y_off, unit=unit, description="output while off")
        self.y_on = self.parameter("y_on", y_on, unit=unit, description="output while on")
        self.on = self.discrete("on", 1.0 if on_start else 0.0, description="1 while on")
        # while off, u rising through u_high switches on; while on, u falling through u_low
        # switches off (the other condition is held at zero, so it cannot fire)
        self.event((1 - self.on) * (self.u - self.u_high), direction=+1,
                   update={self.on: 1.0}, label="switch on")
        self.event(self.on * (self.u_low - self.u), direction=+1,
                   update={self.on: 0.0}, label="switch off")

    def equations(self):
        return [self.y == self.y_off + (self.y_on - self.y_off) * self.on]
