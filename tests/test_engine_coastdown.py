"""Coast-down benchmark (README section 2) and run-downs that end at rest."""

import math
import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import benchtwin as bt
from benchtwin.examples import engine_coastdown as ex
from benchtwin.library.control import Ramp
from benchtwin.library.engine.friction import W_STOP

RTOL = 1e-10  # integrator tolerance used below; 1e-7 relative is a wide margin over it


def shared():
    env = os.environ.get("BENCHTWIN_SHARED")
    if env:
        p = Path(env)
        return p / "benchmarks" if (p / "benchmarks").is_dir() else p
    return Path(__file__).resolve().parents[2] / "shared" / "benchmarks"


@pytest.fixture(scope="module")
def reference():
    path = shared() / "engine_coastdown_nominal.csv"
    if not path.is_file():
        pytest.skip(f"benchmark CSV not found at {path}")
    return pd.read_csv(path)


def test_reproduces_the_reference_csv_at_every_row(reference):
    res = ex.run(reference)
    out = ex.table(res)
    assert list(out.columns) == ["time_s", "omega_rad_s"]
    assert len(out) == len(reference)
    assert np.array_equal(out.time_s.to_numpy(), reference.time_s.to_numpy())
    rel = np.abs(out.omega_rad_s.to_numpy() / reference.omega_rad_s.to_numpy() - 1.0)
    assert rel.max() < 1e-4, (rel.max(), int(rel.argmax()))


def test_viscous_run_down_is_exponential_for_other_parameters_without_rebuild():
    system = ex.build()
    for b, J in ((0.02, 0.25), (0.035, 0.3)):
        res = bt.simulate(system, 30.0, dt=0.1, rtol=RTOL, atol=1e-8,
                          params={"friction.b": b, "crankshaft.J": J})
        exact = ex.analytic(res.t, b=b, J_=J)
        assert np.max(np.abs(res["crankshaft.w"] / exact - 1)) < 1e-7
        # the brake is absent and the feed is zero: friction takes all the kinetic energy
        assert np.max(np.abs(res["engine.tau"])) == 0.0
    with pytest.raises(bt.errors.InputError, match="friction.bb"):
        ex.build(**{"friction.bb": 1.0})
    with pytest.raises(bt.errors.ParameterRangeError, match="b must be in"):
        ex.build(friction__b=-1.0)


def test_measured_run_down_that_ends_early_is_simulated_as_far(reference):
    short = reference[reference.time_s <= 12.5]
    res = ex.run(short)
    assert res.t[-1] == pytest.approx(12.5)
    assert len(res.t) == len(short)


def test_coulomb_run_down_stops_at_the_closed_form_time_and_stays_at_rest():
    tau_c, b, J, w0 = ex.TAU_C, ex.B, ex.J, ex.OMEGA0
    res = ex.run(system=ex.build(friction="coulomb"))
    stops = [te for te, _, label in res.events if label.startswith("stop")]
    assert len(stops) == 1
    # the flange locks once |w| < W_STOP, i.e. J W_STOP / (tau_c + b W_STOP) early
    t_stop = ex.coulomb_stop_time()
    assert stops[0] == pytest.approx(t_stop - J * W_STOP / tau_c, abs=1e-7)
    w = res["crankshaft.w"]
    before = res.t < stops[0]
    exact = (w0 + tau_c / b) * np.exp(-b * res.t[before] / J) - tau_c / b
    assert np.max(np.abs(w[before] - exact)) < 1e-6
    assert np.all(w[~before] == 0.0)  # re-initialized to rest, held by static friction
    assert np.all(res["friction.locked"][~before] == 1.0)


