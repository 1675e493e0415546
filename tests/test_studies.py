"""Studies: same answers in-process, in a pool and on Dask; resume; failures recorded."""

import subprocess
import sys
import textwrap
import time

import numpy as np
import pandas as pd
import pytest

from benchtwin.examples import thermal_rc
from benchtwin.studies import Study, grid, latin_hypercube, random_draws


def analytic_final(G, C, t_end=5.0):
    return 300.0 + 100.0 * np.exp(-t_end * G / C)


def rc_study(cases, system=None, **kw):
    return Study(system or thermal_rc.build(), cases, t_end=5.0, dt=0.5, rtol=1e-10,
                 atol=1e-10, metrics={"T_end": "mass.T", "Q_max": _q_max}, **kw)


def _q_max(res):
    return float(np.max(res["wall.Q_flow"]))


def test_case_generators_are_seeded_and_stratified():
    a = latin_hypercube(50, 3, **{"wall.G": (1.0, 3.0)})
    b = latin_hypercube(50, 3, **{"wall.G": (1.0, 3.0)})
    assert a.equals(b)
    counts = np.histogram(a["wall.G"], bins=10, range=(1, 3))[0]
    assert np.all(counts == 5)  # one draw per stratum of width 2/50, five per tenth
    g = grid(**{"wall.G": [1, 2, 3], "mass.C": [5, 10]})
    assert len(g) == 6
    r = random_draws(1000, 7, **{"wall.G": ("normal", 2.0, 0.1)})
    assert abs(r["wall.G"].mean() - 2.0) < 0.01 and abs(r["wall.G"].std() - 0.1) < 0.01


def test_inline_and_process_pool_agree_with_closed_form():
    cases = random_draws(12, 11, **{"wall.G": ("uniform", 1.0, 3.0), "mass.C": ("normal", 10, 1)})
    inline = rc_study(cases).run(executor="inline", progress=False)
    pooled = rc_study(cases).run(executor="process", workers=2, progress=False)
    assert (inline["status"] == "ok").all()
    expected = analytic_final(cases["wall.G"], cases["mass.C"])
    assert np.allclose(inline["T_end"], expected, atol=1e-6)
    pd.testing.assert_series_equal(inline["T_end"], pooled["T_end"], check_exact=True)
    # the wall carries its largest heat flow at t = 0: G (400 K - 300 K)
    assert np.allclose(inline["Q_max"], cases["wall.G"] * 100.0)


def test_a_study_evaluates_what_its_cases_do_not_vary():
    cases = random_draws(4, 5, **{"wall.G": ("uniform", 1.0, 3.0)})
    system = thermal_rc.build()
    evaluated, every = rc_study(cases, system), rc_study(cases, system, evaluate=False)
    info = evaluated.compiled.info
    kept = [info.p_paths[k] for k in range(info.n_parameters) if k not in info.evaluated]
    assert kept == ["wall.G"] and "mass.C" in info.p_paths  # mass.C is evaluated
    assert not every.compiled.info.evaluated
    a = evaluated.run(executor="inline", progress=False)
    b = every.run(executor="inline", progress=False)
    assert np.allclose(a["T_end"], b["T_end"], rtol=0, atol=1e-9)
    assert np.allclose(a["T_end"], analytic_final(cases["wall.G"], 10.0), atol=1e-6)
    # one structural analysis served both builds
    assert evaluated.compiled.sdae is every.compiled.sdae


