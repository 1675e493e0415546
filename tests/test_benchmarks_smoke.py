"""The benchmark systems build, and benchtwin, hand-written CasADi and scipy agree on them.

Agreement, not timing: the same equations integrated by three codes must end
in the same state to within what their tolerances allow.
"""

import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))

import handwritten  # noqa: E402
import handwritten_two_way  # noqa: E402
import ladder  # noqa: E402
import scipy_rhs  # noqa: E402

import benchtwin as bt  # noqa: E402

RTOL = ATOL = 1e-8


def test_ladder_builds_with_the_documented_size():
    s = ladder.cooling_ladder(3)
    assert len(s.children) == ladder.ladder_components(3)
    assert ladder.branches_for(ladder.ladder_components(7)) == 7


def test_ladder_final_state_agrees_across_benchtwin_casadi_and_scipy():
    n = 10
    grid = np.linspace(0.0, 300.0, 31)
    res = bt.simulate(ladder.cooling_ladder(n), 300.0, t=grid, inputs=ladder.LADDER_INPUTS,
                      rtol=RTOL, atol=ATOL)
    hw = handwritten.LadderDAE(n)
    ref = hw.final(hw.simulate(grid, ladder.LADDER_INPUTS, RTOL, ATOL))
    sp = scipy_rhs.LadderRHS(n, ladder.LADDER_INPUTS)
    fin = sp.final(sp.simulate(grid, RTOL, ATOL))
    # the coolant warms by several kelvin, so agreement is not trivial
    assert ref["jacket.T"] - ladder.T0 > 3.0
    # temperatures near 300 K at rtol 1e-8: a few 1e-6 K of integration error each;
    # the smooth upwinding of the components differs by ~1e-10 of a flow
    for path, value in ref.items():
        assert abs(res.final(path) - value) < 1e-4, path
        assert abs(fin[path] - value) < 1e-3, path  # scipy's BDF error control is looser


def test_two_way_scipy_rhs_is_the_two_way_floor_at_random_states():
    """scipy's two-way ladder (the baseline of the two-way rows) has the two-way floor's
    right-hand side: at seeded random states (every junction mixing different streams;
    at 299 components the far branches starved) the same temperature derivatives to
    rounding (measured 1e-14 of the largest or less; a regularization width off by 10x
    shows at 1e-9 to 1e-7); the Jacobian sparsity BDF is given holds every entry a
    finite-difference Jacobian finds."""
    inputs = ladder.LADDER_INPUTS
    for n in (5, 12, ladder.branches_for(299)):
        floor = handwritten_two_way.LadderTwoWayDAE(n)
        for seed in (6, 7):
            x = ladder.T0 + np.random.default_rng(seed).uniform(0.0, 15.0, floor.nx)
            ref, z, left = scipy_rhs.two_way_floor_rhs(floor, x, inputs)
            assert left < 1e-10  # Pa and K: solved to the rounding of 1.5e5 Pa sums
            sp = scipy_rhs.LadderTwoWayRHS(n, inputs)
            got = sp.rhs(0.0, x)
            assert np.max(np.abs(ref)) > 1.0  # K/s: far from rest
            np.testing.assert_allclose(sp.s, z[:n + 1], rtol=1e-12)  # the header flows
            assert np.max(np.abs(got - ref)) < 1e-12 * np.max(np.abs(ref)), (n, seed)
    sp = scipy_rhs.LadderTwoWayRHS(5, inputs)
    x = ladder.T0 + np.random.default_rng(1).uniform(0.0, 15.0, sp.nx)
    f0, h = sp.rhs(0.0, x), 1e-3
    jac = np.array([(sp.rhs(0.0, x + h * e) - f0) / h for e in np.eye(sp.nx)]).T
    assert np.all(jac[~sp.sparsity.toarray()] == 0.0)


