"""Side by side: the ladder's simulation with a module constant of benchtwin at two values.

    python benchmarks/ab.py MODULE.CONSTANT A B [--components 999] [--one-way]
                            [--repeats 7] [--rtol 1e-6] [--tunable rad0.UA,pump.H0]
                            [--processes K] [--build]

e.g. ``python benchmarks/ab.py benchtwin.solver.compile.HOIST_PARAMETERS True False``.

The ladder is built (and its integrators made) once per value, then simulated in
alternating order, so slow drifts of a noisy machine hit both alike; it prints the median
of each, their ratio, IDAS's steps and residual calls, and the largest final-state
difference between the two (K). This is how RESULTS.md measures the percentage a single
change makes. A constant read only while building (structure's, compile's) takes effect
because each system is built with its value set; one read at run time (for each
integrator) too, as each system's runs set it again.

Where and in which order the builds land in memory can move a run by more than a change
does (the twelfth session: one change measured 1.26x, 1.27x and 0.94x in three such
runs, 0.89x in fresh processes). ``--processes K`` runs each value in ``K`` fresh
processes instead, in alternating order, each building once and taking the median of
its ``--repeats`` runs; it prints the median over the processes and each process's.

``--build`` times the build instead, in fresh processes (``--processes K``, 5 by default:
a class's template is traced once per process, so only a fresh process times a whole
build), from
Python objects to a ready integrator as ``run.py --build-only`` does: per value the
median build, its stages and structure's passes, and the DAE's size (states, algebraic
unknowns, operations of ``[ode; alg]``), so that a change meant to leave the DAE as it
was can be seen to.

    python benchmarks/ab.py benchtwin.solver.templates.SUBSTITUTE_DEFINITIONS True False --build

Two commits side by side: give ``tree`` for the constant and two source trees as the
values (a ``git worktree`` of the older commit, and this one); each child process then
imports that tree's benchtwin (``--processes`` or ``--build`` needed):

    git worktree add /tmp/wt_before HEAD~1
    python benchmarks/ab.py tree /tmp/wt_before . --build
"""

import argparse
import ast
import contextlib
import importlib
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ladder  # noqa: E402

from benchtwin.solver import CompiledSystem, Simulator, flatten, structure  # noqa: E402

T_END, N_OUT = 600.0, 61


def _target(path):
    """(module, name) of a dotted ``module.CONSTANT`` path."""
    module_path, _, name = path.rpartition(".")
    module = importlib.import_module(module_path)
    if not hasattr(module, name):
        raise SystemExit(f"{module_path} has no attribute {name!r}")
    return module, name


def parse_value(text):
    """A Python literal (True, 4, 1e-3, 'qr'), else the text itself."""
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


#: the pseudo-constant whose values are source trees: ``ab.py tree DIR DIR --build`` builds
#: each tree's benchtwin (a worktree of an older commit, this one), each in its own processes
TREE = "tree"


def child_environment(path, text):
    """The environment of a child process for value ``text``: for :data:`TREE`, the tree's
    package first on the path, so that ``import benchtwin`` finds that tree's."""
    env = dict(os.environ)
    if path == TREE:
        tree = os.path.abspath(text)
        if not os.path.isfile(os.path.join(tree, "benchtwin", "__init__.py")):
            raise SystemExit(f"{text}: not a benchtwin source tree (no benchtwin/__init__.py)")
        env["PYTHONPATH"] = os.pathsep.join([tree] + [x for x in env.get("PYTHONPATH", "")
                                                       .split(os.pathsep) if x])
    return env


@contextlib.contextmanager
def holding(path, value):
    """The module constant at dotted ``path`` set to ``value`` inside the block, restored
    after it (nothing for :data:`TREE`: the process already runs that tree)."""
    if path == TREE:
        yield
        return
    module, name = _target(path)
    original = getattr(module, name)
    setattr(module, name, value)
    try:
        yield
    finally:
        setattr(module, name, original)


def ladder_systems(path, values, components, one_way=False, tunable=None):
    """The ladder of about ``components`` components built once per value of the constant
    at ``path`` (a ``Simulator`` each), the constant restored after each build;
    ``tunable`` as for :class:`CompiledSystem` (None: every parameter stays a symbol)."""
    n = ladder.branches_for(components)
    sims = []
    for v in values:
        with holding(path, v):
            sims.append(Simulator(CompiledSystem(structure(flatten(ladder.cooling_ladder(
                n, allow_flow_reversal=not one_way), definitions=True)), tunable=tunable)))
    return sims


def parse_tunable(text):
    """``--tunable``'s value: comma-separated paths (``""``: evaluate every parameter), or
    None when the option is not given."""
    return None if text is None else [p for p in text.split(",") if p]


