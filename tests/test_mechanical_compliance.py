"""Torsional spring and spring-damper: two inertias on a spring swap energy at
sqrt(c (J1 + J2) / (J1 J2)) with momentum and energy kept; the damper dissipates exactly
the integral of d w_rel^2 and leaves the common speed; a torque twists a clamped spring
by tau / c from its unstretched twist."""

import math

import numpy as np
import pytest

import benchtwin as bt
from benchtwin.library.mechanical import Fixed, Inertia, Spring, SpringDamper, Torque

J1, J2, C, W0 = 0.5, 0.2, 800.0, 100.0  # kg.m2, kg.m2, N.m/rad, rad/s
TIGHT = dict(rtol=1e-10, atol=1e-10)


def two_masses(coupling):
    s = bt.Component("shaft")
    s.engine = Inertia("engine", J=J1, w_start=W0)
    s.coupling = coupling
    s.brake = Inertia("brake", J=J2, w_start=0.0)
    bt.connect(s.engine.flange_b, s.coupling.flange_a)
    bt.connect(s.coupling.flange_b, s.brake.flange_a)
    return s


def test_two_inertias_on_a_spring_oscillate_and_keep_momentum_and_energy():
    omega = math.sqrt(C * (J1 + J2) / (J1 * J2))
    period = 2 * math.pi / omega
    res = bt.simulate(two_masses(Spring("coupling", c=C)), 3 * period, dt=period / 100, **TIGHT)
    t, w1, w2, phi = res.t, res["engine.w"], res["brake.w"], res["coupling.phi_rel"]
    np.testing.assert_allclose(phi, -W0 / omega * np.sin(omega * t), atol=1e-7)
    np.testing.assert_allclose(J1 * w1 + J2 * w2, J1 * W0, rtol=1e-9)
    energy = 0.5 * J1 * w1 ** 2 + 0.5 * J2 * w2 ** 2 + 0.5 * C * phi ** 2
    np.testing.assert_allclose(energy, 0.5 * J1 * W0 ** 2, rtol=1e-7)
    # the torque through the coupling is the spring's: c phi
    np.testing.assert_allclose(res["coupling.tau"], C * phi, rtol=1e-9, atol=1e-9)


def test_spring_damper_dissipates_its_integral_and_leaves_the_common_speed():
    d = 2.0  # N.m.s/rad: decay rate d (1/J1 + 1/J2) / 2 = 7 1/s
    res = bt.simulate(two_masses(SpringDamper("coupling", c=C, d=d)), 2.0, dt=2e-4, **TIGHT)
    w1, w2, phi = res["engine.w"], res["brake.w"], res["coupling.phi_rel"]
    common = J1 * W0 / (J1 + J2)
    assert res.final("engine.w") == pytest.approx(common, rel=1e-5)
    assert res.final("brake.w") == pytest.approx(common, rel=1e-5)
    energy = 0.5 * J1 * w1 ** 2 + 0.5 * J2 * w2 ** 2 + 0.5 * C * phi ** 2
    dissipated = np.trapezoid(d * (w2 - w1) ** 2, res.t)
    assert energy[0] - energy[-1] == pytest.approx(dissipated, rel=1e-5)
    # exactly the kinetic energy of the relative motion is lost
    assert energy[0] - energy[-1] == pytest.approx(0.5 * J1 * W0 ** 2 - 0.5 * (J1 + J2)
                                                   * common ** 2, rel=1e-5)


def test_a_torque_twists_a_clamped_spring_by_tau_over_c_from_its_rest_twist():
    tau, phi0 = 40.0, 0.1
    s = bt.Component("clamped")
    s.housing = Fixed("housing")
    s.spring = SpringDamper("spring", c=C, d=5.0, phi_rel0=phi0, phi_rel_start=phi0)
    s.mass = Inertia("mass", J=J2)
    s.drive = Torque("drive")
    bt.connect(s.housing.flange, s.spring.flange_a)
    bt.connect(s.spring.flange_b, s.mass.flange_a)
    bt.connect(s.mass.flange_b, s.drive.flange)
    bt.connect(s.input("tau", unit="N.m"), s.drive.tau)
    res = bt.simulate(s, 5.0, dt=0.01, inputs={"tau": tau}, **TIGHT)
    assert res.final("spring.phi_rel") == pytest.approx(phi0 + tau / C, rel=1e-8)
    assert res.final("mass.w") == pytest.approx(0.0, abs=1e-8)


def test_a_negative_stiffness_is_refused_by_name():
    with pytest.raises(bt.errors.ParameterRangeError, match="coupling: c must be in"):
        Spring("coupling", c=-1.0)