def test_two_way_scipy_final_states_agree_with_the_two_way_floor():
    n, rtol = 5, 1e-8
    grid = np.linspace(0.0, 300.0, 31)
    floor = handwritten_two_way.LadderTwoWayDAE(n)
    ref = floor.final(floor.simulate(grid, ladder.LADDER_INPUTS, rtol, rtol))
    sp = scipy_rhs.LadderTwoWayRHS(n, ladder.LADDER_INPUTS)
    fin = sp.final(sp.simulate(grid, rtol, rtol))
    assert ref["jacket.T"] - ladder.T0 > 3.0
    assert max(abs(fin[k] - v) for k, v in ref.items()) < 1e-4  # K: integration error


def test_engine_speed_agrees_across_benchtwin_casadi_and_scipy():
    n_cyl, t_end = 4, 0.05
    grid = np.linspace(0.0, t_end, 201)
    res = bt.simulate(ladder.engine(n_cyl), t_end, t=grid, inputs={"g": 0.6}, rtol=RTOL,
                      atol=ATOL)
    w_hw = handwritten.EngineODE(n_cyl).simulate(grid, 0.6, RTOL, ATOL)[0]
    w_sp = scipy_rhs.EngineRHS(n_cyl, 0.6).simulate(grid, RTOL, ATOL)[0]
    assert abs(res["crankshaft.w"][-1] - ladder.ENGINE["w_start"]) > 0.05  # it does change
    np.testing.assert_allclose(res["crankshaft.w"][1:], w_hw, rtol=1e-5)
    np.testing.assert_allclose(w_sp[1:], w_hw, rtol=1e-4)  # solve_ivp includes t = 0


def test_ladder_with_starved_far_branches_agrees_at_999_components():
    """At 999 components the header losses starve the far radiator branches (flows of
    1e-13 kg/s); the hand-written DAE mixes the return header in enthalpy flows, so it
    integrates the whole warm-up there, and benchtwin ends in the same state wherever
    coolant flows."""
    n, rtol, t_end = ladder.branches_for(999), 1e-6, 600.0
    grid = np.linspace(0.0, t_end, 61)
    hw = handwritten.LadderDAE(n)
    r = hw.z0[n:2 * n]  # branch flows of the network solved at the start (kg/s)
    assert r[-1] < 1e-9 * r[0]  # the regime that broke the temperature form of the mixing
    ref = hw.final(hw.simulate(grid, ladder.LADDER_INPUTS, rtol, rtol))
    res = bt.simulate(ladder.cooling_ladder(n), t_end, t=grid, inputs=ladder.LADDER_INPUTS,
                      rtol=rtol, atol=rtol)
    rise = ref["jacket.T"] - ladder.T0
    assert rise > 5.0
    # both codes hold the local error to rtol T = 3e-4 K a step; over this smooth warm-up
    # their global errors stay well below it
    worst = max(abs(res.final(k) - ref[k]) for k in hw.flowing(ref))
    assert worst < 1e-4, worst
    # a starved radiator stays at the air temperature, up to what the regularized
    # heat-exchanger capacity (cp eps) can draw from it over the run in the hand-written
    # form, whose advection is not regularized: eps rise t / (rho V)
    md, V = ladder.LADDER["medium"], ladder.LADDER["rad"]["V"]
    drift = handwritten.EPS_M * rise * t_end / (md.rho0 * V)
    for i in range(n):
        if r[i] < 1e-9:
            assert abs(ref[f"rad{i}.T"] - ladder.T0) < 1.5 * drift
            assert abs(res.final(f"rad{i}.T") - ladder.T0) < 1.5 * drift


