"""Gas side of the engine library: closed forms, conservation laws, reference equilibria."""

import math

import numpy as np
import pytest
from scipy.optimize import fsolve

import benchtwin as bt
from benchtwin.errors import ModelDefinitionError
from benchtwin.library.engine import (AIR, BURNED, DiagramCylinder, ExhaustKinetics,
                                      GasBoundary, GasMixture, IdealGas, IndicatorDiagram,
                                      LambdaInjector, Manifold, Orifice, PhysicalCylinder,
                                      Throttle, choked_mass_flow, cylinder_volume,
                                      douaud_eyzat_delay, equilibrium_fractions,
                                      zeldovich_constants)
from benchtwin.library.engine.gas import (AIR_FIT_RANGE, AIR_MOLES, BURNED_FIT_RANGE,
                                          BURNED_MOLES, NASA7, P_STANDARD, R_UNIVERSAL,
                                          mixture_fit, species_cp, species_g_RT,
                                          species_h, species_s)
from benchtwin.library.engine.valves import PSI_DELTA
from benchtwin.library.mechanical import ConstantSpeed
from benchtwin.library.thermal import FixedTemperature

GEOMETRY = dict(bore=0.081, stroke=0.0864, conrod=0.144, compression_ratio=10.0)
VALVES = dict(lift_intake=0.009, lift_exhaust=0.008, d_intake=0.031, d_exhaust=0.027)
W = 2000.0 * math.pi / 30.0  # rad/s
CYCLE_S = 4.0 * math.pi / W
CONST = IdealGas.constant("const", 287.0, 1.4)


# -- working media ------------------------------------------------------------------------

@pytest.mark.parametrize("moles, span, bound", [(AIR_MOLES, AIR_FIT_RANGE, 0.014),
                                                (BURNED_MOLES, BURNED_FIT_RANGE, 0.066),
                                                (BURNED_MOLES, (1000.0, 3000.0), 0.034)])
def test_linear_cp_fits_follow_nasa_polynomials(moles, span, bound):
    gas = AIR if moles is AIR_MOLES else BURNED
    n = sum(moles.values())
    M = sum(k * NASA7[s][0] for s, k in moles.items()) / n
    for T in np.linspace(*span, 60):
        cp = sum(k * species_cp(s, T) for s, k in moles.items()) / n / M
        assert abs(gas.cp(T) / cp - 1.0) < bound, T
    # the constants are the fit, not numbers edited by hand
    R, a, b = mixture_fit(moles, *(AIR_FIT_RANGE if moles is AIR_MOLES else BURNED_FIT_RANGE))
    assert gas.R == pytest.approx(R, rel=1e-5) and gas.cp_a == pytest.approx(a, rel=1e-5)
    assert gas.cp_b == pytest.approx(b, rel=1e-4)


def test_nasa_polynomials_reproduce_tabulated_values():
    # JANAF cp at 298.15 K, J/(mol K); enthalpies of formation, J/mol (NO: CEA, 91.27 kJ/mol)
    assert species_cp("N2", 298.15) == pytest.approx(29.124, rel=2e-3)
    assert species_cp("O2", 298.15) == pytest.approx(29.376, rel=2e-3)
    assert species_cp("CO2", 298.15) == pytest.approx(37.135, rel=2e-3)
    assert species_cp("CO2", 1000.0) == pytest.approx(54.31, rel=3e-3)
    assert species_h("H2O", 298.15) == pytest.approx(-241826.0, rel=1e-3)
    assert species_h("CO2", 298.15) == pytest.approx(-393522.0, rel=1e-3)
    assert species_h("NO", 298.15) == pytest.approx(91271.0, rel=1e-3)


@pytest.mark.parametrize("species", sorted(NASA7))
def test_nasa_ranges_join_at_the_switch_temperature(species):
    # the two coefficient sets were typed in separately: they must meet at 1000 K
    lo, hi = 999.999, 1000.001
    assert species_cp(species, lo) == pytest.approx(species_cp(species, hi), rel=5e-3)
    assert species_h(species, lo) == pytest.approx(species_h(species, hi), abs=100.0)
    assert species_s(species, lo) == pytest.approx(species_s(species, hi), abs=0.1)
    # the SX branch (high range) gives the float branch's value above 1000 K
    import casadi as ca
    T = ca.SX.sym("T")
    f = ca.Function("g", [T], [species_g_RT(species, T)])
    assert float(f(2200.0)) == pytest.approx(species_g_RT(species, 2200.0), rel=1e-12)


