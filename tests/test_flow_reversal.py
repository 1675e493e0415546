"""allow_flow_reversal=False: one-way two-ports upwind exactly, and say when the flow reverses."""

import warnings

import numpy as np
import pytest

import benchtwin as bt
from benchtwin import Component, connect
from benchtwin.errors import BoundWarning
from benchtwin.library.thermal import PrescribedHeatFlow
from benchtwin.library.thermofluid import (WATER_GLYCOL, Ambient, EngineJacket, ExpansionTank,
                                           Hose, Pipe, Pump, Radiator)

T0 = 300.0
INPUTS = {"heat": 30000.0, "pump_speed": 2500.0}


def loop(one_way, backwards_hose=False, split=False):
    """Pump -> jacket (heated) -> hose -> radiator -> return pipe -> pump, tank at the
    pump inlet. ``backwards_hose`` mounts the hose port_b upstream; ``split`` feeds a
    two-way pipe into two one-way hoses that join again."""
    kw = dict(medium=WATER_GLYCOL, allow_flow_reversal=not one_way)
    s = Component("loop")
    s.tank = ExpansionTank("tank", p=1.5e5)
    s.pump = Pump("pump", H0=12.0, n0=3000.0, kH=1.5e6, **kw)
    s.jacket = EngineJacket("jacket", V=3e-3, K=2e9, UA=1500.0, C_block=2e4, T_start=T0,
                            T_block_start=T0, **kw)
    s.burner = PrescribedHeatFlow("burner")
    s.hose = Hose("hose", K=5e8, **kw)
    s.rad = Radiator("rad", UA=1500.0, V=2e-3, K=1e10, T_start=T0, **kw)
    s.ret = Pipe("ret", V=1e-3, K=1e9, T_start=T0, **kw)
    s.air = Ambient("air", T=T0 - 5.0)
    connect(s.tank.port, s.ret.port_b, s.pump.port_a)
    connect(s.pump.port_b, s.jacket.port_a)
    if backwards_hose:
        connect(s.jacket.port_b, s.hose.port_b)
        connect(s.hose.port_a, s.rad.port_a)
    elif split:
        s.feed = Pipe("feed", V=1e-4, K=1e8, T_start=T0, medium=WATER_GLYCOL)  # two-way
        s.hose2 = Hose("hose2", K=5e8, **kw)
        connect(s.jacket.port_b, s.feed.port_a)
        # the two-way pipe's outlet asks what arrives there: both neighbours only draw
        connect(s.feed.port_b, s.hose.port_a, s.hose2.port_a)
        connect(s.hose.port_b, s.hose2.port_b, s.rad.port_a)
    else:
        connect(s.jacket.port_b, s.hose.port_a)
        connect(s.hose.port_b, s.rad.port_a)
    connect(s.rad.port_b, s.ret.port_a)
    connect(s.burner.port, s.jacket.heat_port)
    connect(s.air.T_air, s.rad.T_air)
    connect(s.input("heat", unit="W"), s.burner.Q_flow)
    connect(s.input("pump_speed", unit="rpm"), s.pump.n)
    connect(s.input("air_flow", unit="kg/s", start=0.8), s.rad.m_flow_air)
    return s


def run(system, t_end=400.0):
    with warnings.catch_warnings():
        warnings.simplefilter("error", BoundWarning)  # a warning fails the run
        return bt.simulate(system, t_end, dt=10.0, inputs=INPUTS, rtol=1e-9, atol=1e-9)


def test_one_way_loop_is_the_two_way_loop_where_the_flow_is_forward():
    two, one = run(loop(False)), run(loop(True))
    assert one["pump.m_flow"][-1] > 0.1
    assert one["jacket.T"][-1] - T0 > 2.0  # it warms, so the comparison means something
    # the smooth upwinding differs from exact upwinding by eps^2 / (4 m) ~ 1e-12 kg/s
    for path in ("jacket.T", "jacket.T_block", "rad.T", "ret.T", "rad.Q_flow", "pump.m_flow"):
        np.testing.assert_allclose(one[path], two[path], rtol=1e-7, atol=1e-7, err_msg=path)


def test_one_way_loop_conserves_energy():
    res = run(loop(True), t_end=4000.0)
    md = WATER_GLYCOL
    # heat in = radiator heat out + what the coolant and the block stored (at the end,
    # near steady state, storage is small but counted from the states' derivatives)
    stored = (res["jacket.C_block"][-1] * np.gradient(res["jacket.T_block"], res.t)[-1]
              + md.rho0 * md.cp * sum(
                  V * np.gradient(res[f"{c}.T"], res.t)[-1]
                  for c, V in (("jacket", 3e-3), ("rad", 2e-3), ("ret", 1e-3))))
    assert res["rad.Q_flow"][-1] + stored == pytest.approx(INPUTS["heat"], rel=2e-3)


def test_a_reversed_one_way_hose_is_named():
    with pytest.warns(BoundWarning, match=r"hose\.(port_a\.|port_b\.)?m_flow = -"):
        bt.simulate(loop(True, backwards_hose=True), 100.0, dt=10.0, inputs=INPUTS)
    # the same hose allowed to reverse: no warning, and the flow is negative in it
    res = run(loop(False, backwards_hose=True), t_end=100.0)
    assert res["hose.m_flow"][-1] < -0.1