def test_starved_ladder_integrates_at_tight_tolerance():
    """500 components at rtol 1e-8: the far branches carry ~1e-8 kg/s, set by pressure
    differences near the pressures' rounding. A stream-mixing switch narrower than that
    noise made the stagnant enthalpies jump between Newton iterations (IDA_CONV_FAIL some
    seconds in); the run must finish and warm the coolant."""
    n = 120
    res = bt.simulate(ladder.cooling_ladder(n), 600.0, t=np.linspace(0.0, 600.0, 31),
                      inputs=ladder.LADDER_INPUTS, rtol=1e-8, atol=1e-8)
    assert min(res.final(f"rad{i}.m_flow") for i in range(n)) < 1e-6  # starved branches
    assert res.final("jacket.T") - ladder.T0 > 5.0


def test_one_way_ladder_matches_the_hand_written_model_on_every_state():
    """With allow_flow_reversal=False benchtwin's ladder is the hand-written model's
    physics (exact upwinding): it must end in the same state everywhere, starved
    radiators included, at 299 components and at rtol 1e-8, with no bound warning."""
    import warnings

    from benchtwin.errors import BoundWarning
    n, rtol, t_end = ladder.branches_for(299), 1e-8, 600.0
    grid = np.linspace(0.0, t_end, 31)
    hw = handwritten.LadderDAE(n)
    ref = hw.final(hw.simulate(grid, ladder.LADDER_INPUTS, rtol, rtol))
    with warnings.catch_warnings():
        warnings.simplefilter("error", BoundWarning)
        res = bt.simulate(ladder.cooling_ladder(n, allow_flow_reversal=False), t_end, t=grid,
                          inputs=ladder.LADDER_INPUTS, rtol=rtol, atol=rtol)
    assert ref["jacket.T"] - ladder.T0 > 5.0
    assert min(res.final(f"rad{i}.m_flow") for i in range(n)) < 1e-6  # starved branches
    worst = max(abs(res.final(k) - ref[k]) for k in ref)
    assert worst < 1e-5, worst


def test_one_way_ladder_integrates_at_rtol_1e_10():
    """IDAS's own consistency pass fails on this network at rtol 1e-10 (no smaller
    residual than its rounding), although initialization has solved the algebraic
    equations: the span then starts from them as they are, and ends where the
    hand-written model does."""
    n, rtol = ladder.branches_for(299), 1e-10
    grid = np.linspace(0.0, 600.0, 31)
    hw = handwritten.LadderDAE(n)
    ref = hw.final(hw.simulate(grid, ladder.LADDER_INPUTS, rtol, rtol))
    res = bt.simulate(ladder.cooling_ladder(n, allow_flow_reversal=False), 600.0, t=grid,
                      inputs=ladder.LADDER_INPUTS, rtol=rtol, atol=rtol)
    assert ref["jacket.T"] - ladder.T0 > 5.0
    worst = max(abs(res.final(k) - ref[k]) for k in ref)
    assert worst < 1e-5, worst


def test_side_by_side_tool_sets_each_value_and_restores_the_constant():
    import importlib

    import ab
    structure_module = importlib.import_module("benchtwin.solver.structure")
    before = structure_module.MAX_FILL
    rows = ab.compare("benchtwin.solver.structure.MAX_FILL", [4, 1], components=47,
                      repeats=1)
    assert structure_module.MAX_FILL == before
    (_, t4, _, d4, nz4), (_, t1, _, d1, nz1) = rows
    assert t4 > 0 and t1 > 0 and d4 == 0.0
    # each system was built with its value: a fill cap of 1 keeps more unknowns algebraic
    assert nz1 > nz4
    assert d1 < 1e-3  # K: the same physics, integrated at rtol 1e-6


def test_side_by_side_tool_in_fresh_processes_builds_each_value_there():
    import ab
    rows, per_process = ab.compare_in_processes(
        "benchtwin.solver.structure.MAX_FILL", ["4", "1"], 2,
        ["--components", "47", "--repeats", "1"])
    assert [len(per_process[v]) for v in ("4", "1")] == [2, 2]
    (v4, t4, (steps4, _), d4, nz4), (v1, t1, _, d1, nz1) = rows
    assert (v4, v1) == (4, 1) and t4 > 0 and t1 > 0 and steps4 > 0 and d4 == 0.0
    assert nz1 > nz4 and d1 < 1e-3  # built with its own value in its own process


