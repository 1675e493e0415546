"""A study: one system, many cases, run in-process, in a process pool or on Dask.

The symbolic system is built once; workers receive the pickled compiled
system (CasADi Functions) and each case's values, never Python model
objects. Any ``concurrent.futures.Executor`` works, so a Dask cluster is
``client.get_executor()``.
"""

import os
import pickle
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field

import pandas as pd

from ..components.component import Component, component_at
from ..errors import InputError, wrong_kind
from ..solver import CompiledSystem, Simulator, build
from ..solver.results import did_you_mean
from ..solver.simulate import check_positive
from .store import CaseStore
from .worker import install, run_batch, run_case


@dataclass
class StudySpec:
    """What each case simulates and keeps (sent to workers; must pickle)."""

    t_end: float
    dt: float = None
    t: object = None
    inputs: object = None     # dict of inputs, or a module-level function case -> dict
    metrics: dict = field(default_factory=dict)  # name -> path (final value) or function(res)
    signals: list = field(default_factory=list)  # paths kept as trajectories
    rtol: float = 1e-6
    atol: float = 1e-8


class ScaledInputs:
    """Inputs whose values are scaled per case: a tolerance on a tabulated input.

    ``ScaledInputs({"heat": Table(...)}, {"heat": "heat_scale"})`` multiplies the
    heat table by each case's ``heat_scale`` column. Picklable, so it travels to
    process pools and Dask workers.
    """

    def __init__(self, base, scales):
        self.base = dict(base)
        self.scales = dict(scales)

    def __call__(self, values):
        from ..solver.inputs import Table
        out = dict(self.base)
        for name, column in self.scales.items():
            k = values.get(column, 1.0)
            spec = out[name]
            if isinstance(spec, Table):
                out[name] = Table(spec.t, spec.v * k, spec.kind)
            elif callable(spec):
                out[name] = _Scaled(spec, k)
            else:
                out[name] = float(spec) * k
        return out


class _Scaled:
    def __init__(self, f, k):
        self.f, self.k = f, k

    def __call__(self, t):
        return self.k * self.f(t)