def test_mixture_properties_invert_exactly():
    g = GasMixture(AIR, BURNED)
    for T in (300.0, 900.0, 2500.0):
        for xb in (0.0, 0.3, 1.0):
            assert float(g.T_from_u(g.u(T, xb), xb)) == pytest.approx(T, rel=1e-13)
            assert float(g.T_from_h(g.h(T, xb), xb)) == pytest.approx(T, rel=1e-13)
            assert g.h(T, xb) - g.u(T, xb) == pytest.approx(g.R(xb) * T, rel=1e-13)
    assert float(CONST.T_from_u(CONST.u(500.0))) == pytest.approx(500.0, rel=1e-14)


def test_bad_media_and_geometry_are_named():
    with pytest.raises(ModelDefinitionError, match="IdealGas bad"):
        IdealGas("bad", R=-1.0, cp_a=1000.0)
    with pytest.raises(ModelDefinitionError, match="cyl: conrod"):
        PhysicalCylinder("cyl", bore=0.08, stroke=0.09, conrod=0.04, compression_ratio=10,
                         **VALVES)


# -- closed cylinder: isentrope, Otto cycle ---------------------------------------------

def closed_cylinder(theta_start=180.0, gas=CONST, **kw):
    s = bt.Component("closed")
    s.cyl = PhysicalCylinder("cyl", **GEOMETRY, theta_start=theta_start, lift_intake=0.0,
                             lift_exhaust=0.0, d_intake=0.031, d_exhaust=0.027, k_woschni=0.0,
                             gas=GasMixture(gas, gas), p_start=1e5, T_start=300.0,
                             xb_start=0.0, **kw)
    return on_bench(s, gas=gas)


def on_bench(s, **gas):
    """``s.cyl`` between 1 bar / 300 K boundaries, driven at W, its wall at 400 K."""
    s.inlet = GasBoundary("inlet", p=1e5, T=300.0, **gas)
    s.outlet = GasBoundary("outlet", p=1e5, T=300.0, **gas)
    s.bench = ConstantSpeed("bench", w_fixed=W)
    s.block = FixedTemperature("block", T=400.0)
    bt.connect(s.cyl.intake, s.inlet.port)
    bt.connect(s.cyl.exhaust, s.outlet.port)
    bt.connect(s.cyl.flange, s.bench.flange)
    bt.connect(s.cyl.wall, s.block.port)
    return s


def test_motored_closed_adiabatic_cylinder_is_isentropic():
    res = bt.simulate(closed_cylinder(), CYCLE_S, dt=CYCLE_S / 720, rtol=1e-10, atol=1e-13)
    p, V = res["cyl.p"], res["cyl.V"]
    invariant = p * V ** 1.4
    assert np.max(np.abs(invariant / invariant[0] - 1.0)) < 1e-4
    assert p.max() / p.min() == pytest.approx(10.0 ** 1.4, rel=1e-4)  # r_c^gamma
    # closed valves: no mass crosses
    assert np.max(np.abs(res["cyl.m"] / res["cyl.m"][0] - 1.0)) < 1e-12


def test_constant_volume_heat_release_gives_otto_efficiency():
    s = closed_cylinder(Z_start=1.0 / 15.7)
    dur = 2.0  # deg, centred on firing TDC
    res = bt.simulate(s, CYCLE_S / 2, dt=CYCLE_S / 720, rtol=1e-10, atol=1e-13,
                      params={"cyl.spark": 360.0 - dur / 2, "cyl.burn_duration": dur})
    W_ind, Q = res.final("cyl.W_ind"), res.final("cyl.E_comb")
    eta_otto = 1.0 - 10.0 ** (1.0 - 1.4)
    assert W_ind / Q == pytest.approx(eta_otto, rel=5e-3)
    assert W_ind / Q == pytest.approx(eta_otto, rel=1e-4)  # what a 2-deg burn really gives
    # all the fuel burned, heat released = fuel LHV
    m_fuel0 = res["cyl.m_fuel"][0]
    assert res.final("cyl.m_fuel") < 1e-9 * m_fuel0
    assert Q == pytest.approx(43.4e6 * m_fuel0, rel=1e-8)


