"""The simplified engine of the method: a mean effective pressure scaled by the feed.

The indicated pressure is ``p_i = g p_me``: the mean effective pressure at
full feed ``p_me`` (Pa) times the feed factor ``g`` (the opening of the
virtual throttle, set by the feed regulator). Its mean torque on the
crankshaft is ``tau = p_i V_d / (pi strokes)``. The indicator-diagram
cylinder can replace it later at the same rotational flange.

Normalization of the method's balance equation (1),
``T du/dt = pi s - pi_fr s - n0 (s - 1) max(1, s)`` with ``s = w / w0``:
pressures are divided by the reference pressure ``p0`` that gives the
nominal power ``N0`` at ``w0`` (:func:`reference_pressure`), and
``T = J w0^2 / (2 N0)`` is the run-up time (:func:`run_up_time`).
"""

import math

from ...components import ROTATIONAL, Component
from ...errors import ModelDefinitionError


def run_up_time(J, w0, N0):
    """Characteristic run-up time ``T = J w0^2 / (2 N0)`` (s) of equation (1)."""
    return J * w0 ** 2 / (2.0 * N0)


def reference_pressure(N0, w0, V_d, strokes=4):
    """Mean effective pressure ``p0`` (Pa) that delivers ``N0`` (W) at ``w0`` (rad/s)."""
    return N0 * math.pi * strokes / (V_d * w0)


class SimplifiedEngine(Component):
    """Engine torque ``tau = g p_me V_d / (pi strokes)`` driving ``flange``.

    Connectors: ``flange``; input ``g`` (feed factor, 1 = full feed).
    Variables: ``tau`` (N.m, indicated torque), ``P`` (W, indicated power).

    Parameters
    ----------
    V_d : m3, total displacement
    p_me : Pa, indicated mean effective pressure at full feed
    strokes : 2 or 4
    """

    def __init__(self, name, *, V_d, p_me, strokes=4):
        super().__init__(name)
        if strokes not in (2, 4):
            raise ModelDefinitionError(f"{name}: strokes must be 2 or 4, got {strokes}")
        self.flange = self.port("flange", ROTATIONAL, description="crankshaft")
        self.g = self.input("g", unit="1", description="feed factor")
        self.V_d = self.parameter("V_d", V_d, unit="m3", min=1e-9, description="displacement")
        self.p_me = self.parameter("p_me", p_me, unit="Pa", min=0.0,
                                   description="indicated mean effective pressure at full feed")
        self.strokes = strokes
        self.tau = self.variable("tau", unit="N.m", nominal=100.0, description="indicated torque")
        self.P = self.variable("P", unit="W", nominal=1e4, description="indicated power")

    def equations(self):
        return [
            self.tau == self.g * self.p_me * self.V_d / (math.pi * self.strokes),
            self.flange.tau == -self.tau,  # drives the crankshaft
            self.P == self.tau * self.flange.w,
        ]
