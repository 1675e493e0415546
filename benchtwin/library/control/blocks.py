"""Static signal blocks: gain, weighted sum, limiter, and a first-order lag."""

import casadi as ca

from ...components import Component, der
from ...errors import ModelDefinitionError
from .interfaces import SISO


class Gain(SISO):
    """``y = k u``."""

    def __init__(self, name, *, k, unit="1"):
        super().__init__(name, unit)
        self.k = self.parameter("k", k, description="gain")

    def equations(self):
        return [self.y == self.k * self.u]


class Add(Component):
    """Weighted sum ``y = sum_i w_i u_i`` of ``len(weights)`` inputs ``u1, u2, ...``.

    Parameters
    ----------
    weights : sequence of float
        One weight per input, e.g. ``(1, -1)`` for a difference.
    """

    def __init__(self, name, *, weights=(1.0, 1.0), unit="1"):
        super().__init__(name)
        if len(weights) < 1:
            raise ModelDefinitionError(f"{name}: Add needs at least one weight",
                                       hint="pass weights=(1, -1) for u1 - u2")
        self.inputs = [self.input(f"u{i + 1}", unit=unit) for i in range(len(weights))]
        for i, u in enumerate(self.inputs):
            setattr(self, f"u{i + 1}", u)
        self.weights = [self.parameter(f"w{i + 1}", w, description=f"weight of u{i + 1}")
                        for i, w in enumerate(weights)]
        self.y = self.output("y", unit=unit)

    def equations(self):
        return [self.y == sum(w * u for w, u in zip(self.weights, self.inputs))]


class Limiter(SISO):
    """``y = min(max(u, y_min), y_max)``; ``y_min < y_max``."""

    def __init__(self, name, *, y_min, y_max, unit="1"):
        super().__init__(name, unit)
        if not y_min < y_max:
            raise ModelDefinitionError(f"{name}: y_min ({y_min}) must be below y_max ({y_max})",
                                       hint="swap the limits")
        self.y_min = self.parameter("y_min", y_min, unit=unit, description="lower limit")
        self.y_max = self.parameter("y_max", y_max, unit=unit, description="upper limit")

    def equations(self):
        return [self.y == ca.fmin(ca.fmax(self.u, self.y_min), self.y_max)]


class FirstOrder(SISO):
    """Lag ``T der(y) = k u - y`` (T in s, > 0)."""

    def __init__(self, name, *, T, k=1.0, y_start=0.0, unit="1"):
        super().__init__(name, unit, y_start)
        self.T = self.parameter("T", T, unit="s", min=1e-12, description="time constant")
        self.k = self.parameter("k", k, description="static gain")
        self.x = self.variable("x", start=y_start, unit=unit, description="lagged value")

    def equations(self):
        return [self.T * der(self.x) == self.k * self.u - self.x, self.y == self.x]
