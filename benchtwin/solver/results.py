"""Simulation results: named access, a pandas table, plots."""

import numpy as np


class Result:
    """Trajectories of every variable of a simulated system.

    ``res["pump.port_a.m_flow"]`` is an array over ``res.t`` (s); ``res.paths``
    lists the names; ``res.units[path]`` gives each unit.
    """

    def __init__(self, t, values, paths, units, parameters, init_report, events, stats=None,
                 direct=None):
        self.t = np.asarray(t)
        # values: array (len(paths), len(t)), or a callable computing it on first use
        self._values = values if callable(values) else np.asarray(values)
        self._direct = direct or {}
        self.paths = list(paths)
        self._index_map = None  # path -> row, built on first lookup by name
        self.units = units
        self.parameters = parameters
        self.init = init_report
        self.events = events
        self.stats = stats or {}

    def _index(self):
        if self._index_map is None:
            self._index_map = {p: k for k, p in enumerate(self.paths)}
        return self._index_map

    def __getitem__(self, path):
        if not isinstance(path, str):
            raise TypeError(f"a result is indexed by variable path, as res['mass.T'], not by "
                            f"{type(path).__name__} {path!r}; res.paths lists them")
        if path in ("time", "t"):
            return self.t
        if path in self._direct:
            return self._direct[path]
        try:
            k = self._index()[path]
        except KeyError:
            raise KeyError(f"no variable {path!r} in the result"
                           + did_you_mean(path, self.paths)) from None
        if callable(self._values):
            self._values = np.asarray(self._values())
            _warn_of_nan(self._values, self.paths, self.t)
        return self._values[k]

    def __contains__(self, path):
        return path in self._index()

    def final(self, path):
        """Value of ``path`` at the last time point."""
        return float(self[path][-1])

    def to_dataframe(self, paths=None):
        """pandas DataFrame indexed by ``time_s``, one column per variable path."""
        import pandas as pd
        paths = paths or self.paths
        df = pd.DataFrame({p: self[p] for p in paths}, index=pd.Index(self.t, name="time_s"))
        return df

    def plot(self, *paths, ax=None, **kw):
        """Plot the named variables against time; returns the matplotlib axes."""
        if not paths:
            from ..errors import InputError
            raise InputError("plot() needs the variables to plot",
                             hint="name them, as res.plot('mass.T', 'mass.port.T'); res.paths "
                                  "lists them")
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots(figsize=(7, 4))
        for p in paths:
            ax.plot(self.t, self[p], label=f"{p} [{self.units.get(p, '')}]", **kw)
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        return ax


def _warn_of_nan(values, paths, t):
    """Warn (:class:`NaNWarning`) naming the variables whose values hold NaN, once, when
    the values are computed."""
    if not values.size or not np.isnan(values).any():
        return
    import warnings

    from ..errors import NaNWarning
    rows = np.flatnonzero(np.isnan(values).any(axis=1))
    first = [f"{paths[k]} (from t = {t[int(np.argmax(np.isnan(values[k])))]:g} s)"
             for k in rows[:6]]
    warnings.warn("the result holds NaN values: " + ", ".join(first)
                  + (f" and {len(rows) - 6} more" if len(rows) > 6 else "")
                  + "; an expression of them was evaluated outside its domain (a square "
                  "root or logarithm of a negative number?)", NaNWarning, stacklevel=3)


def did_you_mean(path, paths):
    """'; did you mean ...?' for a path not in ``paths``: a component's own variables
    when ``path`` names a component, else the closest spellings (or '')."""
    inside = [p for p in paths if p.startswith(path + ".")]
    if inside:
        more = f" and {len(inside) - 6} more" if len(inside) > 6 else ""
        return f"; {path} is a component: its variables include {', '.join(inside[:6])}{more}"
    import difflib
    close = difflib.get_close_matches(path, paths, n=5, cutoff=0.6)
    return f"; did you mean {', '.join(close)}?" if close else ""
