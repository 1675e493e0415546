"""Run time of every bundled example's ``run()`` (its own grid, tolerances and inputs), the
build excluded: what a user of the examples waits for once a model is built. One command::

    python benchmarks/examples_timing.py [--repeats K] [--only NAME,NAME]

Each example runs once to build and warm up, then ``K`` more times (default 3); the
median is printed with the number of output points and of events, and the final values
are checked to repeat exactly (a run that changes between repeats is reported).
"""

import argparse
import importlib
import os
import statistics
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

#: examples whose ``run()`` takes no arguments and returns a Result (or a tuple, Result first)
EXAMPLES = ("engine_cooling", "engine_step_loading", "engine_frequency_control",
            "engine_exhaust", "engine_cycle", "engine_coastdown", "pump_dropout",
            "indirect_cooling", "parallel_cooling", "cooling_loop", "simple_cooling",
            "thermal_rc", "electric_pump", "fan_cooling", "engine_genset")


def time_example(name, repeats):
    """``(median s, output points, events)`` of ``examples.<name>.run()``."""
    module = importlib.import_module(f"examples.{name}")
    first = _result(module.run())
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        res = _result(module.run())
        times.append(time.perf_counter() - t)
    for path in res.paths:
        if not np.array_equal(np.asarray(res[path]), np.asarray(first[path]), equal_nan=True):
            raise RuntimeError(f"{name}: {path} differs between two runs")
    return statistics.median(times), len(res.t), len(res.events)


def _result(out):
    return out[0] if isinstance(out, tuple) else out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--only", help="comma-separated example names")
    args = ap.parse_args(argv)
    sys.path.insert(0, ROOT)
    names = args.only.split(",") if args.only else EXAMPLES
    print(f"{'example':>26} {'run [s]':>9} {'points':>8} {'events':>7}")
    rows = []
    for name in names:
        median, points, events = time_example(name, args.repeats)
        rows.append((name, median, points, events))
        print(f"{name:>26} {median:>9.3f} {points:>8d} {events:>7d}", flush=True)
    return rows


if __name__ == "__main__":
    main()
