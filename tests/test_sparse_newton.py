"""Initialization's Newton on the integrators' Jacobian, and its fallback to the rootfinder."""

import casadi as ca
import numpy as np
import pytest

import benchtwin as bt
from benchtwin import Component
from benchtwin.solver import build
from benchtwin.solver.sparse_newton import SparseNewton
from examples import cooling_loop


def _functions(residual, z):
    """daeF and jacF as the integrators see them, for ``alg = residual(z)`` alone."""
    t, x, p, u = ca.SX.sym("t"), ca.SX.sym("x", 0), ca.SX.sym("p", 0), ca.SX.sym("u", 0)
    ins, names = [t, x, z, p, u], ["t", "x", "z", "p", "u"]
    alg = residual
    daeF = ca.Function("daeF", ins, [ca.SX(0, 1), alg], names, ["ode", "alg"])
    jacF = ca.Function("jacF", ins, [ca.SX(0, 0), ca.SX(alg.numel(), 0),
                                     ca.SX(0, z.numel()), ca.jacobian(alg, z)],
                       names, ["jac_ode_x", "jac_alg_x", "jac_ode_z", "jac_alg_z"])
    return daeF, jacF


def test_newton_converges_quadratically_to_the_root():
    z = ca.SX.sym("z", 2)
    # a coupled pair with the root (2, 3): z0^2 = 4, z0 z1 = 6
    newton = SparseNewton(*_functions(ca.vertcat(z[0] ** 2 - 4, z[0] * z[1] - 6), z), [1, 1])
    sol, res, _ = newton.solve(np.array([1.0, 1.0]), np.zeros(0), np.zeros(0))
    assert res < 1e-12
    assert np.allclose(sol, [2.0, 3.0], rtol=1e-14)


def test_a_singular_jacobian_is_left_to_the_fallback():
    z = ca.SX.sym("z", 1)
    newton = SparseNewton(*_functions(z ** 2 - 4, z), [1])
    assert newton.solve(np.array([0.0]), np.zeros(0), np.zeros(0)) is None  # d/dz = 0 there


def test_cooling_loop_initializes_without_building_a_rootfinder():
    csys = build(cooling_loop.build())
    res = bt.simulate(cooling_loop.build(), 10.0, dt=1.0,
                      inputs={"heat": 40000.0, "pump_speed": 2500.0, "air_mass_flow": 1.0})
    assert res.init.residual < 1e-9
    from benchtwin.solver import Simulator
    Simulator(csys).simulate(10.0, dt=1.0, inputs={"heat": 40000.0, "pump_speed": 2500.0,
                                                   "air_mass_flow": 1.0})
    assert csys.__dict__.get("_alg_solver") is None  # the CasADi rootfinder was not needed


class SingularStart(Component):
    """der(x) = a - x with a + 2 b = 5 and a b = 2 (roots (1, 2) and (4, 1/2)), from
    a = 3, b = 1.5: the Jacobian [[1, 2], [b, a]] is singular there, so Newton cannot
    take its first step."""

    def __init__(self, name):
        super().__init__(name)
        self.x = self.variable("x", start=0.0)
        self.a = self.variable("a", start=3.0)
        self.b = self.variable("b", start=1.5)

    def equations(self):
        from benchtwin import der
        return [der(self.x) == self.a - self.x, self.a + 2.0 * self.b == 5.0,
                self.a * self.b == 2.0]


def test_where_newton_cannot_start_the_rootfinder_takes_over():
    s = Component("root")
    s.body = SingularStart("body")
    csys = build(s)
    assert csys.nz == 2
    from benchtwin.solver import Simulator
    res = Simulator(csys).simulate(1.0, dt=0.5)
    assert csys.__dict__.get("_alg_solver") is not None  # the fallback was built and used
    a, b = res["body.a"][0], res["body.b"][0]
    assert a + 2 * b == pytest.approx(5.0, rel=1e-12) and a * b == pytest.approx(2.0, rel=1e-9)
    assert res["body.x"][-1] == pytest.approx(a * (1.0 - np.exp(-1.0)), rel=1e-6)


def test_a_worse_fallback_does_not_replace_newtons_point(monkeypatch):
    # Newton stopping at its rounding floor just above ACCEPT_RESIDUAL (2e-9 Pa on the loop
    # equations of a 10,000-component network) hands over to the rootfinder; where that
    # ends further from a solution, Newton's point is kept
    from benchtwin.solver import initialize
    from benchtwin.solver.nonlinear import NonlinearSolver
    csys = build(cooling_loop.build())
    inputs = {"heat": 40000.0, "pump_speed": 2500.0, "air_mass_flow": 1.0}
    good = bt.simulate(csys, 1.0, dt=1.0, inputs=inputs).init
    z_good = np.array([good.solved[p] for p in csys.info.z_paths])
    def stuck_above_acceptance(self, z, x, p, **kw):
        return z_good, 2e-9, 1e-6  # not at a rounding floor either (scaled)

    monkeypatch.setattr(SparseNewton, "solve", stuck_above_acceptance)
    monkeypatch.setattr(NonlinearSolver, "solve",
                        lambda self, z, q: (np.zeros_like(z), 1e-3, "rootfinder"))
    z0, report = initialize.consistent_initial(
        csys, csys.info.x_start + 1e-9, csys.info.z_start, csys.info.p_values,
        np.array([inputs[k] for k in csys.info.u_paths]), 0.0)
    assert report.method == "newton" and report.residual == 2e-9
    assert np.array_equal(z0, z_good)