def test_side_by_side_build_tool_builds_each_value_in_its_own_process(capsys):
    import ab
    path = "benchtwin.solver.structure.MAX_FILL"
    results = ab.compare_builds(path, ["4", "1"], 1, components=47)
    (four,), (one,) = results["4"], results["1"]
    stages = ("construct", "flatten", "structure", "functions", "integrator")
    for r in (four, one):
        assert all(r["times"][s] > 0 for s in stages)
        assert abs(r["times"]["build"] - sum(r["times"][s] for s in stages)) < 1e-9
        assert r["passes"]["aliases"] > 0
    # each process built with its own value: a fill cap of 1 keeps more unknowns algebraic
    assert four["size"][0] == one["size"][0] and one["size"][1] > four["size"][1]
    ab.print_builds(path, ["4", "1"], results, 47, False)
    out = capsys.readouterr().out
    assert "(1.000x)" in out and "passes: references" in out and " aliases " in out


def test_side_by_side_build_tool_takes_source_trees(tmp_path):
    import ab
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    results = ab.compare_builds(ab.TREE, [root], 1, components=47)
    (run,), = results.values()
    # the child imported the tree it was given, and built the ladder from it
    assert os.path.realpath(run["package"]) == os.path.realpath(root)
    assert run["times"]["build"] > 0 and run["size"][0] == 24
    with pytest.raises(SystemExit, match="not a benchtwin source tree"):
        ab.child_environment(ab.TREE, str(tmp_path))
    with pytest.raises(SystemExit, match="its own processes"):
        ab.main([ab.TREE, root, root])


def test_step_count_tool_restores_the_constant_and_counts_the_floor():
    import importlib

    import ladder_steps
    compile_module = importlib.import_module("benchtwin.solver.compile")
    before = compile_module.SUPPRESS_ALGEBRAIC
    rows = ladder_steps.step_counts("benchtwin.solver.compile.SUPPRESS_ALGEBRAIC",
                                    [True, False], components=47, rtols=(1e-6, 1e-8))
    assert compile_module.SUPPRESS_ALGEBRAIC == before
    for row in rows.values():
        assert len(row) == 3 and all(steps > 10 and calls >= steps for steps, calls in row)
    # a tighter tolerance takes more steps, in every model
    assert all(a[0] < b[0] for a, b in zip(rows[1e-6], rows[1e-8]))


def test_step_count_tool_times_each_run_beside_the_floor(capsys):
    import ladder_steps
    rows = ladder_steps.step_counts("benchtwin.solver.structure.LINEAR_FORMS", [True],
                                    components=47, rtols=(1e-6,), repeats=2)
    (ours, floor), = rows.values()
    assert len(ours) == len(floor) == 3 and ours[2] > 0 and floor[2] > 0
    ladder_steps.main(["benchtwin.solver.structure.LINEAR_FORMS", "True", "--components", "47",
                       "--rtols", "1e-6,2e-6", "--time", "1"])
    assert "geometric mean of the time ratios to the floor" in capsys.readouterr().out


def test_tolerance_averaged_ratio_is_the_geometric_mean_over_the_tolerances(monkeypatch):
    import run

    calls = []

    class Model:
        def __init__(self, name, seconds):
            self.name, self.seconds = name, seconds

        def simulate(self, *args, **kw):
            rtol = kw.get("rtol", args[2] if len(args) > 2 else None)
            calls.append((self.name, rtol))
            return self.seconds(rtol)

    # median_time reports what the run "took": the model's own figure for its rtol
    monkeypatch.setattr(run, "median_time", lambda f, k: f())
    floor = Model("floor", lambda rtol: 2.0)
    steady = Model("steady", lambda rtol: 1.0)
    swinging = Model("swinging", lambda rtol: 4.0 if rtol == 1e-6 else 2.0)
    a, b = run.tolerance_averaged([steady, swinging], floor, np.linspace(0, 1, 3))
    assert abs(a - 0.5) < 1e-12
    # one of five tolerances at twice the floor, the rest at it: 2 ** (1/5)
    assert abs(b - 2.0 ** 0.2) < 1e-12
    # every model ran at every tolerance, once to make its integrators and once timed
    for name in ("floor", "steady", "swinging"):
        assert sorted(r for n, r in calls if n == name) == sorted(2 * list(run.AVERAGE_RTOLS))