def test_gas_torque_is_the_pressure_work():
    res = bt.simulate(closed_cylinder(), CYCLE_S, dt=CYCLE_S / 2880, rtol=1e-10, atol=1e-13)
    # tau = (p - p_cc) dV/dtheta, so the torque over the crank angle integrates to the work
    work_torque = np.trapezoid(res["cyl.tau_gas"], res["cyl.theta"])
    work_pdv = np.trapezoid(res["cyl.p"] - 1e5, res["cyl.V"])
    assert work_torque == pytest.approx(work_pdv, rel=1e-5)
    assert res.final("cyl.W_ind") == pytest.approx(np.trapezoid(res["cyl.p"], res["cyl.V"]),
                                                   abs=1e-4 * np.ptp(res["cyl.W_ind"]))


# -- full cycle with gas exchange: first law -------------------------------------------------

def bench(**kw):
    from benchtwin.examples import engine_cycle
    return engine_cycle.build(**kw)


@pytest.fixture(scope="module")
def fired_cycles():
    s = bench()
    res = bt.simulate(s, 2 * CYCLE_S, dt=CYCLE_S / 360, rtol=1e-8, atol=1e-12,
                      inputs={"throttle.position": 0.2, "injector.lambda_target": 1.0})
    return s, res


def test_first_law_of_the_cylinder_closes(fired_cycles):
    s, res = fired_cycles
    g = s.cyl.gas
    U = res["cyl.m"] * g.u(res["cyl.T"], res["cyl.xb"])
    dU = U[-1] - U[0]
    Q = res.final("cyl.E_comb") - res["cyl.E_comb"][0]
    rhs = (res.final("cyl.W_ind") + res.final("cyl.E_wall") - res.final("cyl.H_net") + dU)
    assert Q > 500.0  # it fired
    assert rhs == pytest.approx(Q, rel=1e-3)
    assert rhs == pytest.approx(Q, rel=1e-5)  # margin: the integrator is at rtol 1e-8


def test_gas_path_conserves_mass(fired_cycles):
    s, res = fired_cycles
    t = res.t
    m_in = np.trapezoid(res["throttle.m_flow"] + res["injector.m_fuel"], t)
    m_out = np.trapezoid(res["tailpipe.m_flow"], t)
    stored = sum(res[f"{c}.m"][-1] - res[f"{c}.m"][0] for c in ("intake", "cyl", "exhaust"))
    assert m_in - m_out == pytest.approx(stored, abs=2e-3 * m_in)
    # lambda = 1 dosing: fuel = air / AFR_st wherever air flows
    air = res["throttle.m_flow"]
    fuel = res["injector.m_fuel"]
    on = air > 1e-4
    assert np.allclose(fuel[on], air[on] / 14.7, rtol=1e-9)


def test_valve_phases_and_residual_gas(fired_cycles):
    s, res = fired_cycles
    phi = res["cyl.phi"]
    last = slice(360, 721)
    closed = (phi[last] > 225.0) & (phi[last] < 495.0)
    assert np.all(res["cyl.intake.m_flow"][last][closed] == 0.0)
    assert np.all(res["cyl.exhaust.m_flow"][last][closed] == 0.0)
    # trapped charge holds residual burned gas, and the fuel for lambda = 1
    k_ivc = 360 + 111  # phi = 222 deg on the grid of 2 deg
    xb = res["cyl.xb"][k_ivc]
    assert 0.02 < xb < 0.3
    fresh = res["cyl.m"][k_ivc] * (1 - xb)
    assert res["cyl.m_fuel"][k_ivc] == pytest.approx(fresh / 15.7, rel=0.02)


# -- restrictions: compressible orifice law ----------------------------------------------

def restriction(p_b, T_a=300.0, gas=CONST, element=None):
    s = bt.Component("rig")
    s.source = GasBoundary("source", p=2.0e5, T=T_a, gas=gas)
    s.valve = element or Orifice("valve", CdA=1e-4, gas=gas)
    s.sink = Manifold("sink", V=1e3, gas=gas, p_start=p_b, T_start=300.0)  # big: p fixed
    bt.connect(s.source.port, s.valve.port_a)
    bt.connect(s.valve.port_b, s.sink.port_1)
    return s


def unchoked(CdA, p0, T0, p, R, gamma):
    pr = p / p0
    return CdA * p0 / math.sqrt(R * T0) * math.sqrt(
        2 * gamma / (gamma - 1) * (pr ** (2 / gamma) - pr ** ((gamma + 1) / gamma)))


