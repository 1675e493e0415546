"""Time to a first simulation from a fresh Python process: what a user waits for when a
script starts (ModelingToolkit takes about 20 s to its first simulation of a toy model,
OpenModelica 3-5 s of C compilation before it). One command::

    python benchmarks/first_run.py [--repeats K] [--json FILE]

Each case runs in ``K`` fresh interpreters (default 5); a child reports its own imports,
its build (Python objects to a ready integrator) and its first simulation, and the
medians are printed beside the interpreter's own start (``python -c pass``). Cases:

* ``cooling_loop``: the README's example, ``examples/cooling_loop.run()`` (the benchmark's
  input schedule over 1,800 s, rtol 1e-9; its imports count pandas, which ``run()`` reads
  the schedule with), benchtwin only;
* the 47-component two-way cooling ladder (``ladder.cooling_ladder(10)``, 600 s, rtol 1e-6,
  as ``run.py``), by benchtwin, by hand in CasADi (``handwritten_two_way``) and with scipy
  (``scipy_rhs.LadderTwoWayRHS``, BDF, a numpy right-hand side).

A hand-written or scipy child counts the imports its user would write (casadi and numpy;
numpy and scipy.integrate), not the benchmark modules, which share the ladder's parameters
and a few integrator settings with benchtwin and so import it.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

_PRELUDE = """
import json, sys, time
t0 = time.perf_counter()
"""

#: child scripts: each prints {"imports", "build", "simulate"} (s) as JSON on its last line
CHILDREN = {
    ("cooling_loop", "benchtwin"): """
import benchtwin, pandas  # the example's run() reads its input schedule as a table
sys.path.insert(0, ROOT)
from examples import cooling_loop  # and the library's parts it is built of
t1 = time.perf_counter()
csys = benchtwin.build(cooling_loop.build())
t2 = time.perf_counter()
res = cooling_loop.run(system=csys)
t3 = time.perf_counter()
print(json.dumps({"imports": t1 - t0, "build": t2 - t1, "simulate": t3 - t2}))
""",
    ("ladder 47", "benchtwin"): """
import numpy as np
import benchtwin
from benchtwin.solver import CompiledSystem, Simulator, flatten, structure
sys.path.insert(0, HERE)
import ladder  # the library's parts the ladder is built of: imports, as the user's would be
t1 = time.perf_counter()
system = ladder.cooling_ladder(10)
csys = CompiledSystem(structure(flatten(system, definitions=True)))
grid = np.linspace(0.0, 600.0, 61)
csys.integrator(grid / 600.0, 1e-6, 1e-6)
t2 = time.perf_counter()
res = Simulator(csys).simulate(600.0, t=grid, inputs=ladder.LADDER_INPUTS, rtol=1e-6, atol=1e-6)
t3 = time.perf_counter()
print(json.dumps({"imports": t1 - t0, "build": t2 - t1, "simulate": t3 - t2,
                  "final_T_jacket": float(res.final("jacket.T"))}))
""",
    ("ladder 47", "hand-written CasADi"): """
import casadi, numpy as np
t1 = time.perf_counter()
sys.path.insert(0, HERE)
import handwritten_two_way, ladder  # the benchmark's parameters (imports benchtwin)
t1b = time.perf_counter()
floor = handwritten_two_way.LadderTwoWayDAE(10)
grid = np.linspace(0.0, 600.0, 61)
floor.integrator(grid, 1e-6, 1e-6)
t2 = time.perf_counter()
x = floor.simulate(grid, ladder.LADDER_INPUTS, 1e-6, 1e-6)
t3 = time.perf_counter()
print(json.dumps({"imports": t1 - t0, "build": t2 - t1b, "simulate": t3 - t2,
                  "final_T_jacket": float(floor.final(x)["jacket.T"])}))
""",
    ("ladder 47", "scipy"): """
import numpy as np, scipy.integrate
t1 = time.perf_counter()
sys.path.insert(0, HERE)
import ladder, scipy_rhs  # the benchmark's parameters (imports benchtwin)
t1b = time.perf_counter()
model = scipy_rhs.LadderTwoWayRHS(10, ladder.LADDER_INPUTS)
grid = np.linspace(0.0, 600.0, 61)
t2 = time.perf_counter()
y = model.simulate(grid, 1e-6, 1e-6)
t3 = time.perf_counter()
print(json.dumps({"imports": t1 - t0, "build": t2 - t1b, "simulate": t3 - t2,
                  "final_T_jacket": float(model.final(y)["jacket.T"])}))
""",
}


def run_child(code):
    """Run ``code`` in a fresh interpreter; return its report and the wall time (s)."""
    script = f"ROOT = {ROOT!r}\nHERE = {HERE!r}\n" + _PRELUDE + code
    t = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         cwd=ROOT)
    wall = time.perf_counter() - t
    if out.returncode != 0:
        raise RuntimeError(f"child failed:\n{out.stderr[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1]), wall


def interpreter_start(repeats):
    """Median wall time of ``python -c pass`` (s): the interpreter's own start."""
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], check=True)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def measure(repeats):
    """Per case: medians of its children's reports over ``repeats`` fresh processes;
    ``total`` is the interpreter's start plus imports, build and first simulation."""
    start = interpreter_start(repeats)
    rows = []
    for (case, tool), code in CHILDREN.items():
        reports = [run_child(code)[0] for _ in range(repeats)]
        row = {"case": case, "tool": tool, "python_start": start}
        for key in ("imports", "build", "simulate"):
            row[key] = statistics.median(r[key] for r in reports)
        row["total"] = start + row["imports"] + row["build"] + row["simulate"]
        if "final_T_jacket" in reports[0]:
            row["final_T_jacket"] = reports[0]["final_T_jacket"]
        rows.append(row)
    return rows


def print_table(rows):
    head = ("case", "tool", "python", "imports", "build", "1st sim", "TOTAL", "x bt",
            "T_jacket [K]")
    print("time to a first simulation from a fresh process (medians; seconds)")
    print(f"{head[0]:>14} {head[1]:>20}" + "".join(f"{h:>10}" for h in head[2:8])
          + f"{head[8]:>14}")
    bt = {r["case"]: r["total"] for r in rows if r["tool"] == "benchtwin"}
    for r in rows:
        ratio = r["total"] / bt[r["case"]]
        t_j = f"{r['final_T_jacket']:.6f}" if "final_T_jacket" in r else "-"
        print(f"{r['case']:>14} {r['tool']:>20}"
              + "".join(f"{r[k]:>10.3f}" for k in ("python_start", "imports", "build",
                                                    "simulate", "total"))
              + f"{ratio:>10.2f}{t_j:>14}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5, help="fresh processes per case")
    ap.add_argument("--json", help="write the rows as JSON to this file")
    args = ap.parse_args(argv)
    rows = measure(args.repeats)
    print_table(rows)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"first_run": rows}, fh, indent=1)
    return rows


if __name__ == "__main__":
    main()