def test_dask_local_cluster_gives_the_same_results():
    distributed = pytest.importorskip("dask.distributed")
    cases = grid(**{"wall.G": [1.0, 2.0, 4.0]})
    inline = rc_study(cases).run(executor="inline", progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0", scheduler_port=0) as cluster, \
            distributed.Client(cluster) as client:
        on_dask = rc_study(cases).run(executor=client.get_executor(), progress=False)
    pd.testing.assert_series_equal(inline["T_end"], on_dask["T_end"], check_exact=True)


def test_failed_case_is_recorded_and_others_finish(tmp_path):
    cases = pd.DataFrame({"wall.G": [2.0, -1.0, 3.0]})
    res = rc_study(cases, directory=tmp_path).run(executor="inline", progress=False)
    assert list(res["status"]) == ["ok", "error", "ok"]
    assert "wall: G must be in" in res.loc[1, "error"]
    assert res.loc[2, "T_end"] == pytest.approx(analytic_final(3.0, 10.0), abs=1e-6)


def test_killed_study_resumes_without_redoing_finished_cases(tmp_path):
    script = tmp_path / "run.py"
    script.write_text(textwrap.dedent(f"""
        import time
        from benchtwin.examples import thermal_rc
        from benchtwin.studies import Study, grid
        import benchtwin.studies.worker as w
        original = w.run_case
        def slow(*a, **k):
            time.sleep(0.3)
            return original(*a, **k)
        import benchtwin.studies.study as s
        s.run_case = slow
        cases = grid(**{{"wall.G": [1.0 + 0.1 * i for i in range(30)]}})
        Study(thermal_rc.build(), cases, t_end=5.0, dt=0.5, metrics={{"T_end": "mass.T"}},
              directory={str(tmp_path / 'store')!r}).run(executor="inline", progress=False)
    """))
    proc = subprocess.Popen([sys.executable, str(script)])
    store = tmp_path / "store"
    deadline = time.time() + 60
    while time.time() < deadline and len(list(store.glob("case_*.parquet"))) < 5:
        time.sleep(0.1)
    proc.kill()
    proc.wait()
    finished = {p.name: p.stat().st_mtime_ns for p in store.glob("case_*.parquet")}
    assert 5 <= len(finished) < 30
    # whatever the kill interrupted, every result file is whole (renamed into place)
    for p in store.glob("case_*.parquet"):
        assert pd.read_parquet(p)["status"].iloc[0] == "ok"
    cases = grid(**{"wall.G": [1.0 + 0.1 * i for i in range(30)]})
    study = Study(thermal_rc.build(), cases, t_end=5.0, dt=0.5, metrics={"T_end": "mass.T"},
                  directory=store)
    assert len(study._todo(False)) == 30 - len(finished)
    res = study.run(executor="inline", progress=False)
    assert len(res) == 30 and (res["status"] == "ok").all()
    for name, mtime in finished.items():
        assert (store / name).stat().st_mtime_ns == mtime  # kept, not redone
    assert np.allclose(res["T_end"], analytic_final(cases["wall.G"], 10.0), atol=1e-5)


@pytest.mark.slow
def test_cooling_loop_monte_carlo_same_everywhere():
    """200 cases with tolerances on radiator UA, pump head and heat input."""
    distributed = pytest.importorskip("dask.distributed")
    from benchtwin import Table
    from benchtwin.examples import cooling_loop
    from benchtwin.studies import ScaledInputs
    ref = cooling_loop.reference()
    t = ref["time_s"].to_numpy()[::10]
    base = {name: Table(ref["time_s"].to_numpy(), ref[col].to_numpy(), "zoh")
            for name, col in cooling_loop.INPUTS.items()}
    cases = random_draws(200, 2026, **{"radiator.UA": ("normal", 1800.0, 90.0),
                                       "pump.H0": ("normal", 14.0, 0.5),
                                       "heat_scale": ("normal", 1.0, 0.03)})
    system = cooling_loop.build()
    metrics = {"T_engine_end": "jacket.T", "T_block_end": "jacket.T_block", "Q_end": "pump.V_flow"}

    def study():
        return Study(system, cases, t_end=float(t[-1]), t=t,
                     inputs=ScaledInputs(base, {"heat": "heat_scale"}), metrics=metrics,
                     rtol=1e-8, atol=1e-8)

    inline = study().run(executor="inline", progress=False)
    pooled = study().run(executor="process", workers=2, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0", scheduler_port=0) as cluster, \
            distributed.Client(cluster) as client:
        on_dask = study().run(executor=client.get_executor(), progress=False)
    assert (inline["status"] == "ok").all() and len(inline) == 200
    for col in metrics:
        np.testing.assert_array_equal(inline[col], pooled[col])
        np.testing.assert_array_equal(inline[col], on_dask[col])
    # physics: more heat -> hotter engine; larger radiator -> cooler (rank correlations)
    assert inline["T_engine_end"].corr(inline["heat_scale"], method="spearman") > 0.5
    assert inline["T_engine_end"].corr(inline["radiator.UA"], method="spearman") < -0.1
    # flow depends on pump head only: Q^2 (kH + K_loop / (rho g)) = H0 (n/n0)^2
    assert inline["Q_end"].corr(inline["pump.H0"], method="spearman") > 0.99


@pytest.mark.parametrize("kw, words", [
    # each would have failed every case alike, reported only in the results table
    ({"cases": grid(**{"wall.Gx": [1.0, 2.0]})},
     "case column 'wall.Gx' is neither a parameter nor an input of the system; did you mean "
     "wall.G"),
    ({"metrics": {"T": "mass.Tx"}}, "metric 'T': no variable 'mass.Tx' in the system's results; "
                                    "did you mean mass.T"),
    ({"signals": ["mass.Tx"]}, "signal: no variable 'mass.Tx'"),
    ({"inputs": {"heater.Q": 5.0}}, "inputs: no input named 'heater.Q'; the system's inputs "
                                    "are none"),
    ({"t_end": None}, "t_end must be numbers of seconds"),
    ({"dt": 0.0}, "dt must be a positive number"),
    ({"cases": pd.DataFrame({"wall.G": [1.0, "fast"]})}, "case 1: wall.G is 'fast', not a number"),
])
def test_a_study_that_would_fail_every_case_is_refused_before_it_runs(kw, words):
    from benchtwin.errors import InputError
    args = {"cases": grid(**{"wall.G": [1.0, 2.0]}), "t_end": 5.0, "dt": 0.5,
            "metrics": {"T": "mass.T"}, **kw}
    with pytest.raises(InputError, match=words.replace("(", r"\(").replace(")", r"\)")):
        Study(thermal_rc.build(), **args)


def test_an_inputs_function_may_read_columns_that_are_not_parameters():
    # the column is a scale the function turns into an input's value
    from benchtwin.studies import table
    study = Study(thermal_rc.build(), table([{"wall.G": 2.0, "anything": 1.0}]), t_end=5.0,
                  dt=0.5, inputs=_no_inputs, metrics={"T": "mass.T"})
    assert study.run("inline", progress=False)["status"].tolist() == ["ok"]


def _no_inputs(values):
    return {}


def test_case_values_that_are_not_numbers_are_named():
    from benchtwin.errors import InputError
    with pytest.raises(InputError, match="the values of wall.G must be numbers, got a"):
        grid(**{"wall.G": ["a"]})
    with pytest.raises(InputError, match="standard deviation of wall.G cannot be negative"):
        random_draws(3, 1, **{"wall.G": ("normal", 1.0, -1.0)})
    with pytest.raises(InputError, match="high > low"):
        latin_hypercube(3, 1, **{"wall.G": (2.0, 1.0)})