@pytest.mark.parametrize("p_b", [0.5e5, 1.0e5])
def test_choked_orifice_matches_textbook(p_b):
    res = bt.simulate(restriction(p_b), 1e-6, dt=1e-6)
    expected = choked_mass_flow(1e-4, 2.0e5, 300.0, 287.0, 1.4)
    # written out: CdA p0 sqrt(gamma/(R T0)) (2/(gamma+1))^((gamma+1)/(2(gamma-1)))
    assert expected == pytest.approx(1e-4 * 2e5 * math.sqrt(1.4 / (287 * 300)) * (2 / 2.4) ** 3.0)
    assert res["valve.m_flow"][0] == pytest.approx(expected, rel=1e-7)


@pytest.mark.parametrize("ratio", [0.6, 0.9, 0.99])
def test_unchoked_orifice_matches_nozzle_law(ratio):
    res = bt.simulate(restriction(ratio * 2e5), 1e-6, dt=1e-6)
    expected = unchoked(1e-4, 2e5, 300.0, ratio * 2e5, 287.0, 1.4)
    # regularization error delta^2 / (4 F^2), F = psi^2 of the exact law
    F = 7.0 * (ratio ** (2 / 1.4) - ratio ** (2.4 / 1.4))
    tol = 1e-9 + 1.01 * PSI_DELTA ** 2 / (4 * F ** 2)
    assert res["valve.m_flow"][0] == pytest.approx(expected, rel=tol)


def test_reverse_flow_through_orifice_is_antisymmetric():
    s = bt.Component("rig")
    s.a = GasBoundary("a", p=1.0e5, T=300.0, gas=CONST)
    s.valve = Orifice("valve", CdA=1e-4, gas=CONST)
    s.b = Manifold("b", V=1e3, gas=CONST, p_start=1.5e5, T_start=300.0)
    bt.connect(s.a.port, s.valve.port_a)
    bt.connect(s.valve.port_b, s.b.port_1)
    res = bt.simulate(s, 1e-6, dt=1e-6)
    # b feeds a: the nozzle law with b upstream (regularization error ~ 5e-8 here)
    assert res["valve.m_flow"][0] == pytest.approx(
        -unchoked(1e-4, 1.5e5, 300.0, 1.0e5, 287.0, 1.4), rel=1e-6)


def test_throttle_area_law_at_full_and_closed_position():
    thr = Throttle("valve", diameter=0.03, Cd=0.8, alpha_closed=5.0, A_leak=0.0, gas=CONST)
    s = restriction(0.5e5, element=thr)
    full = bt.simulate(s, 1e-6, dt=1e-6, inputs={"valve.position": 1.0})
    A = 0.8 * math.pi / 4 * 0.03 ** 2  # cos(90 deg) = 0: whole bore open
    assert full["valve.m_flow"][0] == pytest.approx(
        choked_mass_flow(A, 2e5, 300.0, 287.0, 1.4), rel=1e-7)
    shut = bt.simulate(s, 1e-6, dt=1e-6, inputs={"valve.position": 0.0})
    assert shut["valve.m_flow"][0] == 0.0


def test_lambda_injector_doses_and_reports_air_fuel_ratio():
    s = bt.Component("rig")
    s.source = GasBoundary("source", p=1.2e5, T=300.0)
    s.valve = Orifice("valve", CdA=1e-4)
    s.inj = LambdaInjector("inj")
    s.sink = Manifold("sink", V=1e3, p_start=1.0e5, T_start=300.0)
    bt.connect(s.source.port, s.valve.port_a)
    bt.connect(s.valve.port_b, s.inj.port_a)
    bt.connect(s.inj.port_b, s.sink.port_1)
    res = bt.simulate(s, 1e-6, dt=1e-6, inputs={"inj.lambda_target": 0.8})
    air = res["valve.m_flow"][0]
    assert res["inj.m_fuel"][0] == pytest.approx(air / (0.8 * 14.7), rel=1e-12)
    assert res["inj.lambda_"][0] == pytest.approx(0.8, rel=1e-6)
    assert res["inj.port_b.X_outflow"][0] == pytest.approx(1 / (1 + 0.8 * 14.7), rel=1e-6)
    assert -res["inj.port_b.m_flow"][0] == pytest.approx(air * (1 + 1 / (0.8 * 14.7)), rel=1e-12)


# -- indicator-diagram cylinder --------------------------------------------------------