def test_static_friction_holds_a_small_torque_and_reports_it():
    # feed worth 1.59 N m < tau_c = 5 N m: the shaft stops and stays stopped
    g = 0.01
    tau_e = g * ex.P_ME * ex.V_D / (4 * math.pi)
    system = ex.build(friction="coulomb", **{"throttle.k": g})
    res = ex.run(system=system)
    tau_c, b, J, w0 = ex.TAU_C, ex.B, ex.J, ex.OMEGA0
    net = tau_c - tau_e
    t_stop = J / b * math.log((net + b * w0) / net)
    stops = [te for te, _, label in res.events if label.startswith("stop")]
    assert stops[0] == pytest.approx(t_stop, abs=J * W_STOP / net + 1e-7)
    after = res.t > stops[0]
    assert np.all(res["crankshaft.w"][after] == 0.0)
    # the friction torque is now whatever holds the engine's (positive) torque
    assert np.allclose(res["friction.tau"][after], tau_e, rtol=1e-9)


def test_breakaway_when_the_driving_torque_exceeds_static_friction():
    s = bt.Component("start")
    from benchtwin.library.engine import CoulombFriction, Crankshaft, SimplifiedEngine
    s.crankshaft = Crankshaft("crankshaft", J=ex.J, w_start=0.0)
    s.engine = SimplifiedEngine("engine", V_d=ex.V_D, p_me=ex.P_ME)
    s.friction = CoulombFriction("friction", tau_c=ex.TAU_C, b=ex.B, locked_start=True)
    s.throttle = Ramp("throttle", height=0.1, duration=2.0, start_time=1.0)
    bt.connect(s.engine.flange, s.crankshaft.flange_a)
    bt.connect(s.friction.flange, s.crankshaft.flange_b)
    bt.connect(s.throttle.y, s.engine.g)
    res = bt.simulate(s, 4.0, dt=0.01, rtol=RTOL, atol=1e-9)
    k_tau = ex.P_ME * ex.V_D / (4 * math.pi)  # N m per unit feed
    # the ramp g = 0.05 (t - 1) reaches the breakaway torque tau_c at this time
    t_break = 1.0 + ex.TAU_C / (0.05 * k_tau)
    slips = [te for te, _, label in res.events if label.startswith("breakaway")]
    assert len(slips) == 1 and slips[0] == pytest.approx(t_break, abs=1e-7)
    w = res["crankshaft.w"]
    assert np.all(w[res.t < t_break] == 0.0)
    assert np.all(w[res.t > t_break + 0.01] > 0.0)
    # just after breakaway: J dw/dt = 0.05 k_tau (t - 1) - tau_c - b w, w small
    i = np.searchsorted(res.t, t_break + 0.2)
    dt = res.t[i] - t_break
    w_approx = 0.05 * k_tau * dt ** 2 / (2 * ex.J)  # leading order, b w negligible
    assert w[i] == pytest.approx(w_approx, rel=2e-2)


def test_stribeck_run_down_follows_the_viscous_one_until_mixed_friction_stops_it():
    visc = ex.run()
    strib = ex.run(system=ex.build(friction="stribeck"))
    stops = [te for te, _, label in strib.events if label.startswith("stop")]
    assert len(stops) == 1 and stops[0] < ex.T_END
    fast = visc["crankshaft.w"] > 100.0  # Hersey number >> transition: hydrodynamic
    assert np.max(np.abs(strib["crankshaft.w"][fast] / visc["crankshaft.w"][fast] - 1)) < 1e-6
    assert np.all(strib["crankshaft.w"][strib.t > stops[0]] == 0.0)
    # a worn pair (gap 5 -> 10 um) has less viscous friction at speed...
    worn = bt.simulate(ex.build(friction="stribeck"), 20.0, dt=0.05, rtol=RTOL, atol=1e-8,
                       params={"friction.wear": ex.H0})
    i = np.searchsorted(worn.t, 10.0)
    assert worn["crankshaft.w"][i] > strib["crankshaft.w"][i]
    assert worn["crankshaft.w"][i] == pytest.approx(ex.analytic(10.0, b=ex.B / 2), rel=1e-6)
