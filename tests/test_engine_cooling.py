"""Bench experiment (4): four-cylinder engine on the cooling loop (examples/engine_cooling.py).

The crank-angle window (1.4 s, about 55 cycles) and the cycle-averaged
warm-up are each run once per module. Tolerances come from the run's
integrator tolerance (``engine_cooling.RTOL``) or, for the affinity law,
from the regularization of the quadratic losses (``affinity_tolerance``).
"""

import math

import numpy as np
import pytest

import benchtwin as bt
from benchtwin.errors import ModelDefinitionError
from benchtwin.examples import engine_cooling as ec
from benchtwin.library.engine import cylinder_phases
from benchtwin.library.engine.coupling import FuelHeatRejection
from benchtwin.library.mechanical import ConstantSpeed
from benchtwin.library.thermal import FixedTemperature


@pytest.fixture(scope="module")
def window():
    return ec.run(crank_angle=True)


@pytest.fixture(scope="module")
def warmup():
    return ec.run(crank_angle=False)


# -- the coupling component ---------------------------------------------------------------

def test_fuel_heat_rejection_gives_the_coolant_share_of_each_cycle():
    s = bt.Component("heat_bench")
    s.heat = FuelHeatRejection("heat", n_cylinders=4, W_cycle=400.0, eta_i=0.35, x_coolant=0.28)
    s.shaft = ConstantSpeed("shaft", w_fixed=2000 * math.pi / 30)
    s.block = FixedTemperature("block", T=360.0)
    bt.connect(s.heat.flange, s.shaft.flange)
    bt.connect(s.heat.heat_port, s.block.port)
    cycle = 4 * math.pi / (2000 * math.pi / 30)
    res = bt.simulate(s, cycle, dt=cycle / 10, inputs={"heat.g": 0.7})
    # per cycle: n g W / eta of fuel energy, x of it into the block; no torque on the shaft
    assert res["heat.Q_flow"][-1] * cycle == pytest.approx(0.28 * 4 * 0.7 * 400.0 / 0.35,
                                                            rel=1e-12)
    assert res["heat.heat_port.Q_flow"][-1] == -res["heat.Q_flow"][-1]
    assert np.all(res["heat.flange.tau"] == 0.0)


@pytest.mark.parametrize("kw, match", [(dict(strokes=3), "strokes"),
                                       (dict(n_cylinders=0), "n_cylinders"),
                                       (dict(eta_i=0.0), "eta_i")])
def test_fuel_heat_rejection_rejects_bad_parameters(kw, match):
    args = dict(n_cylinders=4, W_cycle=400.0, eta_i=0.35, x_coolant=0.28)
    args.update(kw)
    with pytest.raises(ModelDefinitionError, match=match):
        FuelHeatRejection("heat", **args)


# -- the bench ----------------------------------------------------------------------------

def test_four_cylinders_fire_in_the_order_1_3_4_2():
    s = ec.build(crank_angle=True)
    starts = [s.children[f"cyl{k + 1}"].variables["theta"].start for k in range(4)]
    # each cylinder's firing TDC (360 deg of its cycle) lies at its phase of the crank angle
    for theta0, phase in zip(starts, cylinder_phases(4, (1, 3, 4, 2))):
        assert math.degrees(theta0 + phase) == pytest.approx(360.0, abs=1e-12)
    # in firing order the phases are 180 deg apart
    order = sorted(range(4), key=lambda k: cylinder_phases(4, (1, 3, 4, 2))[k])
    assert [k + 1 for k in order] == [1, 3, 4, 2]


