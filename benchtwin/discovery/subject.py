"""The system under study: how to build it and how the CSV columns map onto it.

A :class:`Subject` wraps an example module (``build(**options)``): which
CSV columns are its inputs (``column = gain * input``), which are measured
outputs (``column = gain * variable``), which of its parameters are uncertain
(calibrated in the nominal model) and which catalogue effects to consider.

Where the columns come from, in order:

1. ``--map column=variable`` (``variable*gain`` for a unit factor), for
   inputs and outputs alike;
2. the example's ``INPUTS`` dict (input path -> column) and its
   ``table(res)``: the published columns are matched to the result's
   variables by a short simulation (a column that is ``gain * variable`` at
   every sample, gain 1 preferred);
3. a column named like an input or variable, with or without its unit suffix.

Columns that match nothing are accepted and left out (``Subject.unused``;
:func:`~benchtwin.discovery.discover` warns about them).

Bundled examples also carry a discovery profile (:mod:`.systems`): the
uncertain parameters and the effects that make sense for them. A user file
may define ``DISCOVERY = {"uncertain": [...], "effects": [...]}``.
"""

from dataclasses import dataclass, field

import numpy as np

from ..errors import DataFileError, InputError
from .model import Channel

UNIT_SUFFIXES = ("_K", "_W", "_rpm", "_kg_s", "_m3_s", "_rad_s", "_Pa", "_s", "_m", "_N_m", "_V",
                 "_A")


class _Columns:
    """The data columns of ``inputs`` and ``outputs`` (lists of Channel)."""

    @property
    def input_columns(self):
        return [ch.column for ch in self.inputs]

    @property
    def output_columns(self):
        return [ch.column for ch in self.outputs]


@dataclass
class Subject(_Columns):
    """A system, its measured columns and its discovery profile.

    Attributes
    ----------
    name : str
    module : module
        The example module (``build(**options)``).
    inputs : list of Channel (column, input path, gain)
    outputs : list of Channel (column, variable path, gain)
    uncertain : list of Free
        Calibrated in every model, the nominal one included.
    effects : list of str or None
        Catalogue effects to try (None: every effect that attaches).
    options : dict
        Build options of the nominal model.
    unused : list of str
        Columns of the data matched to nothing (ignored).
    """

    name: str
    module: object
    inputs: list
    outputs: list
    uncertain: list = field(default_factory=list)
    effects: list = None
    options: dict = field(default_factory=dict)
    time_column: str = "time_s"
    unused: list = field(default_factory=list)
    _nominal: object = None

    def build(self, options=None):
        """A fresh component tree with the nominal options updated by ``options``."""
        return self.module.build(**dict(self.options, **(options or {})))

    @property
    def nominal(self):
        """The nominal component tree (built once; for finding attachment points)."""
        if self._nominal is None:
            self._nominal = self.build()
        return self._nominal

    def input_matrix(self, measurement, csys):
        """Inputs per sample in model units, rows in the order of ``csys.info.u_paths``."""
        info = csys.info
        U = np.tile(np.asarray(info.u_start, float)[:, None], (1, len(measurement.t)))
        for ch in self.inputs:
            if ch.path not in info.u_paths:
                raise InputError(f"column {ch.column!r} is mapped to {ch.path!r}, which is not "
                                 f"an input of {self.name}; inputs: {', '.join(info.u_paths)}",
                                 hint="map input columns to the system's input names")
            U[info.u_paths.index(ch.path)] = measurement.inputs[ch.column] / ch.gain
        return U


def parse_mapping(mapping):
    """``{column: "path"}`` or ``{column: "path*gain"}`` -> ``{column: (path, gain)}``."""
    out = {}
    for col, spec in (mapping or {}).items():
        path, _, gain = str(spec).partition("*")
        try:
            g = float(gain) if gain else 1.0
        except ValueError:
            raise InputError(f"--map {col}={spec}: {gain!r} is not a number",
                             hint="write --map column=variable or column=variable*gain") from None
        out[col] = (path.strip(), g)
    return out


def make_subject(module, name, columns, mapping=None, profile=None, sample=None, path=None,
                 known=None):
    """Map the CSV ``columns`` onto ``module``'s system.

    Parameters
    ----------
    module : module with ``build(**options)``
    name : str
    columns : list of str
        Header of the data file.
    sample : dict column -> ndarray, optional
        The first rows of the data, checked (:func:`~.data.read_measurement`):
        their inputs drive the probe simulation that matches ``table(res)``
        columns to variables.
    mapping : dict column -> "path" or "path*gain", optional
    profile : dict, optional
        ``uncertain`` (list of Free), ``effects`` (ids), ``options``.
    path : str, optional
        The data file, for messages.
    known : KnownColumns, optional
        What :func:`known_columns` returned for the same arguments: its build is
        reused (the system is built and compiled once).

    Returns
    -------
    Subject

    Raises
    ------
    DataFileError
        No time column.
    InputError
        A ``--map`` column the data lacks, an input no column holds, no column
        matched to a variable; the message names the file and its header.
    """
    profile = dict(profile or getattr(module, "DISCOVERY", {}) or {})
    known = known or known_columns(module, name, columns, mapping, profile, path)
    time_column, csys = known.time_column, known.csys
    inputs, outputs = list(known.inputs), list(known.outputs)
    used = {ch.column for ch in inputs + outputs}
    rest = [c for c in columns if c not in used and c != time_column]
    if rest and callable(getattr(module, "table", None)):
        outputs += _outputs_from_table(module, csys, inputs, rest, sample, time_column)
    if not outputs:
        what = (f"none of the columns {', '.join(rest)} could be matched to a variable of {name}"
                if rest else f"the data has no measured column for {name}, only time and inputs")
        raise InputError(f"{_where(path)}{what}; the header has: {', '.join(columns)}",
                         hint="map measured columns with --map COLUMN=component.variable")
    used |= {ch.column for ch in outputs}
    unused = [c for c in columns if c not in used and c != time_column]
    return Subject(name, module, inputs, outputs, list(profile.get("uncertain", [])),
                   profile.get("effects"), dict(profile.get("options", {})), time_column,
                   unused)


