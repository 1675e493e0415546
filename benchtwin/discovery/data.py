"""Measured bench data: one CSV, a time column, input and measured columns.

The separator is read from the header (comma, semicolon or tab), and with a
semicolon or tab a decimal comma is accepted, as European bench software
writes it (:func:`benchtwin.io.csvfiles.csv_dialect`).

Every check names the file, the column and the line of the file (the header
is line 1, so data row ``k`` counted from 0 is line ``k + 2``), and says how
to fix it: a missing column, a value that is not a number, a missing value,
time that does not increase, a column name given twice in the header, and
values whose magnitude cannot be right for the unit the column's suffix
declares (``_K`` holding degrees Celsius, ``_rad_s`` holding rpm...).
"""

import os
from dataclasses import dataclass, field

import numpy as np

from ..errors import DataFileError
from ..io.csvfiles import csv_dialect

#: plausible range per column-name suffix, with what a value outside usually means
PLAUSIBLE = {
    "_K": (150.0, 1500.0, "temperatures in kelvin lie between 150 and 1500 K; "
                          "degrees Celsius? add 273.15"),
    "_rad_s": (-2000.0, 2000.0, "engine speeds in rad/s stay below 2000 (19000 rpm); rpm? "
                                "multiply by pi/30"),
    "_rpm": (-30000.0, 30000.0, "speeds in rpm stay below 30000"),
    "_m3_s": (-1.0, 1.0, "volume flows of a cooling circuit are below 1 m3/s; "
                         "litres per minute? divide by 60000"),
    "_kg_s": (-1000.0, 1000.0, "mass flows stay below 1000 kg/s; g/s? divide by 1000"),
    "_W": (-1e8, 1e8, "heat flows stay below 100 MW; kW given? check the unit"),
    "_Pa": (0.0, 1e8, "absolute pressures lie between 0 and 1e8 Pa; bar? multiply by 1e5"),
    "_V": (-1e5, 1e5, "voltages of a vehicle or bench drive stay below 100 kV; mV? divide "
                      "by 1000"),
    "_A": (-1e5, 1e5, "currents of a vehicle or bench drive stay below 100 kA; mA? divide "
                      "by 1000"),
}


@dataclass
class Measurement:
    """Measured data on one time axis.

    Attributes
    ----------
    path : str
        The file read (for messages).
    t : ndarray, s
        Sample times, strictly increasing.
    inputs : dict column -> ndarray
        Input samples; each value holds from its time to the next (zero-order hold).
    outputs : dict column -> ndarray
        Measured signals, in the unit of their column suffix.
    """

    path: str
    t: np.ndarray
    inputs: dict
    outputs: dict
    time_column: str = "time_s"
    meta: dict = field(default_factory=dict)

    @property
    def columns(self):
        return list(self.outputs)

    def select(self, mask):
        """The samples where ``mask`` is true (a boolean array over ``t``)."""
        mask = np.asarray(mask, dtype=bool)
        return Measurement(self.path, self.t[mask], {k: v[mask] for k, v in self.inputs.items()},
                           {k: v[mask] for k, v in self.outputs.items()}, self.time_column,
                           dict(self.meta))

    def decimate(self, step):
        """Every ``step``-th sample (input steps stay on their original rows' values)."""
        keep = np.zeros(len(self.t), dtype=bool)
        keep[::max(1, int(step))] = True
        # keep the rows where an input changes, so that the held values stay right
        for v in self.inputs.values():
            keep[1:] |= np.diff(v) != 0
        keep[-1] = True
        return self.select(keep)


