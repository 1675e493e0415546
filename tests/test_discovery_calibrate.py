"""Predictions, exact sensitivities and calibration on closed-form models."""

import numpy as np
import pytest

import benchtwin
from benchtwin.discovery.calibrate import calibrate
from benchtwin.discovery.model import Channel, Free, Trajectory
from benchtwin.examples import thermal_rc

RTOL = 1e-9


def rc_trajectory(free, t=None):
    csys = benchtwin.build(thermal_rc.build())
    t = np.linspace(0.0, 25.0, 251) if t is None else t
    return Trajectory(csys, t, np.zeros((0, len(t))), [Channel("T_mass_K", "mass.T")], free,
                      rtol=RTOL, atol=RTOL)


def test_prediction_and_sensitivity_match_the_closed_form():
    traj = rc_trajectory([Free("wall.G")])
    pred = traj.predict(traj.theta0(), jacobian=True)
    t = traj.t
    # global error of a variable-step integrator: a few tens of rtol relative
    assert np.max(np.abs(pred.y["T_mass_K"] - thermal_rc.analytic(t))) < 20 * RTOL * thermal_rc.T0
    # d/dG of 300 + 100 exp(-G t / C), times the scale G (theta = G / G0)
    exact = -100.0 * t / thermal_rc.C * np.exp(-thermal_rc.G * t / thermal_rc.C) * thermal_rc.G
    assert np.max(np.abs(pred.jac["T_mass_K"][:, 0] - exact)) < 1e-4 * np.max(np.abs(exact))



def test_a_finite_difference_steps_back_where_the_step_forward_does_not_simulate(monkeypatch):
    """A model with events is differenced by simulations; one that fails a step forward
    (a thermostat where the fan loop's solver gave up) is differenced backward, not the
    end of its candidate's fit."""
    from benchtwin.errors import SimulationError
    traj = rc_trajectory([Free("wall.G")])
    traj.jacobian_method = "finite differences (test)"
    theta0 = traj.theta0()
    values = traj._values

    def failing_forward(theta):
        if theta[0] > theta0[0]:
            raise SimulationError("the integrator failed (test)")
        return values(theta)

    monkeypatch.setattr(traj, "_values", failing_forward)
    pred = traj.predict(theta0, jacobian=True)
    t = traj.t
    exact = -100.0 * t / thermal_rc.C * np.exp(-thermal_rc.G * t / thermal_rc.C) * thermal_rc.G
    # a one-sided difference of step 1e-3: first-order accurate
    assert np.max(np.abs(pred.jac["T_mass_K"][:, 0] - exact)) < 2e-3 * np.max(np.abs(exact))

def test_calibration_recovers_the_conductance_within_its_interval():
    traj = rc_trajectory([Free("wall.G", value=1.2)])
    rng = np.random.default_rng(4)
    sigma = 0.2
    truth = thermal_rc.analytic(traj.t)
    data = {"T_mass_K": truth + sigma * rng.standard_normal(len(traj.t))}
    fit = calibrate(traj, data, {"T_mass_K": sigma})
    (g,) = fit.estimates
    assert g.flag == "identifiable"
    assert g.ci95[0] < thermal_rc.G < g.ci95[1]
    assert g.std < 0.02 * thermal_rc.G
    assert fit.chi2 / fit.n == pytest.approx(1.0, abs=0.25)


def test_only_a_ratio_is_identifiable_and_flagged():
    # C der(T) = -G (T - T_amb): the data see G / C only
    traj = rc_trajectory([Free("wall.G"), Free("mass.C")])
    rng = np.random.default_rng(5)
    data = {"T_mass_K": thermal_rc.analytic(traj.t) + 0.2 * rng.standard_normal(len(traj.t))}
    fit = calibrate(traj, data, {"T_mass_K": 0.2})
    flags = {e.path: e.flag for e in fit.estimates}
    assert flags["wall.G"] != "identifiable" and flags["mass.C"] != "identifiable"
    g, c = (e.value for e in fit.estimates)
    assert g / c == pytest.approx(thermal_rc.G / thermal_rc.C, rel=0.02)


def test_breakpoint_samples_see_the_new_input():
    # the cooling loop's flow is algebraic: at t = 600 s it must already follow the new speed
    from benchtwin.examples import cooling_loop as cl
    ref = cl.reference()
    ref = ref[(ref.time_s >= 590) & (ref.time_s <= 610)].reset_index(drop=True)
    csys = benchtwin.build(cl.build())
    U = np.vstack([ref[cl.INPUTS[u]].to_numpy() for u in csys.info.u_paths])
    traj = Trajectory(csys, ref.time_s.to_numpy(), U, [Channel("flow_m3_s", "pump.V_flow")], [])
    # start the short record from the reference state at 590 s is not needed for the flow:
    # the hydraulics do not depend on temperatures
    pred = traj.predict(traj.theta0())
    assert np.max(np.abs(pred.y["flow_m3_s"] / ref.flow_m3_s - 1)) < 1e-6