def test_crankshaft_mean_torque_balance_over_whole_cycles(window):
    pre, post = ec.window_summary(window)
    for tb, w in ((pre, ec.W1), (post, ec.W2)):
        # angular momentum: gas = friction + brake + pump + J dw/dt, to the integrator tolerance
        assert abs(tb["closure"]) < ec.balance_tolerance(tb), tb
        # a steady operating point at the set speed
        assert abs(tb["inertia"]) < 1e-3 * tb["gas"]
        assert tb["w"] == pytest.approx(w, rel=1e-3)
        # the pump's load is in the balance: leaving it out would miss by far more than allowed
        assert tb["pump"] > 10 * ec.balance_tolerance(tb)
        # friction is hydrodynamic: proportional to speed
        assert tb["friction"] == pytest.approx(ec.FRICTION_W1 * tb["w"] / ec.W1, rel=1e-3)
    # the brake absorbs the demanded power at both speeds (the feed regulator's job); the
    # mean power, not mean torque times mean speed (torque and speed ripple together)
    ct = ec.cycle_times(window)
    before = ct[ct < ec.T_STEP]
    for t1, t2 in ((before[-3], before[-1]), (ct[-3], ct[-1])):
        m = (window.t >= t1) & (window.t <= t2)
        P = np.trapezoid(window["brake.machine.P"][m], window.t[m]) / np.ptp(window.t[m])
        assert P == pytest.approx(ec.DEMAND * ec.N0, rel=2e-3)


def test_pump_torque_is_hydraulic_power_over_eta_and_grows_as_speed_squared(window):
    tau = window["pump.flange.tau"]
    assert np.max(np.abs(tau / ec.pump_hydraulic_torque(window) - 1.0)) < 1e-9
    tol = ec.affinity_tolerance(window)
    assert ec.spread(ec.pump_torque_per_speed2(window)) < 3 * tol
    pre, post = ec.window_summary(window)
    assert post["pump"] / pre["pump"] == pytest.approx((post["w"] / pre["w"]) ** 2, rel=3e-3)


def test_coolant_flow_follows_the_speed_step_in_proportion(window):
    # thermostat shut all window: a quadratic circuit, so Q / w is one constant
    assert np.max(window["thermostat.y"]) == 0.0
    c = ec.flow_per_speed(window)
    assert ec.spread(c) < ec.affinity_tolerance(window)
    t, Q, w = window.t, window["pump.V_flow"], window["crankshaft.w"]
    before, after = t < ec.T_STEP, t > ec.T_WINDOW - 0.1
    assert Q[after].mean() / Q[before].mean() == pytest.approx(
        w[after].mean() / w[before].mean(), rel=ec.affinity_tolerance(window))
    assert w[after].mean() / w[before].mean() == pytest.approx(ec.W2 / ec.W1, rel=1e-3)


def test_cooling_energy_balance_closes_in_both_runs(window, warmup):
    for res in (window, warmup):
        E_in, E_out, E_st, closure = ec.energy_balance(res)
        assert E_in > 0 and abs(closure) < 1e-3, (E_in, E_out, E_st)
    # in the window the thermostat is shut: nearly all heat is stored
    assert ec.energy_balance(window)[1] < 1e-3 * ec.energy_balance(window)[0]
    # over the warm-up the radiator takes most of it
    E_in, E_out, _, _ = ec.energy_balance(warmup)
    assert E_out > 0.5 * E_in


def test_thermostat_opens_as_the_coolant_warms(warmup):
    t_open, closure, _ = ec.check_warmup(warmup)
    T_wax = np.interp(t_open, warmup.t, warmup["thermostat.T_wax"])
    # it starts to open when the wax reaches T_open, within one output step of warming
    dT = np.max(np.diff(warmup["thermostat.T_wax"]))
    assert T_wax == pytest.approx(warmup.parameters["thermostat.T_open"], abs=dT)
    # warm, the radiator rejects what the engine gives the block
    assert warmup["radiator.Q_flow"][-1] == pytest.approx(warmup["heat.Q_flow"][-1], rel=1e-2)


def test_cycle_averaged_engine_stands_for_the_crank_angle_engine(window, warmup):
    agree = ec.model_agreement(window, warmup)
    assert max(abs(v) for v in agree.values()) < 5e-3, agree


def test_example_table_and_plot(window, warmup, tmp_path):
    df = ec.table(window)
    assert list(df.columns[:2]) == ["time_s", "omega_rad_s"]
    assert np.allclose(df.gas_torque_Nm, sum(window[f"cyl{k}.tau_gas"] for k in range(1, 5)))
    ec.plot(window, tmp_path / "engine_cooling.png", warmup=warmup)
    assert (tmp_path / "engine_cooling.png").stat().st_size > 0