def test_diagram_cylinder_work_equals_loop_integral_of_its_diagram():
    d = IndicatorDiagram.ideal_otto(10.0, p1=1.0e5, p3_over_p2=3.0, gamma=1.35)
    s = bt.Component("diag")
    s.cyl = DiagramCylinder("cyl", **GEOMETRY, diagram=d, p_crankcase=0.0)
    res = bt.simulate(on_bench(s), CYCLE_S, dt=CYCLE_S / 7200, inputs={"cyl.g": 0.7}, rtol=1e-10,
                      atol=1e-12)
    work = np.trapezoid(res["cyl.tau_gas"], res["cyl.theta"])
    expected = 0.7 * d.work(**{k: GEOMETRY[k] for k in GEOMETRY})
    assert work == pytest.approx(expected, rel=1e-4)
    # air-standard Otto work, closed form: (p3 - p2)(V2/(g-1))(1 - r^(1-g)) with p2 = p1 r^g
    Vd = math.pi / 4 * 0.081 ** 2 * 0.0864
    Vc = Vd / 9.0
    p2 = 1e5 * 10.0 ** 1.35
    otto = 2.0 * p2 * Vc / 0.35 * (1 - 10.0 ** -0.35)
    assert expected / 0.7 == pytest.approx(otto, rel=2e-3)  # linear tables of 80 points
    assert np.all(res["cyl.intake.m_flow"] == 0.0)


def test_diagram_from_trace_round_trips_a_pressure_trace():
    theta = np.linspace(0.0, 4 * math.pi, 1441)
    V = cylinder_volume(theta, **GEOMETRY)
    p = 1e5 * (V.max() / V) ** 1.3  # any smooth trace
    d = IndicatorDiagram.from_trace(np.degrees(theta), p, GEOMETRY["stroke"], GEOMETRY["conrod"],
                                    n=181)
    s, pk = d.tables["compression"]
    assert pk[0] == pytest.approx(p.max(), rel=1e-9)  # TDC end of the compression stroke
    assert d.work(**GEOMETRY) == pytest.approx(0.0, abs=1e-6 * p.max() * V.max())


def test_diagram_rejects_unsorted_tables():
    s = np.array([0.0, 0.5, 0.4, 1.0])
    with pytest.raises(ModelDefinitionError, match="compression"):
        IndicatorDiagram({"intake": (s[[0, 1, 3]], [1, 1, 1]), "compression": (s, s),
                          "expansion": (s[[0, 3]], [1, 1]), "exhaust": (s[[0, 3]], [1, 1])})


# -- knock correlation -------------------------------------------------------------------

def test_douaud_eyzat_delay_formula():
    # 17.68 ms (ON/100)^3.402 p[atm]^-1.7 exp(3800/T)
    tau = float(douaud_eyzat_delay(40 * 101325.0, 900.0, 95.0))
    assert tau == pytest.approx(17.68e-3 * 0.95 ** 3.402 * 40 ** -1.7 * math.exp(3800 / 900))


# -- exhaust kinetics ----------------------------------------------------------------------

def gibbs_equilibrium(T, p, phi, n_C=8.0, n_H=18.0):
    """Independent full equilibrium of C-H-O-N products (element potentials, 11 species)."""
    species = ["N2", "O2", "CO2", "H2O", "CO", "H2", "O", "H", "OH", "NO", "N"]
    A = {"C": [0, 0, 1, 0, 1, 0, 0, 0, 0, 0, 0], "H": [0, 0, 0, 2, 0, 2, 0, 1, 1, 0, 0],
         "O": [0, 2, 2, 1, 1, 0, 1, 0, 1, 1, 0], "N": [2, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1]}
    a_o2 = (n_C + n_H / 4) / phi
    b = {"C": n_C, "H": n_H, "O": 2 * a_o2, "N": 2 * 3.76 * a_o2}
    g = np.array([species_g_RT(s, T) for s in species])
    lnP = math.log(p / P_STANDARD)
    els = list(A)
    Amat = np.array([A[e] for e in els], float)

    def x_of(lam):
        return np.exp(-g - lnP + Amat.T @ lam)

    def F(v):
        lam, lnN = v[:4], v[4]
        x = x_of(lam)
        return np.concatenate([(Amat @ x) * math.exp(lnN) / np.array([b[e] for e in els]) - 1,
                               [x.sum() - 1]])

    maj = equilibrium_fractions(T, p, phi, n_C, n_H)
    lam_O = (g[1] + lnP + math.log(maj["O2"])) / 2
    lam_N = (g[0] + lnP + math.log(maj["N2"])) / 2
    lam_C = g[2] + lnP + math.log(maj["CO2"]) - 2 * lam_O
    lam_H = (g[3] + lnP + math.log(maj["H2O"]) - lam_O) / 2
    N0 = n_H / 4 + 4.76 * a_o2
    sol, info, ok, msg = fsolve(F, [lam_C, lam_H, lam_O, lam_N, math.log(N0)], full_output=True,
                                xtol=1e-13)
    assert ok == 1, msg
    return dict(zip(species, x_of(sol[:4])))