def test_the_bound_check_is_made_once_for_every_grid_length(monkeypatch):
    # only its maps depend on the number of output points: a run on another grid reuses
    # the rest, and still names the reversed hose
    from benchtwin.solver import CompiledSystem, Simulator, flatten, structure
    made = []
    original = Simulator._make_bounds_check

    def spy(self):
        made.append(1)
        return original(self)

    monkeypatch.setattr(Simulator, "_make_bounds_check", spy)
    sim = Simulator(CompiledSystem(structure(flatten(loop(True, backwards_hose=True)))))
    for n_points in (11, 21):
        with pytest.warns(BoundWarning, match=r"hose\.(port_a\.|port_b\.)?m_flow = -"):
            sim.simulate(100.0, t=np.linspace(0.0, 100.0, n_points), inputs=INPUTS)
    assert made == [1]


def test_a_pickled_system_still_names_the_reversed_hose():
    # a system sent to a study worker travels without its structured DAE: the check then
    # reads the bounded outputs from its out Function
    import pickle

    from benchtwin.solver import CompiledSystem, Simulator, flatten, structure
    csys = CompiledSystem(structure(flatten(loop(True, backwards_hose=True))))
    copy = pickle.loads(pickle.dumps(csys))
    assert copy.sdae is None
    with pytest.warns(BoundWarning, match=r"hose\.(port_a\.|port_b\.)?m_flow = -"):
        Simulator(copy).simulate(100.0, dt=10.0, inputs=INPUTS)


def test_a_bound_on_a_nonlinear_time_dependent_output_is_checked():
    # a bounded variable whose value is neither an unknown nor a constant multiple of
    # one (y = k x^2 - t/10): the check evaluates its expression, time included
    from benchtwin import Component, der, time

    class Decay(Component):
        def __init__(self, name):
            super().__init__(name)
            self.k = self.parameter("k", 1.0)
            self.x = self.variable("x", start=1.0)
            self.y = self.variable("y", min=0.0)

        def equations(self):
            return [der(self.x) == -self.x, self.y == self.k * self.x * self.x - time / 10.0]

    root = Component("root")
    root.decay = Decay("decay")
    # y = exp(-2 t) - t / 10 crosses zero near t = 1.2 s
    with pytest.warns(BoundWarning, match=r"decay\.y = -"):
        bt.simulate(root, 3.0, dt=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error", BoundWarning)
        bt.simulate(root, 1.0, dt=0.25)  # still positive at 1 s: no warning


def test_a_junction_no_neighbour_can_supply_falls_back_to_all_ports():
    two, one = run(loop(False, split=True)), run(loop(True, split=True))
    assert np.all(np.isfinite(one["feed.port_b.h_outflow"]))
    for path in ("jacket.T", "rad.T", "feed.T"):
        np.testing.assert_allclose(one[path], two[path], rtol=1e-7, atol=1e-7, err_msg=path)


def test_one_way_inflow_weight_is_the_inflow_and_stays_positive():
    from benchtwin.solver.flatten import MIXING_FLOW_SMALL, one_way_inflow_weight
    eps = MIXING_FLOW_SMALL
    for s in (1e-2, 1.0, 30.0):  # kg/s supplied (m = -s)
        w = float(one_way_inflow_weight(-s, eps))
        assert 0.0 <= w - s <= eps * eps / (2 * s) + 4e-16 * s  # to the rounding of s
    assert float(one_way_inflow_weight(0.0, eps)) == pytest.approx(eps)
    # never below eps, whatever the sign: a mean over such ports stays defined
    assert min(float(one_way_inflow_weight(m, eps)) for m in (-1.0, -1e-6, 1e-6, 1.0)) >= eps
    # a flow that rounding left slightly the wrong way still weighs eps, never less
    assert float(one_way_inflow_weight(1e-12, eps)) == pytest.approx(eps)


def test_bound_check_splits_constant_linear_expressions_from_the_rest():
    # what the bound check evaluates in numpy (a . [x; z] + b, constant a and b) and what
    # it leaves to CasADi: coefficients or remainders that depend on anything
    import casadi as ca

    from benchtwin.solver.simulate import _constant_linear
    x, z, p, u, t = (ca.SX.sym(n, k) for n, k in (("x", 2), ("z", 2), ("p", 1), ("u", 1),
                                                   ("t", 1)))
    exprs = [2 * x[0] + 1, x[0] * x[1], p * z[0], -z[1], z[0] + u, z[1] / 4 - 3 * x[1]]
    mask, a_x, a_z, offset = _constant_linear(exprs, x, z, [x, z, p, u, t])
    assert mask.tolist() == [True, False, False, True, False, True]
    xs, zs = np.array([[1.5], [-2.0]]), np.array([[0.25], [8.0]])
    got = (a_x @ xs + a_z @ zs + offset).ravel()
    assert got == pytest.approx([2 * 1.5 + 1, -8.0, 8.0 / 4 + 6.0], rel=1e-15)
