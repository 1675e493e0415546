"""Index reduction (Pantelides + dummy derivatives) checked against physics.

Each system has index > 1 as the user writes it; the tests assert the
physics it must reproduce: a pendulum's length and energy, and CasADi's own
index reduction of it; the equivalent inertia of a geared pair; the
exponential approach of two inertive pipes to their steady flow.
"""

import casadi as ca
import numpy as np
import pytest

from benchtwin import HYDRAULIC, ROTATIONAL, Component, build, connect, der, simulate
from benchtwin.errors import StructuralError
from benchtwin.library.mechanical import ConstantSpeed, Damper, Fixed, IdealGear, Inertia
from benchtwin.solver.pantelides import format_report

G = 9.81  # m/s2


# -- the Cartesian pendulum (index 3) -------------------------------------------
class Pendulum(Component):
    """Point mass on a massless rod of length L, in Cartesian coordinates.

    States as the user writes them: ``x, y, vx, vy``; ``lam`` is the rod
    force per unit length (N/m), fixed by the constraint ``x^2 + y^2 = L^2``.
    """

    def __init__(self, name, *, L, m, phi0, keep_x=None):
        super().__init__(name)
        self.L = self.parameter("L", L, unit="m", min=1e-9)
        self.m = self.parameter("m", m, unit="kg", min=1e-9)
        self.g = self.parameter("g", G, unit="m/s2")
        self.x = self.variable("x", start=L * np.sin(phi0), unit="m", fixed=keep_x)
        self.y = self.variable("y", start=-L * np.cos(phi0), unit="m")
        self.vx = self.variable("vx", unit="m/s", fixed=keep_x)
        self.vy = self.variable("vy", unit="m/s")
        self.lam = self.variable("lam", start=m * G / L, unit="N/m")

    def equations(self):
        return [
            der(self.x) == self.vx,
            der(self.y) == self.vy,
            # momentum balance, rod force along the rod
            self.m * der(self.vx) == -self.lam * self.x,
            self.m * der(self.vy) == -self.lam * self.y - self.m * self.g,
            # rigid rod
            self.x ** 2 + self.y ** 2 == self.L ** 2,
        ]


L_ROD, MASS, PHI0 = 1.0, 2.0, np.pi / 6


def _pendulum():
    system = Component("pendulum_test")
    system.pend = Pendulum("pend", L=L_ROD, m=MASS, phi0=PHI0)
    return system


