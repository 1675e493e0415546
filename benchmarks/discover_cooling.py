"""Wall time of one ``discover`` run on the 1800 s cooling record (target: < 60 s on 2 cores).

Run: python benchmarks/discover_cooling.py [--case fouling|thermostat|two|noise] [--workers N]

The data are the cooling benchmark (1800 samples) through the loop with a
hidden effect, with sensor noise; the timed call is the whole workflow from
the CSV on disk to the report: reading, nominal calibration, every candidate
of every round, the report. Prints the time, the verdict and the per-round
candidate times, and the machine's load average (other work on the machine
slows every figure).
"""

import argparse
import os
import tempfile
import time

from benchtwin.discovery import discover_cli
from benchtwin.discovery.synthetic import cooling_data

CASES = {"fouling": {"radiator.UA": 1200.0}, "thermostat": {"thermostat": True},
         "two": {"thermostat": True, "radiator.UA": 1200.0}, "noise": {}}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default="two", choices=sorted(CASES))
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args()
    frame = cooling_data(seed=5, **CASES[args.case])
    with tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "bench.csv")
        frame.to_csv(data, index=False)
        if args.workers is not None:
            from benchtwin.discovery import workflow
            workflow.default_workers = lambda: args.workers  # noqa: E731
        load = os.getloadavg()
        wall = time.perf_counter()
        rep = discover_cli("cooling_loop", data, os.path.join(tmp, "r.json"), None)
        seconds = time.perf_counter() - wall
    print(f"case {args.case}: {seconds:.1f} s for {len(frame)} samples; verdict "
          f"{rep['verdict']}, added {rep['added']}; {len(rep['candidates'])} candidates; "
          f"load average before {load[0]:.1f}")
    print("target < 60 s on 2 cores:", "met" if seconds < 60 else "NOT met")


if __name__ == "__main__":
    main()