# the closure leaves out H2O dissociation, which grows with T: 1 % at 2200 K, 3 % at 2500 K
@pytest.mark.parametrize("T, phi, tol", [(2200.0, 0.8, 0.015), (2500.0, 0.9, 0.04)])
def test_partial_equilibrium_closure_matches_full_gibbs_equilibrium(T, phi, tol):
    full = gibbs_equilibrium(T, 50e5, phi)
    ours = equilibrium_fractions(T, 50e5, phi)
    assert sum(full.values()) == pytest.approx(1.0, abs=1e-10)
    for sp in ("NO", "O", "OH", "H", "O2", "CO", "N2", "CO2", "H2O"):
        assert float(ours[sp]) == pytest.approx(full[sp], rel=tol), sp


def test_reverse_rates_from_gibbs_agree_with_heywood_fits():
    for T in (2000.0, 2500.0):
        k = zeldovich_constants(T)
        assert float(k["k1b"]) / 1e-6 == pytest.approx(1.6e13, rel=0.1)
        assert float(k["k2b"]) / 1e-6 == pytest.approx(1.5e9 * T * math.exp(-19500 / T), rel=0.15)


@pytest.fixture(scope="module")
def no_run():
    s = bt.Component("parcel")
    s.ex = ExhaustKinetics("ex", phi=0.9, x_CO_start=0.01)
    res = bt.simulate(s, 0.1, dt=5e-5, inputs={"ex.T": 2500.0, "ex.p": 50e5}, rtol=1e-10,
                      atol=1e-15)
    return res


def test_no_initial_rate_is_twice_k1_o_n2(no_run):
    T, p = 2500.0, 50e5
    x = equilibrium_fractions(T, p, 0.9, x_NO=0.0)  # the state at t = 0: no NO yet
    c = p / (R_UNIVERSAL * T)
    k1f = float(zeldovich_constants(T)["k1f"])
    rate = 2 * k1f * float(x["O"]) * c * float(x["N2"]) * c  # mol/(m3 s)
    assert no_run["der(ex.x_NO)"][0] * c == pytest.approx(rate, rel=1e-9)


def test_no_relaxes_to_equilibrium(no_run):
    x_eq = no_run["ex.x_NO_eq"][-1]
    assert no_run["ex.x_NO"][-1] == pytest.approx(x_eq, rel=1e-6)
    # approached from below, monotonic to the integrator tolerance (rtol 1e-10 of x_NO)
    assert np.all(np.diff(no_run["ex.x_NO"]) >= -1e-10 * x_eq)
    full = gibbs_equilibrium(2500.0, 50e5, 0.9)
    assert no_run["ex.x_NO"][-1] == pytest.approx(full["NO"], rel=0.02)


def test_co_relaxes_exponentially_at_fixed_state():
    # 1800 K: CO burns out in a fraction of a millisecond while NO hardly forms
    T, p = 1800.0, 50e5
    s = bt.Component("parcel")
    s.ex = ExhaustKinetics("ex", phi=0.9, x_CO_start=0.01)
    res = bt.simulate(s, 1e-3, dt=1e-6, inputs={"ex.T": T, "ex.p": p}, rtol=1e-10, atol=1e-15)
    assert res.final("ex.x_NO") < 1e-6
    x = equilibrium_fractions(T, p, 0.9, x_NO=0.0)
    c = p / (R_UNIVERSAL * T)
    k1 = 6.76e10 * 1e-6 * math.exp(T / 1102.0)
    k2 = 2.5e12 * 1e-6 * math.exp(-24055.0 / T)
    rate = (k1 * float(x["OH"]) + k2 * float(x["O2"])) * c  # 1/s
    assert 1e3 < rate < 1e6  # resolved by the output grid
    x_eq = float(x["CO"])
    analytic = x_eq + (0.01 - x_eq) * np.exp(-rate * res.t)
    assert np.max(np.abs(res["ex.x_CO"] - analytic)) < 1e-6 * 0.01


# -- the example ---------------------------------------------------------------------------

def test_engine_cycle_example_main():  # about 5 s
    from benchtwin.examples import engine_cycle
    normal, poor = engine_cycle.main()
    assert poor["p_max_bar"] > normal["p_max_bar"]