def read_measurement(path, inputs, outputs, time_column="time_s", check_units=True):
    """Read a CSV of measured data.

    Parameters
    ----------
    path : str or pandas.DataFrame
        CSV file with a header row (or a table already in memory).
    inputs : list of str
        Columns holding the system's inputs (may be empty).
    outputs : list of str
        Columns holding the measured signals (at least one).
    time_column : str
        Column of sample times, s.
    check_units : bool
        Check magnitudes against the unit declared by each column's suffix.

    Returns
    -------
    Measurement

    Raises
    ------
    DataFileError
        Missing file or column, a column name given twice, a value that is not
        a finite number, time not strictly increasing, a magnitude that cannot
        be right for the unit; the message names file, column and line.
    """
    import pandas as pd
    if isinstance(path, pd.DataFrame):
        frame, path = path.astype(str), "<DataFrame>"
    else:
        frame = _read(path)
    frame.columns = [str(c).strip() for c in frame.columns]
    _check_unique(list(frame.columns), path)
    wanted = [time_column] + list(inputs) + list(outputs)
    missing = [c for c in wanted if c not in frame.columns]
    if missing:
        raise DataFileError(
            f"column {missing[0]!r} is missing (header has: {', '.join(frame.columns)})",
            path=path, line=1,
            hint=f"add the column, or map another one with --map {missing[0]}=...")
    if len(frame) < 3:
        raise DataFileError(f"only {len(frame)} data rows; at least 3 are needed", path=path)
    values = {c: _numbers(frame[c], c, path) for c in wanted}
    t = values[time_column]
    bad = np.nonzero(np.diff(t) <= 0)[0]
    if bad.size:
        k = int(bad[0]) + 1
        raise DataFileError(
            f"column {time_column!r}: time does not increase at line {k + 2} "
            f"({t[k]} s after {t[k - 1]} s)", path=path, line=k + 2,
            hint="sort the rows by time and remove duplicated rows")
    if check_units:
        for c in list(inputs) + list(outputs):
            _check_magnitude(values[c], c, path)
    return Measurement(str(path), t, {c: values[c] for c in inputs},
                       {c: values[c] for c in outputs}, time_column)


def header(path):
    """Column names of a CSV file (or DataFrame), read without the data.

    Raises DataFileError for a name given twice (pandas would rename the second
    ``name.1``, and the two would be taken for different signals).
    """
    import pandas as pd
    if isinstance(path, pd.DataFrame):
        names = [str(c).strip() for c in path.columns]
        _check_unique(names, "<DataFrame>")
        return names
    return [str(c).strip() for c in _read(path, nrows=0).columns]


def _read(path, nrows=None):
    import pandas as pd
    try:
        sep, decimal = csv_dialect(path) if isinstance(path, (str, os.PathLike)) \
            else (",", ".")
        # decimal commas are turned into points here: the values are read as text first
        frame = pd.read_csv(path, dtype=str, skipinitialspace=True, nrows=nrows, sep=sep)
        if decimal == ",":
            frame = frame.apply(lambda col: col.str.replace(",", ".", regex=False))
        if isinstance(path, (str, os.PathLike)):
            # the header as written: pandas renames a repeated name 'x' to 'x.1'
            raw = pd.read_csv(path, dtype=str, skipinitialspace=True, header=None, nrows=1,
                              sep=sep)
            _check_unique(["" if pd.isna(c) else str(c).strip() for c in raw.iloc[0]],
                          str(path))
        return frame
    except FileNotFoundError:
        raise DataFileError("no such data file", path=str(path), hint="check the path") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise DataFileError(f"not a readable CSV file: {exc}", path=str(path),
                            hint="give a comma-separated file with one header row") from None


def _check_unique(names, path):
    """A column name given twice in the header (empty names aside) raises, naming it."""
    seen = {}
    for k, name in enumerate(names):
        if name in seen and name:
            raise DataFileError(
                f"columns {seen[name] + 1} and {k + 1} are both named {name!r} "
                f"(header has: {', '.join(names)})", path=path, line=1,
                hint="rename or remove one of them: each column is one signal")
        seen.setdefault(name, k)


def _numbers(series, column, path):
    """A column as floats; the first bad cell raises naming its line."""
    import pandas as pd
    nums = pd.to_numeric(series, errors="coerce").to_numpy(dtype=float)
    bad = np.nonzero(~np.isfinite(nums))[0]
    if bad.size:
        k = int(bad[0])
        cell = series.iloc[k]
        what = "is empty" if cell is None or (isinstance(cell, float) and np.isnan(cell)) \
            or str(cell).strip() in ("", "nan", "NaN") else f"holds {cell!r}, not a finite number"
        raise DataFileError(f"column {column!r}, line {k + 2}: the value {what}",
                            path=path, line=k + 2,
                            hint="fill in or remove that row (no NaN, no text)")
    return nums


def _check_magnitude(v, column, path):
    for suffix, (lo, hi, why) in PLAUSIBLE.items():
        if column.endswith(suffix):
            out = np.nonzero((v < lo) | (v > hi))[0]
            if out.size:
                k = int(out[0])
                raise DataFileError(
                    f"column {column!r}, line {k + 2}: {v[k]:g} cannot be right for unit "
                    f"{suffix[1:].replace('_', '/')} (expected {lo:g} to {hi:g})",
                    path=path, line=k + 2, hint=why)
            return
