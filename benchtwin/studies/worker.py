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


def _simulator(payload):
    key = hashlib.sha1(payload).hexdigest()
    sim = _systems.get(key)
    if sim is None:
        sim = Simulator(pickle.loads(payload))
        _systems.clear()  # one system at a time per worker
        _systems[key] = sim
    return sim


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
