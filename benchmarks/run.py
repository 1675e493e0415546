"""benchtwin performance suite: the scaling ladder and the engine, against hand-written
CasADi and scipy. One command::

    python benchmarks/run.py [--quick] [--json FILE] [--plot FILE] [--repeats K]
                             [--components N,N,...] [--scipy-repeats K]

Per size it measures, separately: model construction (Python objects, with
the balance checks done on assignment), flattening, the structural passes,
CasADi function and integrator creation, the first simulation, and a
repeated simulation with new parameters (no rebuild); then the same system
written by hand in CasADi (:mod:`handwritten`, same equations, tolerances
and output grid; for the one-way ladder also :mod:`handwritten_loop`, the same
equations in loop form, the faster floor; for the two-way ladder
:mod:`handwritten_two_way`, the two-way parts' equations by hand; both compared
on every state) and with scipy ``solve_ivp`` BDF and a Python right-hand
side (:mod:`scipy_rhs`: the same physics as the row, ``LadderRHS`` for the
one-way ladder, compared with :mod:`handwritten` where coolant flows,
``LadderTwoWayRHS`` for the two-way ladder, compared with
:mod:`handwritten_two_way` on every state). Simulation figures are medians
of ``--repeats`` runs (scipy's of ``--scipy-repeats``), all measured in this
one run, so the ratios compare like with like on a noisy machine. The
final-state difference to the hand-written model is printed beside each
ratio. ``--quick`` runs the small sizes only (under a minute); the full run
adds 1,000 to 10,000 components, the peak resident memory of the largest
case (in a fresh subprocess) and C code generation. Last, the time to a first
simulation from a fresh interpreter, imports included (:mod:`first_run`).
"""

import argparse
import functools
import inspect
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import first_run  # noqa: E402
import handwritten  # noqa: E402
import handwritten_loop  # noqa: E402
import handwritten_two_way  # noqa: E402
import ladder  # noqa: E402
import ladder_steps  # noqa: E402
import scipy_rhs  # noqa: E402
from benchtwin.solver import CompiledSystem, Simulator, flatten, structure  # noqa: E402

RTOL, ATOL = 1e-6, 1e-6
T_END, N_OUT = 600.0, 61          # s of warm-up, output points (ladder)
ENGINE_T, ENGINE_G = 1.0, 0.6    # s simulated, feed factor (engine)
QUICK_COMPONENTS = [47, 99, 299]
FULL_COMPONENTS = [47, 99, 299, 999, 2999, 9999]
SCIPY_MAX = 2999                   # components; above, scipy takes minutes (see RESULTS.md)
#: the scipy model of each ladder: the same physics as benchtwin's row
SCIPY_LADDER = {False: scipy_rhs.LadderTwoWayRHS, True: scipy_rhs.LadderRHS}
#: tolerances of the tolerance-averaged ratios, those of ladder_steps.py
AVERAGE_RTOLS = ladder_steps.RTOLS


def clock(f):
    t = time.perf_counter()
    out = f()
    return time.perf_counter() - t, out


def median_time(f, k):
    return statistics.median(clock(f)[0] for _ in range(k))


#: flatten as ``build()`` does; a source tree from before the definitions (which
#: ``ab.py tree`` may import) flattens as written
FLATTEN_AS_BUILD = {"definitions": True} \
    if "definitions" in inspect.signature(flatten).parameters else {}


def build_stages(make):
    """Time each stage from Python objects to a ready integrator; returns (times, csys)."""
    t = {}
    t["construct"], system = clock(make)
    t["flatten"], flat = clock(lambda: flatten(system, **FLATTEN_AS_BUILD))
    t["structure"], sdae = clock(lambda: structure(flat))
    t["functions"], csys = clock(lambda: CompiledSystem(sdae))
    return t, csys