def compare(path, values, components=999, one_way=False, repeats=7, rtol=1e-6, tunable=None):
    """Per value: ``(value, median simulate time in s, (IDAS steps, residual calls), largest
    final-state difference to the first value's run in K, algebraic unknowns)``."""
    return _compared(path, values, components, one_way, repeats, rtol, tunable)[0]


def _compared(path, values, components, one_way, repeats, rtol, tunable):
    """:func:`compare`'s rows, and each value's ``(simulator, first result)``."""
    grid = np.linspace(0.0, T_END, N_OUT)

    def simulate(v, sim):
        with holding(path, v):  # a constant read when an integrator is made counts too
            return sim.simulate(T_END, t=grid, inputs=ladder.LADDER_INPUTS, rtol=rtol,
                                atol=rtol)

    runs = [(v, sim, simulate(v, sim))
            for v, sim in zip(values, ladder_systems(path, values, components, one_way,
                                                     tunable))]
    times = [[] for _ in values]
    counters = [None] * len(values)
    for _ in range(repeats):
        for k, (v, sim, _) in enumerate(runs):
            t0 = time.perf_counter()
            simulate(v, sim)
            times[k].append(time.perf_counter() - t0)
            st = sim.c.last_integrator_stats
            counters[k] = (st["nsteps"], st["nfevals"])
    first = runs[0][2]
    paths = runs[0][1].c.info.x_paths
    rows = [(v, statistics.median(t), cnt, max(abs(r.final(p) - first.final(p)) for p in paths),
             sim.c.nz) for (v, sim, r), t, cnt in zip(runs, times, counters)]
    return rows, [(sim, r) for _, sim, r in runs]


def run_alone(path, value, components=999, one_way=False, repeats=7, rtol=1e-6,
              tunable=None):
    """One value in this process: ``{"median": s, "counters": (steps, residual calls),
    "nz": algebraic unknowns, "final": {state path: final value}}``."""
    [(_, median, counters, _, nz)], [(sim, res)] = _compared(
        path, [value], components, one_way, repeats, rtol, tunable)
    return {"median": median, "counters": counters, "nz": nz,
            "final": {p: float(res.final(p)) for p in sim.c.info.x_paths}}


def build_alone(path, value, components=999, one_way=False):
    """One build in this process with the constant at ``value``: ``run.py``'s stage times
    (s; ``build`` their sum), ``passes`` (structure's, s) and the DAE's size."""
    import run
    with holding(path, value):
        times, csys = run.build_stages(lambda: ladder.cooling_ladder(
            ladder.branches_for(components), allow_flow_reversal=not one_way))
        times["integrator"], _ = run.clock(lambda: csys.integrator(
            np.linspace(0.0, 1.0, N_OUT), run.RTOL, run.ATOL))
    times["build"] = sum(times.values())
    import benchtwin
    return {"times": times, "passes": csys.sdae.stats.get("seconds", {}),
            "size": [csys.nx, csys.nz, csys.span_dae.n_instructions()],
            "package": os.path.dirname(os.path.dirname(os.path.abspath(benchtwin.__file__)))}


def compare_builds(path, texts, processes, components=999, one_way=False):
    """:func:`build_alone` for each value in ``processes`` fresh processes (alternating
    order); returns ``{text: [result per process]}``."""
    options = ["--build", "--components", str(components)] + (["--one-way"] if one_way else [])
    results = _in_children(path, texts, processes, options)
    for text, runs in results.items():
        for result in runs:
            if path == TREE and os.path.realpath(result["package"]) != os.path.realpath(text):
                raise SystemExit(f"tree {text}: the child imported benchtwin from "
                                 f"{result['package']} instead")
    return results


def _in_children(path, texts, processes, options):
    """``{text: [the JSON each child printed]}``: this script run alone for each value in
    ``processes`` fresh processes, the values in alternating order."""
    results = {t: [] for t in texts}
    for k in range(processes):
        for text in (texts if k % 2 == 0 else texts[::-1]):
            out = subprocess.run([sys.executable, os.path.abspath(__file__), path, text,
                                  "--alone", *options], capture_output=True, text=True,
                                 env=child_environment(path, text))
            if out.returncode:
                raise SystemExit(f"value {text}: the child process failed:\n{out.stderr}")
            results[text].append(json.loads(out.stdout.strip().splitlines()[-1]))
    return results


