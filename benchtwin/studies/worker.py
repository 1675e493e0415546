"""What runs on a worker: one case of a study, from a pickled compiled system.

The payload is the pickled :class:`CompiledSystem` (CasADi Functions and a
plain description), sent as bytes and unpickled once per worker process.
"""

import hashlib
import pickle
import time
import traceback

import numpy as np

from ..errors import BenchtwinError
from ..solver.simulate import Simulator

_systems = {}  # payload digest -> Simulator, one per worker process


_last = [None, None]  # (payload object, its digest): skip rehashing the same bytes


def _simulator(payload):
    if _last[0] is payload:
        key = _last[1]
    else:
        key = hashlib.sha1(payload).hexdigest()
        _last[0], _last[1] = payload, key
    sim = _systems.get(key)
    if sim is None:
        sim = Simulator(pickle.loads(payload))
        _systems.clear()  # one system at a time per worker
        _payloads.clear()
        _systems[key] = sim
        _payloads[key] = payload
    return sim


def install(payload):
    """Process-pool initializer: unpickle the system once in each worker."""
    _simulator(payload)


def run_batch(payload, spec, batch):
    """Run several cases in one task (``batch``: list of (case id, values)).

    ``payload`` may be None in a worker prepared by :func:`install`.
    """
    if payload is None:
        payload = _installed_payload()
    return [run_case(payload, spec, c, v) for c, v in batch]


def _installed_payload():
    if not _systems:
        raise RuntimeError("worker has no system: use install() as the pool initializer")
    return next(iter(_payloads.values()))


_payloads = {}


def run_case(payload, spec, case_id, values):
    """Simulate one case; never raises: failures come back as a record with the error.

    Parameters
    ----------
    payload : bytes, pickled CompiledSystem
    spec : StudySpec
    case_id : int
    values : dict, this case's parameter and input values

    Returns
    -------
    dict with 'case', 'status', 'error', 'wall_s', the metrics and, if asked, 'signals'
    """
    wall = time.perf_counter()
    record = {"case": case_id, "status": "ok", "error": ""}
    try:
        sim = _simulator(payload)
        params = {k: v for k, v in values.items() if k in sim.s.p_paths}
        inputs = spec.inputs(values) if callable(spec.inputs) else dict(spec.inputs or {})
        for k, v in values.items():
            if k in sim.s.u_paths:
                inputs[k] = v
        unknown = [k for k in values if k not in params and k not in sim.s.u_paths]
        if unknown and not callable(spec.inputs):  # a callable may consume extra columns
            raise BenchtwinError(f"case column {unknown[0]!r} is neither a parameter nor an input")
        res = sim.simulate(spec.t_end, dt=spec.dt, t=spec.t, inputs=inputs, params=params,
                           rtol=spec.rtol, atol=spec.atol)
        for name, metric in spec.metrics.items():
            record[name] = float(metric(res)) if callable(metric) else float(res[metric][-1])
        if spec.signals:
            record["signals"] = {"time_s": res.t, **{p: np.asarray(res[p]) for p in spec.signals}}
    except BenchtwinError as exc:
        record.update(status="error", error=str(exc).splitlines()[0])
    except Exception as exc:  # a failed case must not stop the study
        last = traceback.format_exception_only(type(exc), exc)[-1].strip()
        record.update(status="error", error=last)
    record["wall_s"] = time.perf_counter() - wall
    return record