def ladder_case(components, repeats, with_scipy, one_way=False, scipy_repeats=None):
    """One ladder size; ``one_way`` builds it with allow_flow_reversal=False parts.
    scipy runs ``scipy_repeats`` times (default: half of ``repeats`` up to 300
    components, once above), with the model of the same physics (:data:`SCIPY_LADDER`)."""
    n = ladder.branches_for(components)
    grid = np.linspace(0.0, T_END, N_OUT)
    t, csys = build_stages(lambda: ladder.cooling_ladder(n, allow_flow_reversal=not one_way))
    t["integrator"], _ = clock(lambda: csys.integrator((grid - grid[0]) / T_END, RTOL, ATOL))
    t["build"] = sum(t.values())
    sim = Simulator(csys)
    run = lambda params=None: sim.simulate(T_END, t=grid, inputs=ladder.LADDER_INPUTS,  # noqa
                                           params=params, rtol=RTOL, atol=ATOL)
    t["first_simulate"], res = clock(run)
    t["simulate"] = median_time(run, repeats)
    new = {"rad0.UA": 1500.0, "pump.H0": 13.0}
    t["resimulate_new_params"] = median_time(lambda: run(new), repeats)
    # the same structured DAE compiled with every other parameter evaluated into the
    # equations (tunable: only the re-sim's two), as a hand-written model has them
    t["evaluated_compile"], ev = clock(lambda: CompiledSystem(csys.sdae, tunable=list(new)))
    t["evaluated_compile"] += clock(
        lambda: ev.integrator((grid - grid[0]) / T_END, RTOL, ATOL))[0]
    ev_sim = Simulator(ev)
    ev_run = lambda: ev_sim.simulate(T_END, t=grid, inputs=ladder.LADDER_INPUTS,  # noqa: E731
                                     rtol=RTOL, atol=ATOL)
    ev_run()  # its first run (initialization), as benchtwin's own 1st sim
    t["simulate_evaluated"] = median_time(ev_run, repeats)
    # hand-written CasADi: build (expressions and integrator), then simulate
    ref = None
    try:
        hw_build, hw = clock(lambda: handwritten.LadderDAE(n))
        hw_build += clock(lambda: hw.integrator(grid, RTOL, ATOL))[0]
        t["handwritten_build"] = hw_build
        t["handwritten_simulate"] = median_time(lambda: hw.simulate(grid, ladder.LADDER_INPUTS,
                                                                    RTOL, ATOL), repeats)
        ref = hw.final(hw.simulate(grid, ladder.LADDER_INPUTS, RTOL, ATOL))
        flowing = hw.flowing(ref)
        t["diff_handwritten_K"] = max(abs(res.final(k) - ref[k]) for k in flowing)
        # starved radiators (flow ~1e-13 kg/s): the two models regularize differently there
        t["diff_handwritten_starved_K"] = max(
            (abs(res.final(k) - ref[k]) for k in ref if k not in flowing), default=0.0)
    except RuntimeError as exc:  # the comparison fails, not benchtwin: say so, go on
        t["handwritten_error"] = str(exc).strip().splitlines()[-1][:200]
        print(f"ladder {components}: hand-written model failed: {t['handwritten_error']}")
    if one_way:
        # the one-way floor in loop form (header flows only): LadderDAE's equations,
        # written the cheaper way
        _, floor = _floor_case(t, "handwritten_loop", "loop-form",
                               handwritten_loop.LadderLoopDAE, n, grid, repeats, res)
    else:
        # the two-way floor: benchtwin's two-way equations by hand; scipy's two-way model
        # is compared with it on every state
        ref, floor = _floor_case(t, "handwritten_two_way", "two-way",
                                 handwritten_two_way.LadderTwoWayDAE, n, grid, repeats, res)
        flowing = None if ref is None else list(ref)
    if floor is not None:
        k = repeats if components < 1000 else 1
        t["tolerance_averaged"], t["tolerance_averaged_evaluated"] = tolerance_averaged(
            [sim, ev_sim], floor, grid, k)
    if with_scipy:
        model = SCIPY_LADDER[one_way]
        t["scipy_model"] = model.__name__
        try:
            k = scipy_repeats or (1 if components > 300 else max(1, repeats // 2))
            # the model's one-off setup (LadderRHS probes its network's sparsity) is
            # its build, timed apart; each run starts from the same guesses
            t["scipy_setup"], sp = clock(lambda: model(n, ladder.LADDER_INPUTS))
            t["scipy_simulate"] = median_time(lambda: sp.simulate(grid, RTOL, ATOL), k)
            fin = sp.final(sp.simulate(grid, RTOL, ATOL))
            if ref is not None:
                # one-way: against LadderDAE where coolant flows; two-way: against the
                # two-way floor on every state
                t["diff_scipy_K"] = max(abs(fin[k] - ref[k]) for k in flowing)
        except Exception as exc:  # noqa: BLE001 - a failed reference is reported, not fatal
            t["scipy_error"] = str(exc).strip().splitlines()[-1][:200]
            print(f"ladder {components}: scipy model failed: {t['scipy_error']}")
    t.update(components=ladder.ladder_components(n), branches=n, states=csys.nx,
             algebraics=csys.nz, one_way=one_way)
    return t


def _floor_case(t, key, label, make, n, grid, repeats, res):
    """Time the hand-written floor ``make(n)`` into ``t`` (``key + "_build"``,
    ``key + "_simulate"``) and its largest final-state difference to benchtwin's result
    ``res`` over every state (``"diff_" + key + "_K"``); returns the floor's final states
    and the floor (both None if it failed: a failure is reported, not fatal)."""
    try:
        build, floor = clock(lambda: make(n))
        build += clock(lambda: floor.integrator(grid, RTOL, ATOL))[0]
        t[key + "_build"] = build
        t[key + "_simulate"] = median_time(
            lambda: floor.simulate(grid, ladder.LADDER_INPUTS, RTOL, ATOL), repeats)
        ref = floor.final(floor.simulate(grid, ladder.LADDER_INPUTS, RTOL, ATOL))
        t["diff_" + key + "_K"] = max(abs(res.final(k) - v) for k, v in ref.items())
        return ref, floor
    except RuntimeError as exc:
        t[key + "_error"] = str(exc).strip().splitlines()[-1][:200]
        print(f"ladder {ladder.ladder_components(n)}: hand-written {label} model failed: "
              f"{t[key + '_error']}")
        return None, None


def tolerance_averaged(sims, floor, grid, repeats=1):
    """Per benchtwin simulator in ``sims``: the geometric mean over :data:`AVERAGE_RTOLS`
    of its simulate time over ``floor``'s, each the median of ``repeats`` runs after one
    that makes the integrators of that tolerance."""
    ratios = [[] for _ in sims]
    for rtol in AVERAGE_RTOLS:
        floor_run = functools.partial(floor.simulate, grid, ladder.LADDER_INPUTS, rtol, rtol)
        floor_run()
        floor_s = median_time(floor_run, repeats)
        for k, sim in enumerate(sims):
            run = functools.partial(sim.simulate, T_END, t=grid, inputs=ladder.LADDER_INPUTS,
                                    rtol=rtol, atol=rtol)
            run()
            ratios[k].append(median_time(run, repeats) / floor_s)
    return [ladder_steps.geometric_mean(v) for v in ratios]


def engine_case(n_cyl, repeats, compile_c=False):
    E = ladder.ENGINE
    deg = math.radians(1.0) / E["w_start"]           # s per crank degree at the start speed
    grid = np.arange(0.0, ENGINE_T + deg / 2, deg)   # crank-angle resolved: every degree
    t, csys = build_stages(lambda: ladder.engine(n_cyl))
    t["integrator"], _ = clock(lambda: csys.integrator((grid - grid[0]) / ENGINE_T, RTOL, ATOL))
    t["build"] = sum(t.values())
    sim = Simulator(csys)
    run = lambda params=None, method=None: sim.simulate(  # noqa: E731
        ENGINE_T, t=grid, inputs={"g": ENGINE_G}, params=params, rtol=RTOL, atol=ATOL,
        method=method)
    t["first_simulate"], res = clock(run)
    t["simulate"] = median_time(run, repeats)
    t["resimulate_new_params"] = median_time(lambda: run({"brake.b": 0.1 * n_cyl}), repeats)
    # the engine is not stiff: Adams without Jacobians, for benchtwin and the floor alike
    adams = run(method="adams")
    t["simulate_adams"] = median_time(lambda: run(method="adams"), repeats)
    hw_build, hw = clock(lambda: handwritten.EngineODE(n_cyl))
    hw_build += clock(lambda: hw.integrator(grid, RTOL, ATOL))[0]
    t["handwritten_build"] = hw_build
    t["handwritten_simulate"] = median_time(lambda: hw.simulate(grid, ENGINE_G, RTOL, ATOL),
                                            repeats)
    xf = hw.simulate(grid, ENGINE_G, RTOL, ATOL)
    t["diff_handwritten_rad_s"] = abs(res.final("crankshaft.w") - xf[0, -1])
    t["handwritten_simulate_adams"] = median_time(
        lambda: hw.simulate(grid, ENGINE_G, RTOL, ATOL, "adams"), repeats)
    t["diff_adams_rad_s"] = abs(adams.final("crankshaft.w")
                                - hw.simulate(grid, ENGINE_G, RTOL, ATOL, "adams")[0, -1])
    sp = scipy_rhs.EngineRHS(n_cyl, ENGINE_G)
    t["scipy_simulate"] = median_time(lambda: sp.simulate(grid, RTOL, ATOL), 1)
    t["diff_scipy_rad_s"] = abs(sp.simulate(grid, RTOL, ATOL)[0, -1] - xf[0, -1])
    t["scipy_rk45_simulate"] = median_time(lambda: sp.simulate(grid, RTOL, ATOL, "RK45"), 1)
    t["real_time_factor"] = ENGINE_T / t["simulate"]
    t["real_time_factor_adams"] = ENGINE_T / t["simulate_adams"]
    if compile_c and hasattr(csys, "compile_c"):  # the option of core_speedups.patch
        t["compile_c_s"] = csys.compile_c()
        sim = Simulator(csys)
        run()
        t["simulate_compiled_c"] = median_time(run, repeats)
        t["real_time_factor_compiled_c"] = ENGINE_T / t["simulate_compiled_c"]
        t["diff_compiled_c_rad_s"] = abs(run().final("crankshaft.w") - res.final("crankshaft.w"))
    t.update(components=ladder.engine_components(n_cyl), cylinders=n_cyl, states=csys.nx,
             algebraics=csys.nz)
    return t


def memory_case(components, one_way=False):
    """Build and simulate one ladder in a fresh process; its peak resident memory (MB)."""
    code = ("import sys, json, resource; sys.path.insert(0, %r); import run; "
            "t = run.ladder_case(%d, 1, False, %r); "
            "t['peak_rss_MB'] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024; "
            "print(json.dumps(t))") % (HERE, components, one_way)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def build_only_case(components, one_way=False):
    """Stage times from Python objects to a ready integrator, and peak RSS, in a fresh process."""
    code = ("import sys, json, resource; sys.path.insert(0, %r); import run, ladder, numpy as np; "
            "t, c = run.build_stages(lambda: ladder.cooling_ladder(ladder.branches_for(%d), "
            "allow_flow_reversal=not %r)); "
            "g = np.linspace(0, 1, run.N_OUT); "
            "t['integrator'], _ = run.clock(lambda: c.integrator(g, run.RTOL, run.ATOL)); "
            "t['build'] = sum(t.values()); t['components'] = %d; t['states'] = c.nx; "
            "t['algebraics'] = c.nz; t['structure_passes'] = c.sdae.stats.get('seconds', {}); "
            "t['peak_rss_MB'] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024; "
            "print(json.dumps(t))") % (HERE, components, one_way, components)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def exponent(rows):
    """Least-squares slope of log(build) against log(components), sizes of 99 and up."""
    pts = [(r["components"], r["build"]) for r in rows if r["components"] >= 99]
    if len(pts) < 2:
        return float("nan")
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


def fmt(v, spec=".3f"):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def ratio(a, b):
    """a / b, or None where either figure is missing."""
    return a / b if a is not None and b else None


def print_tables(lrows, erows, slope, orows=(), oslope=float("nan")):
    for title, rows, sl in (("cooling ladder, two-way parts (the library default)", lrows, slope),
                            ("cooling ladder, one-way parts (allow_flow_reversal=False)",
                             orows, oslope)):
        if rows:
            _ladder_table(title, rows, sl)
    _engine_table(erows)
    print("\nratio rows (benchtwin / hand-written CasADi simulate; scipy / benchtwin):")
    for r in list(lrows) + list(orows):
        sc = r.get("scipy_simulate")
        two_way = "" if r.get("one_way") else (
            f", bt/hw2 {fmt(ratio(r['simulate'], r.get('handwritten_two_way_simulate')), '.2f')}"
            f" (two-way floor, every state within "
            f"{fmt(r.get('diff_handwritten_two_way_K'), '.1e')} K)")
        loop = "" if not r.get("one_way") else (
            f", bt/hwL {fmt(ratio(r['simulate'], r.get('handwritten_loop_simulate')), '.2f')}"
            f" (loop-form floor, every state within "
            f"{fmt(r.get('diff_handwritten_loop_K'), '.1e')} K)")
        print(f"  ladder {r['components']:>6} components{', one-way' if r.get('one_way') else ''}:"
              f" bt/hw {fmt(ratio(r['simulate'], r.get('handwritten_simulate')), '.2f')}" + loop
              + ", "
              f"scipy/bt {fmt(ratio(sc, r['simulate']), '.1f')} (scipy "
              f"{r.get('scipy_model', '-')}, within {fmt(r.get('diff_scipy_K'), '.1e')} K of "
              f"{'hw where coolant flows' if r.get('one_way') else 'hw2 on every state'}), "
              f"final-state difference {fmt(r.get('diff_handwritten_K'), '.1e')} K" + two_way
              + f"; parameters evaluated (tunable: the re-sim's two) "
              f"{fmt(ratio(r.get('simulate_evaluated'), r.get(_floor_key(r) + '_simulate')), '.2f')}"
              f" of the {'loop-form' if r.get('one_way') else 'two-way'} floor"
              f"; over rtol {AVERAGE_RTOLS[0]:g}-{AVERAGE_RTOLS[-1]:g} (geometric mean) "
              f"{fmt(r.get('tolerance_averaged'), '.2f')}, evaluated "
              f"{fmt(r.get('tolerance_averaged_evaluated'), '.2f')}")
    for r in erows:
        print(f"  engine {r['cylinders']:>2} cylinders: bt/hw "
              f"{r['simulate'] / r['handwritten_simulate']:.2f} (BDF), "
              f"{r['simulate_adams'] / r['handwritten_simulate_adams']:.2f} (Adams); "
              f"scipy BDF / bt Adams {r['scipy_simulate'] / r['simulate_adams']:.1f}, "
              f"scipy RK45 / bt Adams {r['scipy_rk45_simulate'] / r['simulate_adams']:.1f}; "
              f"{r['real_time_factor']:.1f}x real time (BDF), "
              f"{r['real_time_factor_adams']:.1f}x (Adams)"
              + (f" ({r['real_time_factor_compiled_c']:.1f}x with compile_c)"
                 if "real_time_factor_compiled_c" in r else ""))


def _floor_key(r):
    """The result keys' prefix of the floor of row ``r``'s physics: the loop form one-way,
    the two-way floor two-way."""
    return "handwritten_loop" if r.get("one_way") else "handwritten_two_way"


def _ladder_table(title, lrows, slope):
    """One ladder table; two-way rows add the two-way floor's columns (hw2), one-way rows
    the loop-form floor's (hwL); ``dT sp`` is scipy's final-state difference to the floor
    of its physics (one-way: hw where coolant flows; two-way: hw2 on every state);
    ``sim ev`` the same DAE compiled with every parameter but the re-sim's two evaluated
    into the equations (``tunable``), ``ev/floor`` its ratio to the floor of its physics
    (hw2 two-way, hwL one-way); ``avg/fl`` and ``avg ev/fl`` the geometric means of the
    two builds' ratios to that floor over :data:`AVERAGE_RTOLS`; ``fl build`` that
    floor's build (its CasADi expressions and integrator), ``B/fl`` benchtwin's build over
    it."""
    print(f"\n{title} (median simulate of repeats; seconds)")
    two_way = any(not r.get("one_way") for r in lrows)
    one_way = any(r.get("one_way") for r in lrows)
    head = ("comp", "x", "z", "construct", "flatten", "structure", "functions", "integr",
            "BUILD", "1st sim", "sim", "re-sim", "hw sim", "scipy", "bt/hw", "scipy/bt",
            "dT hw [K]", "starved") + (("hw2 sim", "bt/hw2", "dT hw2") if two_way else ()) \
        + (("hwL sim", "bt/hwL") if one_way else ()) \
        + ("dT sp", "sim ev", "ev/floor", "avg/fl", "avg ev/fl", "fl build", "B/fl")
    print(" ".join(f"{h:>9}" for h in head))
    for r in lrows:
        sc = r.get("scipy_simulate")
        floor = _floor_key(r)
        hw2 = (fmt(r.get("handwritten_two_way_simulate")),
               fmt(ratio(r["simulate"], r.get("handwritten_two_way_simulate")), ".2f"),
               fmt(r.get("diff_handwritten_two_way_K"), ".1e")) if two_way else ()
        hwl = (fmt(r.get("handwritten_loop_simulate")),
               fmt(ratio(r["simulate"], r.get("handwritten_loop_simulate")), ".2f")) \
            if one_way else ()
        print(" ".join(f"{c:>9}" for c in (
            r["components"], r["states"], r["algebraics"], fmt(r["construct"]),
            fmt(r["flatten"]), fmt(r["structure"]), fmt(r["functions"]), fmt(r["integrator"]),
            fmt(r["build"]), fmt(r["first_simulate"]), fmt(r["simulate"]),
            fmt(r["resimulate_new_params"]), fmt(r.get("handwritten_simulate")), fmt(sc),
            fmt(ratio(r["simulate"], r.get("handwritten_simulate")), ".2f"),
            fmt(ratio(sc, r["simulate"]), ".2f"), fmt(r.get("diff_handwritten_K"), ".1e"),
            fmt(r.get("diff_handwritten_starved_K"), ".1e")) + hw2 + hwl
            + (fmt(r.get("diff_scipy_K"), ".1e"), fmt(r.get("simulate_evaluated")),
               fmt(ratio(r.get("simulate_evaluated"), r.get(floor + "_simulate")), ".2f"),
               fmt(r.get("tolerance_averaged"), ".2f"),
               fmt(r.get("tolerance_averaged_evaluated"), ".2f"),
               fmt(r.get(floor + "_build")),
               fmt(ratio(r["build"], r.get(floor + "_build")), ".1f"))))
    print(f"fitted build-time exponent (components >= 99): {slope:.2f}")


def _engine_table(erows):
    print("\nengine, crank-angle resolved (1 deg output), 1 s simulated (seconds); BDF and "
          "Adams (simulate(method='adams'), the floor the same); scipy BDF (the issue's "
          "baseline) and RK45 (scipy's best here)")
    head = ("cyl", "x", "build", "1st sim", "sim BDF", "re-sim", "hw BDF", "bt/hw",
            "sim Adams", "hw Adams", "bt/hw A", "scipy BDF", "scipy RK45", "BDF/bt A",
            "RK45/bt A", "x rt A", "C: sim", "C: x rt", "dw hw")
    print(" ".join(f"{h:>10}" for h in head))
    for r in erows:
        print(" ".join(f"{c:>10}" for c in (
            r["cylinders"], r["states"], fmt(r["build"]), fmt(r["first_simulate"]),
            fmt(r["simulate"], ".4f"), fmt(r["resimulate_new_params"], ".4f"),
            fmt(r["handwritten_simulate"], ".4f"),
            fmt(r["simulate"] / r["handwritten_simulate"], ".2f"),
            fmt(r["simulate_adams"], ".4f"), fmt(r["handwritten_simulate_adams"], ".4f"),
            fmt(r["simulate_adams"] / r["handwritten_simulate_adams"], ".2f"),
            fmt(r["scipy_simulate"], ".4f"), fmt(r["scipy_rk45_simulate"], ".4f"),
            fmt(r["scipy_simulate"] / r["simulate_adams"], ".1f"),
            fmt(r["scipy_rk45_simulate"] / r["simulate_adams"], ".1f"),
            fmt(r["real_time_factor_adams"], ".1f"),
            fmt(r.get("simulate_compiled_c"), ".4f"),
            fmt(r.get("real_time_factor_compiled_c"), ".1f"),
            fmt(max(r["diff_handwritten_rad_s"], r["diff_adams_rad_s"]), ".1e"))))


def plot(lrows, path, orows=()):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    c = np.array([r["components"] for r in lrows], dtype=float)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for key, label in (("build", "build (objects to integrator)"),
                       ("construct", "construction"), ("flatten", "flatten"),
                       ("structure", "structural passes"),
                       ("integrator", "integrator creation")):
        a1.loglog(c, [r[key] for r in lrows], "o-", label=label)
    a1.loglog(c, lrows[-1]["build"] * c / c[-1], "k:", label="linear")
    pts = [(r["components"], r["handwritten_two_way_build"]) for r in lrows
           if r.get("handwritten_two_way_build")]
    if pts:
        a1.loglog([p[0] for p in pts], [p[1] for p in pts], "x--", color="gray",
                  label="hand-written CasADi two-way: its own build")
    # the targets: 0.5 s at 1,000 components, 5 s at 10,000
    a1.loglog([1000, 10000], [0.5, 5.0], "r*", markersize=10, label="build targets")
    a1.set_xlabel("components")
    a1.set_ylabel("time [s]")
    a1.set_title("build")
    a1.legend(fontsize=7)
    for key, label in (("simulate", "benchtwin"), ("handwritten_simulate", "hand-written CasADi"),
                       ("handwritten_two_way_simulate", "hand-written CasADi, two-way"),
                       ("scipy_simulate", "scipy BDF, Python RHS")):
        pts = [(r["components"], r[key]) for r in lrows if r.get(key)]
        a2.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=label)
    if orows:
        a2.loglog([r["components"] for r in orows], [r["simulate"] for r in orows], "s--",
                  label="benchtwin, one-way parts")
        pts = [(r["components"], r["handwritten_loop_simulate"]) for r in orows
               if r.get("handwritten_loop_simulate")]
        if pts:
            a2.loglog([p[0] for p in pts], [p[1] for p in pts], "^--",
                      label="hand-written CasADi, one-way, loop form")
    a2.set_xlabel("components")
    a2.set_ylabel("time [s]")
    a2.set_title(f"simulate {T_END:.0f} s (median)")
    a2.legend(fontsize=7)
    for a in (a1, a2):
        a.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes only (under a minute)")
    ap.add_argument("--json", help="write the figures to this JSON file")
    ap.add_argument("--plot", help="write the scaling plot to this PNG")
    ap.add_argument("--repeats", type=int, default=None)
    ap.add_argument("--components", help="comma-separated ladder sizes instead of the default")
    ap.add_argument("--scipy-repeats", type=int, default=None,
                    help="scipy runs per median (default: half of --repeats up to 300 "
                         "components, one above)")
    ap.add_argument("--build-only", type=int, metavar="N",
                    help="only build a ladder of about N components in a fresh process and "
                         "print its stage times and peak resident memory")
    ap.add_argument("--one-way", action="store_true",
                    help="with --build-only: the ladder with allow_flow_reversal=False parts")
    args = ap.parse_args(argv)
    if args.build_only:
        print(json.dumps(build_only_case(args.build_only, args.one_way), indent=1))
        return
    repeats = args.repeats or (3 if args.quick else 5)
    sizes = QUICK_COMPONENTS if args.quick else FULL_COMPONENTS
    if args.components:
        sizes = [int(c) for c in args.components.split(",")]
    cylinders = [1, 4] if args.quick else [1, 4, 8, 16]
    wall = time.perf_counter()
    lrows, orows = [], []
    for comp in sizes:
        for one_way, rows in ((False, lrows), (True, orows)):
            if comp >= 9999:  # a fresh process: its peak memory is this case alone
                r = memory_case(comp, one_way)
            else:
                r = ladder_case(comp, repeats if comp < 999 else 3, comp <= SCIPY_MAX, one_way,
                                args.scipy_repeats)
            rows.append(r)
            print(f"ladder {r['components']}{' one-way' if one_way else ''}: build "
                  f"{r['build']:.3f} s, simulate {r['simulate']:.3f} s (hand-written "
                  f"{fmt(r.get('handwritten_simulate'), '.3f')} s"
                  + (f", loop form {fmt(r.get('handwritten_loop_simulate'), '.3f')} s"
                     if one_way else ", two-way hand-written "
                     f"{fmt(r.get('handwritten_two_way_simulate'), '.3f')} s") + ")"
                  + (f", peak RSS {r['peak_rss_MB']:.0f} MB" if "peak_rss_MB" in r else ""),
                  flush=True)
    erows = [engine_case(k, repeats, compile_c=(k == 4 and not args.quick)) for k in cylinders]
    slope, oslope = exponent(lrows), exponent(orows)
    print_tables(lrows, erows, slope, orows, oslope)
    # the wait before a first result in a fresh process (imports included), small models
    frows = first_run.measure(3 if args.quick else 5)
    print()
    first_run.print_table(frows)
    print(f"\nsuite wall time {time.perf_counter() - wall:.1f} s; "
          f"peak RSS of this process {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")
    if args.plot or not args.quick:
        plot(lrows, args.plot or os.path.join(HERE, "scaling.png"), orows)
    if args.json:
        cases = []
        for r in lrows + orows:
            system = "cooling_ladder_one_way" if r["one_way"] else "cooling_ladder"
            cases.append({"system": system, "n": r["components"], "build_s": r["build"],
                          "simulate_s": r["simulate"],
                          "handwritten_simulate_s": r.get("handwritten_simulate"),
                          "scipy_simulate_s": r.get("scipy_simulate"),
                          "handwritten_two_way_simulate_s": r.get("handwritten_two_way_simulate"),
                          "handwritten_loop_simulate_s": r.get("handwritten_loop_simulate"),
                          "details": r})
        for r in erows:
            cases.append({"system": "engine", "n": r["cylinders"], "build_s": r["build"],
                          "simulate_s": r["simulate"],
                          "handwritten_simulate_s": r["handwritten_simulate"],
                          "scipy_simulate_s": r["scipy_simulate"],
                          "handwritten_two_way_simulate_s": None,
                          "handwritten_loop_simulate_s": None, "details": r})
        with open(args.json, "w") as fh:
            json.dump({"cases": cases, "build_exponent": slope,
                       "build_exponent_one_way": oslope, "first_run": frows}, fh, indent=1)
    return lrows, erows, slope


if __name__ == "__main__":
    main()