def print_builds(path, texts, results, components, one_way):
    """The table of :func:`compare_builds`' results: medians, and the ratio to the first."""
    stages = ["construct", "flatten", "structure", "functions", "integrator"]
    runs = next(iter(results.values()))
    print(f"ladder, {ladder.ladder_components(ladder.branches_for(components))} components"
          f"{', one-way' if one_way else ''}: build from Python objects to an integrator, "
          f"median over {len(runs)} fresh processes each (alternating), s")
    base = statistics.median(r["times"]["build"] for r in results[texts[0]])
    for text in texts:
        rs = results[text]
        build = statistics.median(r["times"]["build"] for r in rs)
        x, z, ops = rs[0]["size"]
        print(f"  {path} = {text:>8}: {build:7.3f} s ({build / base:.3f}x)  "
              + "  ".join(f"{s} {statistics.median(r['times'][s] for r in rs):.3f}"
                          for s in stages)
              + f"  | DAE {x} x, {z} z, {ops} ops")
        print("      passes: " + "  ".join(
            f"{p} {statistics.median(r['passes'][p] for r in rs):.3f}"
            for p in rs[0]["passes"]))
        print("      builds: " + ", ".join(f"{r['times']['build']:.3f}" for r in rs))


def compare_in_processes(path, texts, processes, options):
    """Like :func:`compare`, each value in ``processes`` fresh processes (alternating
    order); ``texts``: the values as given; ``options``: the other arguments as given.
    Returns ``(rows, per-process medians)``."""
    results = _in_children(path, texts, processes, options)
    first = results[texts[0]][0]["final"]
    rows = []
    for text in texts:
        runs = results[text]
        diff = max(abs(runs[0]["final"][p] - first[p]) for p in first)
        rows.append((parse_value(text), statistics.median(r["median"] for r in runs),
                     tuple(runs[0]["counters"]), diff, runs[0]["nz"]))
    return rows, {t: [r["median"] for r in results[t]] for t in texts}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("constant", help="dotted path, e.g. benchtwin.solver.structure.MAX_FILL")
    ap.add_argument("values", nargs="+", help="two or more values (Python literals)")
    ap.add_argument("--components", type=int, default=999)
    ap.add_argument("--one-way", action="store_true")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--tunable", metavar="PATHS",
                    help="build with only these parameters tunable, comma-separated (run.py's "
                         "`sim ev`: rad0.UA,pump.H0); every other one evaluated")
    ap.add_argument("--processes", type=int, default=0, metavar="K",
                    help="run each value in K fresh processes, alternating (see above)")
    ap.add_argument("--build", action="store_true",
                    help="time the build, not the simulation (fresh processes; see above)")
    ap.add_argument("--alone", action="store_true", help=argparse.SUPPRESS)  # a child's run
    a = ap.parse_args(argv)
    values = [parse_value(v) for v in a.values]
    if a.constant == TREE and not (a.build or a.processes or a.alone):
        raise SystemExit("tree: each tree runs in its own processes: give --processes K "
                         "or --build")
    if a.build:
        if a.alone:
            print(json.dumps(build_alone(a.constant, values[0], a.components, a.one_way)))
            return
        results = compare_builds(a.constant, a.values, a.processes or 5, a.components,
                                 a.one_way)
        print_builds(a.constant, a.values, results, a.components, a.one_way)
        return
    if a.alone:
        print(json.dumps(run_alone(a.constant, values[0], a.components, a.one_way, a.repeats,
                                   a.rtol, parse_tunable(a.tunable))))
        return
    per_process = None
    if a.processes:
        options = ["--components", str(a.components), "--repeats", str(a.repeats),
                   "--rtol", repr(a.rtol)] + (["--one-way"] if a.one_way else []) \
            + ([] if a.tunable is None else ["--tunable", a.tunable])
        rows, per_process = compare_in_processes(a.constant, a.values, a.processes, options)
        how = f"median over {a.processes} fresh processes each (alternating), of {a.repeats} runs"
    else:
        rows = compare(a.constant, values, a.components, a.one_way, a.repeats, a.rtol,
                       parse_tunable(a.tunable))
        how = f"median of {a.repeats} alternating runs"
    base = rows[0][1]
    print(f"ladder, {ladder.ladder_components(ladder.branches_for(a.components))} components"
          f"{', one-way' if a.one_way else ''}, rtol {a.rtol:g}"
          f"{'' if a.tunable is None else ', tunable ' + repr(a.tunable)}, {how}")
    for text, (v, t, (steps, fevals), d, nz) in zip(a.values, rows):
        print(f"  {a.constant} = {v!r:>8}: {t * 1e3:8.2f} ms  ({t / base:.3f}x)  "
              f"steps {steps}, residual calls {fevals}, {nz} algebraic unknowns, "
              f"final states within {d:.1e} K")
        if per_process:
            print("      processes: " + ", ".join(f"{x * 1e3:.1f}" for x in per_process[text])
                  + " ms")


if __name__ == "__main__":
    main()