@dataclass
class KnownColumns(_Columns):
    """The columns mapped without a simulation (``inputs``, ``outputs``: lists of Channel),
    and the compiled system they map onto."""

    time_column: str
    csys: object
    inputs: list
    outputs: list


def known_columns(module, name, columns, mapping=None, profile=None, path=None):
    """The columns :func:`make_subject` maps without a simulation: time, inputs, outputs.

    Outputs matched by name or by ``mapping``; those matched through ``table(res)``
    need the probe simulation. :func:`~benchtwin.discovery.discover` checks these
    columns in the whole file before make_subject simulates on their first rows.
    Raises what make_subject raises for a missing time or input column.

    Returns
    -------
    KnownColumns
        ``time_column``, ``input_columns`` and ``output_columns``; pass it to
        :func:`make_subject` as ``known`` to reuse its build.
    """
    profile = dict(profile or getattr(module, "DISCOVERY", {}) or {})
    return KnownColumns(*_map_columns(module, name, columns, mapping, profile, path))


def _map_columns(module, name, columns, mapping, profile, path):
    """Time column, compiled system, input channels and outputs mapped or named alike."""
    from .. import build as compile_system
    time_column = profile.get("time_column", "time_s")
    if time_column not in columns:
        raise DataFileError(f"the data has no time column {time_column!r}; "
                            f"the header has: {', '.join(columns)}", path=path, line=1,
                            hint="name the time column time_s (seconds), in a comma-separated "
                                 "file")
    system = module.build(**profile.get("options", {}))
    csys = compile_system(system)
    u_paths = list(csys.info.u_paths)
    given = parse_mapping(mapping)
    inputs, outputs = [], []
    for col, (var, gain) in given.items():
        if col not in columns:
            raise InputError(f"{_where(path)}--map names column {col!r}, which the data file "
                             f"lacks; the header has: {', '.join(columns)}")
        (inputs if var in u_paths else outputs).append(Channel(col, var, gain))
    mapped = set(given)
    # inputs declared by the example (input path -> column)
    for var, col in (getattr(module, "INPUTS", None) or {}).items():
        if col in columns and col not in mapped and var in u_paths:
            inputs.append(Channel(col, var, 1.0))
            mapped.add(col)
    for col in columns:
        if col in mapped or col == time_column:
            continue
        base = strip_unit(col)
        if base in u_paths or col in u_paths:
            inputs.append(Channel(col, base if base in u_paths else col, 1.0))
            mapped.add(col)
    missing = [u for u in u_paths if u not in {ch.path for ch in inputs}]
    if missing and len(columns) > 1:
        raise InputError(f"{_where(path)}no data column holds input {missing[0]!r} of {name}; "
                         f"the header has: {', '.join(columns)}",
                         hint=f"add a column for it, or map one with --map COLUMN={missing[0]}")
    rest = [c for c in columns if c not in mapped and c != time_column]
    outputs += _outputs_by_name(csys, rest)
    return time_column, csys, inputs, outputs


def _where(path):
    return f"{path}: " if path else ""


def strip_unit(column):
    for suffix in UNIT_SUFFIXES:
        if column.endswith(suffix):
            return column[:-len(suffix)]
    return column


def _outputs_by_name(csys, columns):
    paths = set(csys.output_paths)
    out = []
    for col in columns:
        for cand in (col, strip_unit(col)):
            if cand in paths:
                out.append(Channel(col, cand, 1.0))
                break
    return out


def _outputs_from_table(module, csys, inputs, columns, sample, time_column, n=120):
    """Match ``table(res)`` columns to result variables on a short simulation."""
    from ..solver import Simulator
    from ..solver.inputs import Table
    info = csys.info
    probe = sample is not None and time_column in sample and len(sample[time_column]) > 3
    try:
        if probe:
            t = np.asarray(sample[time_column][:n], dtype=float)
            ins = {ch.path: Table(t, np.asarray(sample[ch.column][:n], float) / ch.gain, "zoh")
                   for ch in inputs}
            res = Simulator(csys).simulate(t[-1], t0=t[0], t=t, inputs=ins)
        else:  # no data rows: the example's own study is the probe
            res = module.run()
        table = module.table(res)
    except (InputError, DataFileError):
        raise  # bad data: its own message, not "no column could be matched"
    except Exception:  # noqa: BLE001 -- a model that cannot run the probe leaves columns unmatched
        return []
    out = []
    for col in columns:
        if col not in table:
            continue
        v = np.asarray(table[col], dtype=float)
        best = None
        for path in res.paths:
            y = np.asarray(res[path], dtype=float)
            yy = float(y @ y)
            if yy == 0 or not np.all(np.isfinite(y)):
                continue
            gain = float(v @ y) / yy
            if gain == 0 or not np.allclose(gain * y, v, rtol=1e-9,
                                            atol=1e-12 * max(np.abs(v).max(), 1.0)):
                continue
            rank = (abs(gain - 1.0) > 1e-12, path not in info.x_paths, path.count("."), len(path))
            if best is None or rank < best[0]:
                best = (rank, path, gain)
        if best is not None:
            out.append(Channel(col, best[1], 1.0 if abs(best[2] - 1.0) < 1e-12 else best[2]))
    return out