class Study:
    """A set of cases of one system.

    Parameters
    ----------
    system : Component or CompiledSystem
    cases : DataFrame from :mod:`benchtwin.studies.cases`
    t_end, dt : float, s
    inputs : dict or function(case values) -> dict
    metrics : dict name -> variable path (its final value) or function(Result) -> float
    signals : list of variable paths to keep as trajectories
    directory : path, optional; where results are written case by case (enables resume)
    evaluate : bool, for a Component: build with only the parameters the cases vary
        tunable, every other one evaluated into the equations (``tunable`` of
        :func:`benchtwin.build`): the same results, faster cases. A CompiledSystem is
        run as it was built.
    """

    def __init__(self, system, cases, t_end, dt=None, t=None, inputs=None, metrics=None,
                 signals=None, directory=None, rtol=1e-6, atol=1e-8, evaluate=True):
        if not isinstance(cases, pd.DataFrame) or len(cases) == 0:
            raise InputError("a study needs a non-empty DataFrame of cases "
                             "(see benchtwin.studies.grid, latin_hypercube, random_draws, table)")
        if isinstance(system, CompiledSystem):
            self.compiled = system
        elif not isinstance(system, Component):
            raise wrong_kind("a study", "a Component or a CompiledSystem", system)
        else:
            # no case changes a parameter its columns do not name (the others are inputs,
            # or columns an inputs function reads)
            varied = [c for c in cases.columns if _is_parameter(system, c)] if evaluate else None
            self.compiled = build(system, merge_common=True, tunable=varied)
        self.cases = cases
        self.spec = StudySpec(t_end, dt, t, inputs, dict(metrics or {}), list(signals or []),
                              rtol, atol)
        _check_spec(self.compiled, cases, self.spec)
        self.store = CaseStore(directory) if directory else None
        self._payload = pickle.dumps(self.compiled)
        self._records = {}

    def run(self, executor="process", workers=None, progress=True, retry_failed=False):
        """Run every case not yet done; returns the results table.

        Parameters
        ----------
        executor : 'inline', 'process', or a concurrent.futures.Executor (e.g.
            ``dask.distributed.Client(...).get_executor()``)
        workers : int, for 'process' (default: all cores)
        progress : bool, show a tqdm progress bar
        retry_failed : bool, rerun cases recorded as failed
        """
        todo = self._todo(retry_failed)
        bar = _progress(len(todo), progress)
        try:
            if executor == "inline":
                for case in todo:
                    self._finish(run_case(self._payload, self.spec, case, self._values(case)))
                    bar.update(1)
            elif executor == "process":
                n = workers or os.cpu_count()
                # the system travels once per worker (initializer), cases in batches
                with ProcessPoolExecutor(max_workers=n, initializer=install,
                                         initargs=(self._payload,)) as pool:
                    self._drain(pool, todo, bar, None, n)
            elif isinstance(executor, Executor):
                self._drain(executor, todo, bar, self._payload,
                            getattr(executor, "_max_workers", None) or os.cpu_count())
            else:
                raise InputError(f"executor must be 'inline', 'process' or an Executor, got {executor!r}")
        finally:
            bar.close()
        return self.results()

    def _drain(self, pool, todo, bar, payload, workers):
        size = max(1, min(16, len(todo) // (4 * max(1, workers))))  # a few batches per worker
        batches = [todo[i:i + size] for i in range(0, len(todo), size)]
        futures = [pool.submit(run_batch, payload, self.spec, [(c, self._values(c)) for c in b])
                   for b in batches]
        for fut in as_completed(futures):
            for record in fut.result():
                self._finish(record)
                bar.update(1)

    def _todo(self, retry_failed):
        done = set()
        if self.store is not None:
            table = self.store.table()
            if len(table):
                ok = table["status"] == "ok"
                done = set(table.index[ok] if retry_failed else table.index)
        return [int(c) for c in self.cases.index if int(c) not in done]

    def _values(self, case):
        return {k: float(v) for k, v in self.cases.loc[case].items()}

    def _finish(self, record):
        if self.store is not None:
            self.store.write(dict(record), self._values(record["case"]))
        record.pop("signals", None)
        self._records[record["case"]] = record

    def results(self):
        """Results table: one row per case, its values, metrics, status, error and wall time."""
        if self.store is not None:
            return self.store.table()
        rows = [{**self._values(c), **r} for c, r in sorted(self._records.items())]
        return pd.DataFrame(rows).set_index("case") if rows else pd.DataFrame()


def _check_spec(compiled, cases, spec):
    """Refuse, before any case runs, what would fail every case alike: a case column that
    is neither a parameter nor an input (unless an inputs function reads it), an input
    the system lacks, a metric or signal path the results lack, a horizon or tolerance
    the simulation refuses."""
    p_paths, u_paths = compiled.info.p_paths, compiled.info.u_paths
    for column in cases.columns:
        text = pd.to_numeric(cases[column], errors="coerce").isna() & cases[column].notna()
        if text.any():
            case = text.index[text][0]
            raise InputError(f"case {case}: {column} is {cases[column][case]!r}, not a number",
                             hint="give every case's values as numbers")
    if not callable(spec.inputs):
        for column in cases.columns:
            if column not in p_paths and column not in u_paths:
                raise InputError(
                    f"case column {column!r} is neither a parameter nor an input of the "
                    f"system" + did_you_mean(str(column), p_paths + u_paths),
                    hint="name a parameter by its path (radiator.UA), or give inputs= a "
                         "function of the case's values that reads this column")
    if isinstance(spec.inputs, dict):
        for name in spec.inputs:
            if name not in u_paths:
                raise InputError(f"inputs: no input named {name!r}; the system's inputs are "
                                 f"{', '.join(u_paths) or 'none'}"
                                 + did_you_mean(str(name), u_paths),
                                 hint="give the inputs by their paths")
    paths = compiled.result_paths
    for what, path in [(f"metric {name!r}", m) for name, m in spec.metrics.items()
                       if not callable(m)] + [("signal", p) for p in spec.signals]:
        if path not in paths and path not in ("time", "t"):
            raise InputError(f"{what}: no variable {path!r} in the system's results"
                             + did_you_mean(str(path), paths),
                             hint="give a variable's path, or a function of the Result")
    Simulator.output_times(0.0, spec.t_end, spec.dt, spec.t)
    check_positive(rtol=spec.rtol, atol=spec.atol, dt=spec.dt)


def _is_parameter(system, path):
    """Does ``path`` (``"rad0.UA"``) name a parameter of ``system``'s component tree?"""
    owner, _, name = str(path).rpartition(".")
    comp = component_at(system, owner)
    return comp is not None and name in comp.parameters


def _progress(n, show):
    from tqdm.auto import tqdm
    return tqdm(total=n, disable=not show, desc="cases", unit="case")