def _casadi_pendulum(grid, rtol):
    """The same pendulum reduced by ``casadi.dae_reduce_index``, integrated by IDAS."""
    x, y, vx, vy, dx, dy, dvx, dvy, lam = (ca.SX.sym(n) for n in
                                           ("x", "y", "vx", "vy", "dx", "dy", "dvx", "dvy", "lam"))
    alg = ca.vertcat(dx - vx, dy - vy, MASS * dvx + lam * x, MASS * dvy + lam * y + MASS * G,
                     x ** 2 + y ** 2 - L_ROD ** 2)
    dae = {"x_impl": ca.vertcat(x, y, vx, vy), "dx_impl": ca.vertcat(dx, dy, dvx, dvy),
           "z": lam, "alg": alg}
    reduced, stats = ca.dae_reduce_index(dae)
    semi, to_orig, _ = ca.dae_map_semi_expl(dae, reduced)
    # consistent start: x and vx imposed (-1), the rest solved
    strength = {"x_impl": ca.DM([-1, 0, -1, 0]), "dx_impl": ca.DM.zeros(4), "z": ca.DM(0)}
    init = ca.dae_init_gen(dae, reduced, "ipopt", strength,
                           {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"})
    xz0 = init(x_impl=ca.DM([L_ROD * np.sin(PHI0), -L_ROD * np.cos(PHI0), 0, 0]),
               dx_impl=0, z=0)
    F = ca.integrator("ref", "idas", semi, grid[0], list(grid[1:]),
                      {"reltol": rtol, "abstol": 1e-2 * rtol})
    sol = F(x0=xz0["x0"], z0=xz0["z0"])
    orig = np.array(to_orig(xf=sol["xf"], zf=sol["zf"])["x_impl"])
    x0 = np.array(to_orig(xf=xz0["x0"], zf=xz0["z0"])["x_impl"]).ravel()
    return stats["index"], np.column_stack([x0, orig])


def test_pendulum_keeps_length_and_energy_and_matches_casadi():
    rtol, t_end = 1e-9, 3.0
    system = _pendulum()
    res = simulate(system, t_end, dt=0.01, rtol=rtol, atol=1e-2 * rtol)
    x, y, vx, vy = (res[f"pend.{n}"] for n in ("x", "y", "vx", "vy"))

    # the constraint is an algebraic equation of the reduced system: held to the Newton tolerance
    assert np.max(np.abs(np.hypot(x, y) - L_ROD)) < 1e-6 * L_ROD
    assert np.max(np.abs(x * vx + y * vy)) < 1e-6 * L_ROD  # velocity along the rod is zero

    # no friction: energy is conserved up to the integrator's global error, a few local
    # tolerances (measured 2.4 rtol at rtol = 1e-9, 0.4 rtol at 1e-7): allow 30 rtol
    energy = 0.5 * MASS * (vx ** 2 + vy ** 2) + MASS * G * y
    scale = MASS * G * L_ROD
    assert np.max(np.abs(energy - energy[0])) < 30 * rtol * scale

    # it swings: released at 30 degrees, it reaches -30 degrees within a period
    period = 2 * np.pi * np.sqrt(L_ROD / G) * (1 + PHI0 ** 2 / 16)
    assert res.t[-1] > period
    assert np.min(x) == pytest.approx(-L_ROD * np.sin(PHI0), rel=1e-4)

    # CasADi's own index reduction of the same equations (no dummy derivatives: all four
    # states kept, constraint drifting), integrated by IDAS at the same tolerance; the two
    # differ by both global errors (measured 7 rtol in speed units at rtol = 1e-9)
    index, ref = _casadi_pendulum(res.t, rtol)
    assert index == 3
    for k, path in enumerate(("pend.x", "pend.y", "pend.vx", "pend.vy")):
        assert np.max(np.abs(res[path] - ref[k])) < 100 * rtol * np.sqrt(G * L_ROD), path


def test_pendulum_report_and_index_one():
    csys = build(_pendulum())
    sdae = csys.sdae
    rep = sdae.stats["index_reduction"]
    assert rep["index"] == 3
    times = {d["equation"].split(": 0 = ")[1]: d["times"] for d in rep["differentiated"]}
    assert times == {"((sq(pend.x)+sq(pend.y))-sq(pend.L))": 2,
                     "(der(pend.x)-pend.vx)": 1, "(der(pend.y)-pend.vy)": 1}
    # two degrees of freedom: one position and one velocity stay states; at 30 degrees
    # |y| > |x|, so y is the one computed from the constraint
    assert rep["states"] == ["pend.x", "pend.vx"]
    assert set(rep["dummy_states"]) == {"pend.y", "pend.vy"}
    assert len(rep["dummy_derivatives"]) == 4 == sdae.stats["dummy_derivatives"]
    assert sdae.x_paths == ["pend.x", "pend.vx"]
    text = format_report(rep)
    assert "differentiated 2x: pend: 0 = ((sq(pend.x)+sq(pend.y))-sq(pend.L))" in text
    assert "pend.y" in text and "der(pend.vy)" in text

    # index 1: d alg / d z is non-singular at the consistent initial point
    init = simulate(csys, 0.01, dt=0.01).init
    z0 = np.array([init.solved[p] for p in sdae.z_paths])
    x0 = np.array([init.fixed[p] for p in sdae.x_paths])
    jac = ca.Function("J", [csys.x, csys.z, csys.p, csys.u],
                      [ca.jacobian(ca.vertcat(*sdae.alg), csys.z)])
    J = np.array(jac(x0, z0, sdae.p_values, sdae.u_start))
    assert np.linalg.cond(J) < 1e8


def test_fixed_start_steers_the_static_state_choice():
    """Released at 60 degrees, |x| > |y| at the start, so by the pivots alone x would be
    computed from the constraint, which is singular where the pendulum passes the bottom
    (x = 0). ``fixed=True`` on x and vx asks to keep them as states; y = -sqrt(L^2 - x^2)
    stays regular over the whole swing (|y| >= L cos 60)."""
    phi0, rtol = np.pi / 3, 1e-9
    for keep_x, states in ((None, ["pend.y", "pend.vy"]), (True, ["pend.x", "pend.vx"])):
        system = Component("pendulum_test")
        system.pend = Pendulum("pend", L=L_ROD, m=MASS, phi0=phi0, keep_x=keep_x)
        assert build(system).sdae.stats["index_reduction"]["states"] == states
    res = simulate(system, 2.0, dt=0.01, rtol=rtol, atol=1e-2 * rtol)
    x, y = res["pend.x"], res["pend.y"]
    assert np.max(np.abs(np.hypot(x, y) - L_ROD)) < 1e-6 * L_ROD
    assert np.min(x) == pytest.approx(-L_ROD * np.sin(phi0), rel=1e-4)  # the full swing


# -- gears: index 2 where a gear joins two inertias ----------------------------------
J1, J2, D, RATIO, W2_0 = 0.2, 0.5, 0.3, 3.0, 10.0  # kg m2, kg m2, N m s/rad, 1, rad/s


def _spin_down(geared):
    system = Component("spin_down")
    system.a = Inertia("a", J=J1, w_start=(RATIO if geared else 1.0) * W2_0)
    system.b = Inertia("b", J=J2, w_start=W2_0)
    system.damper = Damper("damper", d=D)
    system.housing = Fixed("housing")
    if geared:
        system.gear = IdealGear("gear", ratio=RATIO)
        connect(system.a.flange_b, system.gear.flange_a)
        connect(system.gear.flange_b, system.b.flange_a)
    else:
        connect(system.a.flange_b, system.b.flange_a)
    connect(system.b.flange_b, system.damper.flange_a)
    connect(system.damper.flange_b, system.housing.flange)
    return system


@pytest.mark.parametrize("geared", [True, False])
def test_spin_down_has_equivalent_inertia(geared):
    rtol = 1e-9
    system = _spin_down(geared)
    res = simulate(system, 5.0, dt=0.05, rtol=rtol, atol=1e-2 * rtol)
    # kinetic energy 1/2 (J2 + r^2 J1) w_b^2 decays through the damper: d w_b^2
    J_eq = J2 + (RATIO ** 2 if geared else 1.0) * J1
    w_b = W2_0 * np.exp(-D * res.t / J_eq)
    assert np.max(np.abs(res["b.w"] - w_b)) < 10 * rtol * W2_0
    ratio = RATIO if geared else 1.0
    assert np.max(np.abs(res["a.w"] - ratio * res["b.w"])) < 10 * rtol * W2_0
    stats = build(system).sdae.stats
    if geared:
        rep = stats["index_reduction"]
        assert rep["index"] == 2
        assert [d["times"] for d in rep["differentiated"]] == [1]
        assert rep["differentiated"][0]["equation"].startswith("gear: 0 = ")
        # one degree of freedom: one speed is the state, the other follows from the gear
        assert len(rep["states"]) == 1 and len(rep["dummy_states"]) == 1
        assert {rep["states"][0], rep["dummy_states"][0]} == {"a.w", "b.w"}
        assert rep["dummy_derivatives"] == [f"der({rep['dummy_states'][0]})"]
    else:
        # rigidly joined inertias are one state after alias elimination: no index reduction
        assert "index_reduction" not in stats and stats["states"] == 1


def _gear_train(n):
    """n inertias joined by n - 1 gears, the last one damped to the housing."""
    system = Component("train")
    ratios = [1.0 + 0.05 * (k % 3) for k in range(n)]  # ratios[k]: gear in front of inertia k
    speed = [W2_0] * n
    for k in range(n - 2, -1, -1):  # consistent start speeds, w_(k) = r_(k+1) w_(k+1)
        speed[k] = ratios[k + 1] * speed[k + 1]
    prev = None
    for k in range(n):
        inertia = Inertia(f"i{k}", J=J1 * (1 + k % 2), w_start=speed[k])
        setattr(system, f"i{k}", inertia)
        if prev is not None:
            gear = IdealGear(f"g{k}", ratio=ratios[k])
            setattr(system, f"g{k}", gear)
            connect(prev.flange_b, gear.flange_a)
            connect(gear.flange_b, inertia.flange_a)
        prev = inertia
    system.damper = Damper("damper", d=D)
    system.housing = Fixed("housing")
    connect(prev.flange_b, system.damper.flange_a)
    connect(system.damper.flange_b, system.housing.flange)
    # inertia of the train seen from the last shaft: sum of J_k (w_k / w_last)^2
    J_eq = sum(J1 * (1 + k % 2) * (speed[k] / speed[-1]) ** 2 for k in range(n))
    return system, J_eq


@pytest.mark.parametrize("dense_max", [150, 4])
def test_gear_train_dense_and_sparse_state_choice(monkeypatch, dense_max):
    """A train of 30 geared inertias is one differentiated block of 29 gear equations;
    the state choice is dense pivoted QR below ``DENSE_MAX`` equations, a sparse
    maximum-product transversal with an LU check above it: both must give the
    exponential spin-down with the train's equivalent inertia."""
    from benchtwin.solver import dummy_derivatives
    monkeypatch.setattr(dummy_derivatives, "DENSE_MAX", dense_max)
    rtol, n = 1e-9, 30
    if dense_max < n:  # the sparse choice must succeed on its own, without the dense fallback
        def no_dense(*args, **kw):
            raise AssertionError("dense fallback used")
        monkeypatch.setattr(dummy_derivatives, "select_columns", no_dense)
    system, J_eq = _gear_train(n)
    res = simulate(system, 5.0, dt=0.1, rtol=rtol, atol=1e-2 * rtol)
    w_last = W2_0 * np.exp(-D * res.t / J_eq)
    assert np.max(np.abs(res[f"i{n - 1}.w"] - w_last)) < 10 * rtol * W2_0
    rep = build(system).sdae.stats["index_reduction"]
    assert len(rep["states"]) == 1 and len(rep["dummy_states"]) == n - 1


def test_inertia_at_constant_speed_becomes_algebraic():
    """A rotor whose speed a source imposes has no state left; it drags a flywheel up to speed."""
    w_fixed, d, J_fly = 50.0, 0.2, 0.4
    system = Component("driven")
    system.motor = ConstantSpeed("motor", w_fixed=w_fixed)
    system.rotor = Inertia("rotor", J=1.0, w_start=w_fixed)
    system.coupling = Damper("coupling", d=d)
    system.flywheel = Inertia("flywheel", J=J_fly)
    connect(system.motor.flange, system.rotor.flange_a)
    connect(system.rotor.flange_b, system.coupling.flange_a)
    connect(system.coupling.flange_b, system.flywheel.flange_a)
    rtol = 1e-9
    res = simulate(system, 5.0, dt=0.05, rtol=rtol, atol=1e-2 * rtol)
    assert np.allclose(res["rotor.w"], w_fixed, rtol=1e-12)
    w_fly = w_fixed * (1 - np.exp(-d * res.t / J_fly))
    assert np.max(np.abs(res["flywheel.w"] - w_fly)) < 10 * rtol * w_fixed
    # the rotor does not accelerate: the motor's torque all goes through the coupling
    tau_motor = d * (w_fixed - w_fly)
    assert np.max(np.abs(res["rotor.flange_a.tau"] - tau_motor)) < 10 * rtol * d * w_fixed
    rep = build(system).sdae.stats["index_reduction"]
    assert rep["states"] == ["flywheel.w"] and rep["dummy_states"] == ["rotor.w"]


class PrescribedSpeed(Component):
    """Speed of ``flange`` from an input signal (test-local)."""

    def __init__(self, name):
        super().__init__(name)
        self.flange = self.port("flange", ROTATIONAL)
        self.w_ref = self.input("w_ref", unit="rad/s")

    def equations(self):
        return [self.flange.w == self.w_ref]


def test_differentiating_an_input_is_a_named_error():
    system = Component("driven")
    system.motor = PrescribedSpeed("motor")
    system.rotor = Inertia("rotor", J=1.0)
    connect(system.motor.flange, system.rotor.flange_a)
    with pytest.raises(StructuralError, match="motor.w_ref") as err:
        build(system)
    assert "time derivative" in str(err.value) and "fix:" in str(err.value)


# -- two pipes with fluid inertia in series ----------------------------------------
RHO = 1000.0  # kg/m3


class PressureBoundary(Component):
    """A fixed pressure ``p0`` (Pa) at ``port``; a pressure reference."""

    def __init__(self, name, *, p0):
        super().__init__(name)
        self.port = self.port("port", HYDRAULIC, reference=True)
        self.p0 = self.parameter("p0", p0, unit="Pa")

    def equations(self):
        return [self.port.p == self.p0]


class MassFlowPipe(Component):
    """Pipe with fluid inertia in mass flow: ``(l/A) der(m_flow) = dp - R m_flow``."""

    def __init__(self, name, *, length, area, R):
        super().__init__(name)
        self.port_a = self.port("port_a", HYDRAULIC)
        self.port_b = self.port("port_b", HYDRAULIC)
        self.length = self.parameter("length", length, unit="m", min=0.0)
        self.area = self.parameter("area", area, unit="m2", min=1e-12)
        self.R = self.parameter("R", R, unit="Pa.s/kg", min=0.0)
        self.m_flow = self.variable("m_flow", unit="kg/s", description="from a to b")

    def equations(self):
        return [
            self.port_a.m_flow == self.m_flow,
            self.port_a.m_flow + self.port_b.m_flow == 0,
            # momentum balance
            self.length / self.area * der(self.m_flow)
            == self.port_a.p - self.port_b.p - self.R * self.m_flow,
        ]


class VolumeFlowPipe(Component):
    """Pipe with fluid inertia in volume flow: ``(rho l/A) der(V_flow) = dp - R V_flow``."""

    def __init__(self, name, *, length, area, R, rho):
        super().__init__(name)
        self.port_a = self.port("port_a", HYDRAULIC)
        self.port_b = self.port("port_b", HYDRAULIC)
        self.length = self.parameter("length", length, unit="m", min=0.0)
        self.area = self.parameter("area", area, unit="m2", min=1e-12)
        self.R = self.parameter("R", R, unit="Pa.s/m3", min=0.0)
        self.rho = self.parameter("rho", rho, unit="kg/m3", min=1e-6)
        self.V_flow = self.variable("V_flow", unit="m3/s", nominal=1e-3, description="from a to b")

    def equations(self):
        return [
            self.port_a.m_flow == self.rho * self.V_flow,
            self.port_a.m_flow + self.port_b.m_flow == 0,
            # momentum balance
            self.rho * self.length / self.area * der(self.V_flow)
            == self.port_a.p - self.port_b.p - self.R * self.V_flow,
        ]


P_IN, P_OUT = 2.0e5, 1.0e5  # Pa
PIPE1 = dict(length=10.0, area=1e-3, R=1e5)     # m, m2, Pa/(kg/s)
PIPE2 = dict(length=10.0, area=4e-4, R=1e8)     # m, m2, Pa/(m3/s)


def _pipes():
    system = Component("pipes")
    system.inlet = PressureBoundary("inlet", p0=P_IN)
    system.outlet = PressureBoundary("outlet", p0=P_OUT)
    system.pipe1 = MassFlowPipe("pipe1", **PIPE1)
    system.pipe2 = VolumeFlowPipe("pipe2", rho=RHO, **PIPE2)
    connect(system.inlet.port, system.pipe1.port_a)
    connect(system.pipe1.port_b, system.pipe2.port_a)
    connect(system.pipe2.port_b, system.outlet.port)
    return system


def test_series_pipes_reach_analytic_steady_flow():
    rtol = 1e-9
    # in mass flow, the two momentum balances add up to one with summed inertance and resistance
    L_sum = PIPE1["length"] / PIPE1["area"] + PIPE2["length"] / PIPE2["area"]   # 1/m
    R_sum = PIPE1["R"] + PIPE2["R"] / RHO                                         # Pa/(kg/s)
    m_ss = (P_IN - P_OUT) / R_sum
    tau = L_sum / R_sum                                                           # 0.175 s
    system = _pipes()
    res = simulate(system, 25 * tau, dt=tau / 20, rtol=rtol, atol=1e-2 * rtol)
    m_exact = m_ss * (1 - np.exp(-res.t / tau))
    # all algebraic unknowns are solved symbolically here, so CVODES integrates one ODE;
    # its BDF global error is some tens of local tolerances (measured 1e2 rtol, proportional
    # to rtol from 1e-6 to 1e-11)
    assert np.max(np.abs(res["pipe1.m_flow"] - m_exact)) < 300 * rtol * m_ss
    assert res.final("pipe1.m_flow") == pytest.approx(m_ss, rel=1e-6)
    assert np.max(np.abs(RHO * res["pipe2.V_flow"] - res["pipe1.m_flow"])) < 10 * rtol * m_ss
    # the junction pressure at steady flow: inlet minus the first pipe's friction
    assert res.final("pipe1.port_b.p") == pytest.approx(P_IN - PIPE1["R"] * m_ss, rel=1e-6)
    rep = build(system).sdae.stats["index_reduction"]
    assert rep["index"] == 2
    assert len(rep["states"]) == 1 and len(rep["dummy_states"]) == 1
    assert {rep["states"][0], rep["dummy_states"][0]} == {"pipe1.m_flow", "pipe2.V_flow"}
    assert rep["differentiated"][0]["equation"].startswith("pipe2")


# -- a second-order equation written directly ----------------------------------------
class Oscillator(Component):
    """``der(der(x)) = -omega^2 x``: a second derivative in the user's equation."""

    def __init__(self, name, *, omega):
        super().__init__(name)
        self.omega = self.parameter("omega", omega, unit="rad/s")
        self.x = self.variable("x", start=1.0, unit="m")

    def equations(self):
        return [der(der(self.x)) == -self.omega ** 2 * self.x]


def test_second_derivative_gives_two_states():
    system = Component("osc")
    system.osc = Oscillator("osc", omega=2.0)
    rtol = 1e-9
    res = simulate(system, 3.0, dt=0.05, rtol=rtol, atol=1e-2 * rtol)
    assert np.max(np.abs(res["osc.x"] - np.cos(2.0 * res.t))) < 100 * rtol
    rep = build(system).sdae.stats["index_reduction"]
    assert rep["differentiated"] == [] and rep["states"] == ["osc.x", "der(osc.x)"]


# -- the structural pass against the textbook algorithm ----------------------------
def _pantelides_textbook(rows, derivative):
    """Pantelides' algorithm as in the 1988 paper: one augmenting path per equation.

    Returns ``B``: ``B[e]`` is the equation that is d/dt of equation ``e``.
    """
    rows, A = [list(r) for r in rows], list(derivative)
    B = [None] * len(rows)
    assign = {}

    def augment(i, ce, cv):
        ce.add(i)
        cand = [j for j in rows[i] if A[j] is None]
        for j in cand:
            if j not in assign:
                assign[j] = i
                return True
        for j in cand:
            if j not in cv:
                cv.add(j)
                if augment(assign[j], ce, cv):
                    assign[j] = i
                    return True
        return False

    for k in range(len(rows)):
        i = k
        while True:
            ce, cv = set(), set()
            if augment(i, ce, cv):
                break
            for j in sorted(cv):
                A[j] = len(A)
                A.append(None)
            for e in sorted(ce):
                B[e] = len(rows)
                rows.append(sorted(set(rows[e]) | {A[j] for j in rows[e] if A[j] is not None}))
                B.append(None)
            for j in cv:
                assign[A[j]] = B[assign.pop(j)]
            i = B[i]
    return B


def _times(B, n):
    out = []
    for e in range(n):
        t = 0
        while B[e] is not None:
            e, t = B[e], t + 1
        out.append(t)
    return out


def _random_dae(rng, n):
    """A random structurally well-posed DAE graph with n unknowns (some of them states)."""
    from benchtwin.solver.matching import maximum_matching
    while True:
        n_states = int(rng.integers(1, n))
        # variables 0..n-1, derivatives n..n+n_states-1 of the first n_states
        derivative = [n + j if j < n_states else None for j in range(n)] + [None] * n_states
        rows = []
        for _ in range(n):
            k = int(rng.integers(1, 4))
            rows.append(sorted(set(rng.choice(n + n_states, size=k, replace=True).tolist())))
        base = [sorted({j - n if j >= n else j for j in r}) for r in rows]
        if len(maximum_matching(base, n)) == n:
            return rows, derivative


def test_pantelides_rounds_match_the_textbook_algorithm():
    from benchtwin.solver.pantelides import pantelides
    rng = np.random.default_rng(7)
    seen_high_index = 0
    for _ in range(300):
        n = int(rng.integers(2, 9))
        rows, derivative = _random_dae(rng, n)
        r = pantelides(rows, derivative)
        expected = _times(_pantelides_textbook(rows, derivative), n)
        assert [r.times_differentiated(i) for i in range(n)] == expected, (rows, derivative)
        # the result is perfectly matched on the highest equations and derivatives
        top = [i for i in range(len(r.rows)) if r.eq_derivative[i] is None]
        assert sorted(r.matching) == top
        assert all(r.derivative[j] is None and j in r.rows[i] for i, j in r.matching.items())
        seen_high_index += max(expected) > 0
    assert seen_high_index > 30  # the sample exercises the differentiation, not only matching


def test_structurally_singular_graph_is_a_named_error():
    from benchtwin.solver.pantelides import pantelides
    # two equations that both constrain the state x only: no differentiation helps
    with pytest.raises(StructuralError, match="(spring law|stop) still cannot be matched after 20"):
        pantelides([[0], [0]], [1, None], name=lambda i: ["spring law", "stop"][i])
