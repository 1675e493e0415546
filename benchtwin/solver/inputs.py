"""Input signals for a simulation: constants, tables and Python callables.

A table holds zero-order (``kind='zoh'``: each value holds until the next
time) or linear values; its times where a value changes are breakpoints, at
which the integration stops and restarts. A callable ``f(t)`` is sampled on
the output grid (and at any ``breakpoints`` it lists) and interpolated
linearly between samples.
"""

import warnings

import numpy as np

from ..errors import InputError, OpenInputWarning


class Table:
    """A tabulated input.

    Parameters
    ----------
    times : array of float, s, strictly increasing
    values : array of float, in the input's unit
    kind : 'zoh' or 'linear'
    """

    def __init__(self, times, values, kind="zoh"):
        t = np.asarray(times, dtype=float)
        v = np.asarray(values, dtype=float)
        if t.ndim != 1 or t.shape != v.shape or len(t) == 0:
            raise InputError("Table needs 1-D times and values of the same length",
                             hint="pass Table(times, values)")
        check_times(t, "Table times", lambda k: f"the time at row {k}")
        if kind not in ("zoh", "linear"):
            raise InputError(f"Table kind must be 'zoh' or 'linear', got {kind!r}")
        if not np.all(np.isfinite(v)):
            k = int(np.argmax(~np.isfinite(v)))
            raise InputError(f"Table value at row {k} (t = {t[k]}) is not finite")
        self.t, self.v, self.kind = t, v, kind

    def __call__(self, t):
        """Value at ``t`` (a float, or an array of times)."""
        if self.kind == "linear":
            v = np.interp(t, self.t, self.v)
        else:
            k = np.searchsorted(self.t, t, side="right") - 1
            v = self.v[np.maximum(k, 0)]
        return float(v) if np.ndim(v) == 0 else v

    def left(self, t):
        """Value just before ``t`` (the end of a span)."""
        if self.kind == "linear":
            return self(t)
        k = np.searchsorted(self.t, t, side="left") - 1
        return float(self.v[max(k, 0)])

    def breakpoints(self):
        if self.kind == "zoh":
            change = np.nonzero(np.diff(self.v) != 0)[0] + 1
            return self.t[change]
        return self.t


def check_times(t, what, entry):
    """Raise :class:`InputError` unless the 1-D times ``t`` (s) are finite and increase
    strictly; ``what`` names them, ``entry(k)`` names their entry ``k``."""
    if not np.all(np.isfinite(t)):
        k = int(np.argmax(~np.isfinite(t)))
        raise InputError(f"{what}: {entry(k)} is {t[k]}, not a finite number of seconds",
                         hint="give every time in s")
    if np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0))
        raise InputError(f"{what} must increase strictly; {entry(k + 1)} is {t[k + 1]}, "
                         f"after {t[k]}", hint="sort them by time")


class Signal:
    """Uniform view of one input given as a :class:`Table` or a callable: value at a
    time, value before it, breakpoints (a number is a :class:`ConstantSignal`)."""

    def __init__(self, path, spec, grid):
        self.path = path
        self.linear = False
        if isinstance(spec, Table):
            self.table = spec
            self.linear = spec.kind == "linear"
        elif callable(spec):
            extra = np.asarray(getattr(spec, "breakpoints", []), dtype=float)
            ts = np.union1d(grid, extra)
            try:
                vals = np.array([float(spec(t)) for t in ts])
            except Exception as exc:  # user callable failed: say which input
                raise InputError(f"input '{path}': the callable failed at t: {exc}") from exc
            if not np.all(np.isfinite(vals)):
                k = int(np.argmax(~np.isfinite(vals)))
                raise InputError(f"input '{path}': the callable gives {vals[k]} at t = {ts[k]:g} s",
                                 hint="return a finite value at every time")
            self.table = Table(ts, vals, "linear")
            self.linear = True

    def at(self, t):
        return self.table(t)

    def before(self, t):
        return self.table.left(t)

    def breakpoints(self):
        return self.table.breakpoints()


class ConstantSignal:
    """An input held at one value: what most inputs of a study are. Its own class
    because a one-row table costs 15 us to build and check, per input and run (a
    47-component ladder simulates in 2 ms)."""

    linear = False

    def __init__(self, path, value):
        self.path = path
        if not np.isfinite(value):
            raise InputError(f"input '{path}' is {value}, not a finite number")
        self.value = value

    def at(self, t):
        return self.value if np.ndim(t) == 0 else np.full(np.shape(t), self.value)

    def before(self, t):
        return self.value

    def breakpoints(self):
        return ()


def _signal(path, spec, grid):
    if isinstance(spec, Table) or callable(spec):
        return Signal(path, spec, grid)
    try:
        value = float(spec)  # a number, a numpy scalar, a 0-d array
    except (TypeError, ValueError):
        raise InputError(f"input '{path}' must be a number, a Table or a callable, "
                         f"got {type(spec).__name__}") from None
    return ConstantSignal(path, value)


def warn_open_inputs(paths, given, defaults, units=None, when="", stacklevel=4):
    """Warn (:class:`OpenInputWarning`) of the inputs of inner parts (dotted ``paths``: the
    system's own inputs have none) that ``given`` has no value for: nothing drives them,
    so they hold their start values (``defaults``) ``when``."""
    open_inputs = [(p, d) for p, d in zip(paths, defaults) if "." in p and p not in given]
    if not open_inputs:
        return
    units = units or {}
    named = ", ".join(f"{p} = {float(d):g}" + _unit_suffix(units.get(p, ""))
                      for p, d in open_inputs[:5])
    more = f" and {len(open_inputs) - 5} more" if len(open_inputs) > 5 else ""
    warnings.warn(OpenInputWarning(
        f"inputs connected to nothing and given no value hold their start value"
        f"{' ' + when if when else ''}: {named}{more}. Connect them, or give them by path "
        f"in inputs={{{open_inputs[0][0]!r}: ...}}"), stacklevel=stacklevel)


def _unit_suffix(unit):
    return "" if unit in ("", "1") else f" {unit}"


def make_signals(paths, specs, defaults, grid, units=None):
    """Signals for every input path; unknown names raise. An input not given takes its
    start value; one of an inner component (a dotted path: the system's own inputs have
    none), which nothing drives, also warns (:class:`OpenInputWarning`)."""
    specs = dict(specs or {})
    unknown = sorted(set(specs) - set(paths))
    if unknown:
        raise InputError(f"no input named {unknown[0]!r}; the system's inputs are "
                         f"{', '.join(paths) or 'none'}", hint="use one of those names")
    warn_open_inputs(paths, specs, defaults, units, "for the whole run", stacklevel=5)
    out = []
    for path, default in zip(paths, defaults):
        out.append(_signal(path, specs.get(path, default), grid))
    return out
