"""Signal sources: constant, step, ramp, sine and time table.

Steps and table switches are events on time (``time - t_switch`` crossing
upwards), so the integrator stops and restarts exactly at each switch
instead of stepping blindly over a discontinuity. A switch at or before
``t = 0`` counts as already done; a run from a later start takes every switch
due by then at its start (see :meth:`~benchtwin.solver.Simulator.simulate`).
"""

import casadi as ca
import numpy as np

from ...components import time
from ...errors import ModelDefinitionError
from .interfaces import SignalSource


class Constant(SignalSource):
    """``y = k``."""

    def __init__(self, name, *, k, unit="1"):
        super().__init__(name, unit, k)
        self.k = self.parameter("k", k, unit=unit, description="constant output")

    def equations(self):
        return [self.y == self.k]


class Step(SignalSource):
    """``y = offset`` before ``start_time`` (s), ``offset + height`` from then on."""

    def __init__(self, name, *, height=1.0, offset=0.0, start_time=0.0, unit="1"):
        super().__init__(name, unit, offset)
        self.height = self.parameter("height", height, unit=unit, description="step height")
        self.offset = self.parameter("offset", offset, unit=unit, description="initial value")
        self.start_time = self.parameter("start_time", start_time, unit="s",
                                         description="time of the step")
        self.on = self.discrete("on", 1.0 if start_time <= 0 else 0.0,
                                description="1 once the step has happened")
        self.event(time - self.start_time, direction=+1, update={self.on: 1.0}, label="step")

    def equations(self):
        return [self.y == self.offset + self.height * self.on]


class Ramp(SignalSource):
    """Linear rise by ``height`` over ``duration`` (s) from ``start_time`` (s)."""

    def __init__(self, name, *, height=1.0, duration, offset=0.0, start_time=0.0, unit="1"):
        super().__init__(name, unit, offset)
        self.height = self.parameter("height", height, unit=unit, description="total rise")
        self.duration = self.parameter("duration", duration, unit="s", min=1e-12,
                                       description="rise time")
        self.offset = self.parameter("offset", offset, unit=unit, description="initial value")
        self.start_time = self.parameter("start_time", start_time, unit="s",
                                         description="start of the rise")

    def equations(self):
        # fraction of the rise done, clipped to [0, 1]: continuous, kinks only
        f = ca.fmin(ca.fmax((time - self.start_time) / self.duration, 0.0), 1.0)
        return [self.y == self.offset + self.height * f]


class Sine(SignalSource):
    """``y = offset + amplitude sin(2 pi f (t - start_time) + phase)`` from ``start_time``
    (s), ``offset`` before it.

    Parameters: ``amplitude``, ``f`` (Hz, > 0), ``phase`` (rad), ``offset``,
    ``start_time`` (s); all in the output's ``unit`` but f, phase and start_time.
    """

    def __init__(self, name, *, amplitude, f, phase=0.0, offset=0.0, start_time=0.0,
                 unit="1"):
        super().__init__(name, unit, offset)
        self.amplitude = self.parameter("amplitude", amplitude, unit=unit,
                                        description="amplitude")
        self.f = self.parameter("f", f, unit="Hz", min=1e-12, description="frequency")
        self.phase = self.parameter("phase", phase, unit="rad", description="phase at start")
        self.offset = self.parameter("offset", offset, unit=unit, description="offset")
        self.start_time = self.parameter("start_time", start_time, unit="s",
                                         description="start of the oscillation")

    def equations(self):
        t = time - self.start_time
        wave = self.amplitude * ca.sin(2 * ca.pi * self.f * t + self.phase)
        # before the start: the offset alone (the sine's value there would be a jump
        # if phase != 0; a kink where phase = 0)
        return [self.y == self.offset + ca.if_else(t >= 0, wave, 0.0)]


class TimeTable(SignalSource):
    """Tabulated signal of time: zero-order hold (``kind='zoh'``) or linear.

    Parameters
    ----------
    times : array, s, strictly increasing
    values : array, same length
    kind : 'zoh' (each value holds until the next row; switches are events)
        or 'linear' (interpolated; held constant outside the table).
    """

    @property
    def unit_check(self):
        """Why :func:`benchtwin.check_units` does not read a linear table's equation: its
        slopes enter it as plain numbers (a value per second), and a slope of -1 folds
        away. None (read) for a zero-order hold."""
        if self.kind == "linear":
            return "a table's slopes are numbers without their unit (value per second)"
        return None

    def __init__(self, name, *, times, values, kind="zoh", unit="1"):
        t = np.asarray(times, dtype=float)
        v = np.asarray(values, dtype=float)
        if t.ndim != 1 or t.shape != v.shape or len(t) == 0:
            raise ModelDefinitionError(f"{name}: times and values must be 1-D of one length",
                                       hint="pass times=[...], values=[...]")
        if np.any(np.diff(t) <= 0):
            k = int(np.argmax(np.diff(t) <= 0))
            raise ModelDefinitionError(
                f"{name}: times must increase strictly; row {k + 1} has {t[k + 1]} after {t[k]}",
                hint="sort the table by time")
        if kind not in ("zoh", "linear"):
            raise ModelDefinitionError(f"{name}: kind must be 'zoh' or 'linear', got {kind!r}")
        super().__init__(name, unit, float(v[0]))
        self.kind = kind
        self.times, self.values = t, v
        if kind == "zoh":
            # one counter of switches done; the next switch time depends on it, so one
            # event serves the whole table
            self.k = self.discrete("k", float(np.sum(t[1:] <= 0)), description="switches done")
            t_next = ca.SX(1e300)  # after the last switch: never
            for i in range(len(t) - 1, 0, -1):
                t_next = ca.if_else(self.k < i - 0.5, float(t[i]), t_next)
            self.event(time - t_next, direction=+1, update={self.k: self.k + 1},
                       label="table switch")

    def equations(self):
        t, v = self.times, self.values
        if self.kind == "zoh":
            y = ca.SX(float(v[-1]))
            for i in range(len(t) - 1, 0, -1):
                y = ca.if_else(self.k < i - 0.5, float(v[i - 1]), y)
            return [self.y == y]
        y = ca.SX(float(v[0]))
        for i in range(len(t) - 1):
            slope = (v[i + 1] - v[i]) / (t[i + 1] - t[i])
            y = y + slope * (ca.fmin(ca.fmax(time, t[i]), t[i + 1]) - t[i])
        return [self.y == y]