def test_side_by_side_tools_build_with_tunable():
    import ab
    import ladder_steps

    sims = ab.ladder_systems("benchtwin.solver.structure.MAX_FILL", [4], 47,
                             tunable=ab.parse_tunable("rad0.UA,pump.H0"))
    info = sims[0].c.info
    kept = {info.p_paths[k] for k in range(info.n_parameters) if k not in info.evaluated}
    assert kept == {"rad0.UA", "pump.H0"}
    assert ab.parse_tunable(None) is None and ab.parse_tunable("") == []
    rows = ladder_steps.step_counts("benchtwin.solver.structure.MAX_FILL", [4], components=47,
                                    rtols=(1e-6,), tunable=["rad0.UA"])
    (ours, floor), = rows.values()
    assert ours[0] > 10 and floor[0] > 10


def test_first_run_children_report_their_stages_and_agree_on_the_final_state():
    import first_run
    reports = {tool: first_run.run_child(first_run.CHILDREN[("ladder 47", tool)])
               for tool in ("benchtwin", "hand-written CasADi")}
    for report, wall in reports.values():
        assert set(report) >= {"imports", "build", "simulate"}
        assert all(report[k] > 0 for k in ("imports", "build", "simulate"))
        # the child's own stages happen inside the process the parent timed
        assert report["imports"] + report["build"] + report["simulate"] < wall
    bt_T = reports["benchtwin"][0]["final_T_jacket"]
    hw_T = reports["hand-written CasADi"][0]["final_T_jacket"]
    assert bt_T - ladder.T0 > 3.0  # the jacket warms: agreement is not trivial
    assert abs(bt_T - hw_T) < 1e-4  # rtol 1e-6 on both


def test_floor_build_tool_leaves_the_merge_in_place_and_unmerged_floor_agrees(capsys,
                                                                            monkeypatch):
    import casadi as ca

    import floor_build
    n = ladder.branches_for(47)
    merged, _, t_cse, _ = floor_build.build(n, True)
    plain, _, t_none, _ = floor_build.build(n, False)
    assert handwritten_two_way.ca.cse is ca.cse  # restored
    assert t_cse > 0 and t_none < t_cse
    # the same DAE either way: equal residuals at a random point, fewer operations merged
    rng = np.random.default_rng(3)
    d1, d2 = merged.dae, plain.dae
    f1 = ca.Function("f1", [d1["x"], d1["z"], d1["p"]], [ca.vertcat(d1["ode"], d1["alg"])])
    f2 = ca.Function("f2", [d2["x"], d2["z"], d2["p"]], [ca.vertcat(d2["ode"], d2["alg"])])
    x = 300 + rng.random(merged.nx)
    z = np.concatenate([0.5 + rng.random(n + 1), 300 + rng.random(merged.nz - n - 1)])
    p = [4e4, 3000.0, 1.0]
    assert np.allclose(np.array(f1(x, z, p)), np.array(f2(x, z, p)), rtol=1e-12, atol=1e-9)
    assert f1.n_instructions() < f2.n_instructions()
    monkeypatch.setattr(sys, "argv", ["floor_build.py", "47", "--repeats", "1"])
    floor_build.main()
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 4 and out[2].split()[:2] == ["47", "yes"] and out[3].split()[1] == "no"
