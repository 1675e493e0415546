"""Bad input to the modelling and simulation API: a benchtwin error that names what is
wrong, never a hang, a bare CasADi or numpy error, or a silently wrong result."""

import math

import numpy as np
import pytest

import benchtwin as bt
from benchtwin.errors import InputError
from benchtwin.library.thermal import HeatCapacitor, ThermalConductor

from models import rc_circuit as rc


@pytest.mark.parametrize("grid, words", [
    ([0.0, 5.0, math.nan, 25.0], "t[2] is nan"),     # gave 0 K after the NaN
    ([0.0, 5.0, math.inf], "t[2] is inf"),           # hung in the integrator
    ([0.0, 5.0, 5.0, 25.0], "t[2] is 5.0, after 5.0"),
])
def test_an_output_grid_of_non_finite_or_repeated_times_is_refused(grid, words):
    with pytest.raises(InputError, match=words.replace("[", r"\[").replace("]", r"\]")):
        bt.simulate(rc(), 25.0, t=grid)


@pytest.mark.parametrize("kw, words", [
    ({"t_end": math.inf}, "must be finite"),         # hung without dt, overflowed with it
    ({"t_end": math.inf, "dt": 1.0}, "must be finite"),
    ({"t_end": 25.0, "dt": 1e-9}, "output points"),  # a 186 GiB allocation
    ({"t_end": 1e12, "dt": 1.0}, "give a larger dt"),
])
def test_a_horizon_without_end_or_with_too_many_points_is_refused(kw, words):
    with pytest.raises(InputError, match=words):
        bt.simulate(rc(), **kw)


def test_a_table_time_that_is_not_a_number_is_refused():
    with pytest.raises(InputError, match="the time at row 1 is nan"):
        bt.Table([0.0, math.nan, 10.0], [300.0, 350.0, 400.0])
    with pytest.raises(InputError, match="the time at row 2 is inf"):
        bt.Table([0.0, 5.0, math.inf], [300.0, 350.0, 400.0])


def test_a_grid_that_is_fine_still_runs():
    res = bt.simulate(rc(), 25.0, t=np.linspace(0.0, 25.0, 6))
    assert res["mass.T"][-1] == pytest.approx(300.0 + 100.0 * math.exp(-5.0), rel=1e-5)


def test_a_system_changed_after_a_build_is_built_again():
    from benchtwin.components.component import set_parameters
    s = rc()
    first = bt.build(s)
    assert bt.build(s) is first  # unchanged: the cached build
    # a part and a connection added after the first run (gave the old system's 300.67 K)
    def add_extra(system):
        system.extra = HeatCapacitor("extra", C=10.0, T_start=600.0)
        bt.connect(system.extra.port, system.wall.port_a)
        return system

    res = bt.simulate(add_extra(s), 25.0, dt=1.0)
    assert bt.build(s) is not first and "extra.T" in res.paths
    fresh = bt.simulate(add_extra(rc()), 25.0, dt=1.0)
    assert res["mass.T"][-1] == pytest.approx(fresh["mass.T"][-1], rel=1e-9)
    # 20 J/K on 2 W/K from one of the starts (the two bodies share a node): not rc's
    assert abs(res["mass.T"][-1] - (300.0 + 100.0 * math.exp(-5.0))) > 5.0
    # a parameter value set on the system after a build (gave the old value's result)
    s = rc()
    bt.simulate(s, 25.0, dt=1.0)
    set_parameters(s, {"wall.G": 0.0})
    assert bt.simulate(s, 25.0, dt=1.0)["mass.T"][-1] == pytest.approx(400.0, rel=1e-12)


def test_a_change_deep_in_a_subsystem_reaches_the_root():
    outer = bt.Component("outer")
    outer.inner = rc("inner")
    first = bt.build(outer)
    outer.inner.wall.parameters["G"].value = 4.0  # straight on the declaration, two levels down
    assert bt.build(outer) is not first
    res = bt.simulate(outer, 1.0, dt=0.5)
    assert res["inner.mass.T"][-1] == pytest.approx(300.0 + 100.0 * math.exp(-0.4), rel=1e-5)


class Falling(bt.Component):
    """x' = -x from 1; ``event`` is called with the arguments given."""

    def __init__(self, name, **event):
        super().__init__(name)
        self.x = self.variable("x", start=1.0)
        self.y = self.variable("y")
        self.mode = self.discrete("mode")
        if event:
            self.event(**{k: (v(self) if callable(v) else v) for k, v in event.items()})

    def equations(self):
        return [bt.der(self.x) == -self.x, self.y == 2 * self.x]


@pytest.mark.parametrize("event, words", [
    ({"condition": lambda c: c.x < 0.5}, "is a comparison"),          # never fired
    ({"condition": lambda c: c.x - 0.5, "direction": "down"}, "direction must be"),
    ({"condition": lambda c: c.x - 0.5, "reinit": {"x": 1.0}}, "reinit names 'x'"),
    ({"condition": lambda c: c.x - 0.5, "update": lambda c: {c.x: 1.0}}, "not a discrete"),
    ({"condition": "x - 0.5"}, "is not an expression"),
])
def test_an_event_that_could_never_work_is_refused_where_it_is_declared(event, words):
    from benchtwin.errors import ModelDefinitionError
    with pytest.raises(ModelDefinitionError, match=words):
        Falling("f", **event)


def test_an_event_that_reinitializes_an_algebraic_variable_names_it():
    from benchtwin.errors import ModelDefinitionError
    s = bt.Component("s")
    s.f = Falling("f", condition=lambda c: c.x - 0.5, reinit=lambda c: {c.y: 0.0})
    with pytest.raises(ModelDefinitionError, match=r"reinitializes f\.y, which is not a state"):
        bt.build(s)


def test_a_falling_crossing_written_as_a_difference_fires_once():
    s = bt.Component("s")
    s.f = Falling("f", condition=lambda c: c.x - 0.5, direction=-1,
                  update=lambda c: {c.mode: 1.0})
    res = bt.simulate(s, 2.0, dt=0.1)
    assert res.stats["events"] == 1 and res["f.mode"][-1] == 1.0


class FixedAsked(bt.Component):
    def __init__(self, name, x_fixed=None, y_fixed=None):
        super().__init__(name)
        self.x = self.variable("x", start=1.0, fixed=x_fixed)
        self.y = self.variable("y", start=5.0, fixed=y_fixed)

    def equations(self):
        return [bt.der(self.x) == -self.x, self.y == 2 * self.x]


def test_a_fixed_start_the_build_cannot_honour_is_warned_of():
    from benchtwin.errors import InitialValueWarning
    s = bt.Component("s")
    s.c = FixedAsked("c", y_fixed=True)
    with pytest.warns(InitialValueWarning, match=r"determines c\.y: the start value is only"):
        res = bt.simulate(s, 1.0, dt=0.5)
    assert res["c.y"][0] == pytest.approx(2.0)  # the equation's value, not the start
    s = bt.Component("s")
    s.c = FixedAsked("c", x_fixed=False)
    with pytest.warns(InitialValueWarning, match=r"fixed=False on the state\(s\) c\.x"):
        res = bt.simulate(s, 1.0, dt=0.5)
    assert res["c.x"][0] == 1.0


def test_names_that_would_read_as_paths_or_replace_parts_are_refused():
    from benchtwin.errors import ModelDefinitionError

    class Dotted(bt.Component):
        def __init__(self, name, var):
            super().__init__(name)
            self.port = self.port("port", bt.THERMAL)
            self.v = self.variable(var)

    with pytest.raises(ModelDefinitionError, match="'port.T' is not a valid name"):
        Dotted("d", "port.T")
    with pytest.raises(ModelDefinitionError, match="'1st' is not a valid name"):
        Dotted("d", "1st")
    s = rc()
    with pytest.raises(ModelDefinitionError, match="named 'mass' is placed already"):
        s.mass = HeatCapacitor("mass", C=1.0)
    with pytest.raises(ModelDefinitionError, match="under the name 'mass'"):
        s.mass2 = s.mass
    assert set(s.children) == {"mass", "wall", "ambient"}


def test_equations_with_symbols_the_system_does_not_declare_name_them():
    import casadi as ca

    from benchtwin.errors import ModelDefinitionError
    q = ca.SX.sym("q")
    stray = HeatCapacitor("stray", C=5.0)

    class Uses(bt.Component):
        def __init__(self, name, extra):
            super().__init__(name)
            self.x = self.variable("x", start=1.0)
            self.extra = extra

        def equations(self):
            return [bt.der(self.x) == -self.x + self.extra]

    for extra, words in ((q, r"q \(declared by no component\)"),
                         (stray.T, r"stray\.T \(declared by 'stray', which is not part")):
        s = bt.Component("s")
        s.u = Uses("u", extra)
        with pytest.raises(ModelDefinitionError, match=words) as info:
            bt.build(s)
        assert "used in: u: 0 = " in str(info.value)  # the equation, with its component


def test_messages_name_a_renamed_component_by_its_place_not_its_constructor_name():
    # a symbol keeps the name it was made with ('tank.T'); the attribute renamed the part
    import casadi as ca

    from benchtwin.errors import ModelDefinitionError

    class Tank(bt.Component):
        def __init__(self, name="tank"):
            super().__init__(name)
            self.T = self.variable("T", start=300.0, unit="K")
            self.k = self.parameter("k", 1.0, unit="1/s")

        def equations(self):
            return [bt.der(self.T) == -self.k * self.T + ca.SX.sym("stray")]

    s = bt.Component("s")
    s.hot = Tank()
    with pytest.raises(ModelDefinitionError) as info:
        bt.build(s)
    text = str(info.value)
    assert "hot: 0 = (der(hot.T)-(stray-(hot.k*hot.T)))" in text, text
    assert "tank" not in text
    # two parts built under one default name: their symbols share a name, not a path
    two = bt.Component("two")
    two.a, two.b = HeatCapacitor("c", C=5.0), HeatCapacitor("c", C=5.0)
    two.g = ThermalConductor("g", G=1.0)
    bt.connect(two.a.port, two.g.port_a)
    bt.connect(two.g.port_b, two.b.port)
    texts = {e.describe() for e in bt.flatten(two).equations}
    assert "b: 0 = ((b.C*der(b.T))-b.port.Q_flow)" in texts
    assert "connect(b.port, g.port_b) (T equal): 0 = (g.port_b.T-b.port.T)" in texts
    from benchtwin.components.variables import expression_text
    assert expression_text(two.a.T - two.b.T) == "(a.T-b.T)"  # both symbols named c.T


def test_simulate_arguments_of_the_wrong_kind_are_named():
    s = rc()
    with pytest.raises(InputError, match="takes a Component or a CompiledSystem, got str"):
        bt.simulate("rc", 1.0)
    with pytest.raises(InputError, match="params must map parameter paths to values"):
        bt.simulate(s, 1.0, params=[("wall.G", 4.0)])
    with pytest.raises(InputError, match="did you mean wall.G"):
        bt.simulate(s, 1.0, params={"wall.g": 4.0})
    with pytest.raises(InputError, match="solver must be 'idas' or 'cvodes', got 'IDAS'"):
        bt.simulate(s, 1.0, solver="IDAS")
    # the keyword form set_parameters reads is read here too
    res = bt.simulate(s, 1.0, dt=0.5, params={"wall__G": 4.0})
    assert res["mass.T"][-1] == pytest.approx(300.0 + 100.0 * math.exp(-0.4), rel=1e-5)


def test_cvodes_is_refused_for_a_system_with_algebraic_unknowns():
    from bench import ladder
    with pytest.raises(InputError, match="'cvodes' integrates ODEs only; this system keeps"):
        bt.simulate(ladder.cooling_ladder(2), 1.0, solver="cvodes",
                    inputs=ladder.LADDER_INPUTS)


def test_steady_state_names_an_input_it_does_not_know():
    from benchtwin.library.thermal import PrescribedTemperature
    s = bt.Component("s")
    s.m = HeatCapacitor("m", C=1.0)
    s.w = ThermalConductor("w", G=1.0)
    s.amb = PrescribedTemperature("amb")
    bt.connect(s.m.port, s.w.port_a)
    bt.connect(s.w.port_b, s.amb.port)
    paths = bt.build(s).info.u_paths
    with pytest.raises(InputError, match="no input named 'amb.t'"):
        bt.steady_state(s, inputs={"amb.t": 350.0})
    with pytest.raises(InputError, match="must be a constant number, got 'hot'"):
        bt.steady_state(s, inputs={paths[0]: "hot"})


def test_what_equations_returns_and_how_declarations_are_made_is_checked():
    from benchtwin.errors import ModelDefinitionError

    def system_of(cls):
        s = bt.Component("s")
        s.c = cls("c")
        return s

    class NoReturn(bt.Component):
        def __init__(self, name):
            super().__init__(name)
            self.x = self.variable("x")

        def equations(self):
            [self.x == 1.0]  # noqa: B018 - the missing return is the point

    class Bare(NoReturn):
        def equations(self):
            return self.x == 1.0

    class Sizes(bt.Component):
        def __init__(self, name):
            super().__init__(name)
            self.a = self.variable("a")
            self.b = self.variable("b")

        def equations(self):
            import casadi as ca
            return [ca.vertcat(self.a, self.b) == ca.vertcat(1.0, 2.0, 3.0)]

    for cls, words in ((NoReturn, "c: equations\\(\\) returned None"),
                       (Bare, "returned one expression, not a list"),
                       (Sizes, "c: equations\\(\\): Dimension mismatch")):
        with pytest.raises(ModelDefinitionError, match=words):
            bt.build(system_of(cls))

    class Declares(bt.Component):
        def __init__(self, name, call):
            super().__init__(name)
            call(self)

    for call, words in ((lambda c: c.variable("x", start=None), "start and nominal must be"),
                        (lambda c: c.variable("x", start=math.nan), "start is NaN"),
                        (lambda c: c.parameter("k", 1.0, min="zero"), "min and max must be"),
                        (lambda c: c.parameter("k", 1.0, min=5.0, max=2.0), "is empty"),
                        (lambda c: c.variable(3), "'3' is not a valid name"),
                        (lambda c: c.port("p", "termal"), "'termal' is not a port domain")):
        with pytest.raises(ModelDefinitionError, match=words):
            Declares("d", call)
    assert Declares("d", lambda c: c.port("p", "thermal")).p.domain is bt.THERMAL

    class Forgot(bt.Component):
        def __init__(self, name):
            self.x = self.variable("x")

    with pytest.raises(ModelDefinitionError, match="call super\\(\\).__init__\\(name\\) first"):
        Forgot("f")


def test_small_mistakes_are_named():
    from benchtwin.errors import ConnectionError_
    s = rc()
    with pytest.raises(ConnectionError_, match="port mass.port is given twice"):
        bt.connect(s.mass.port, s.mass.port)
    stray = HeatCapacitor("stray", C=5.0)
    with pytest.raises(ConnectionError_, match=r"mass\.port, stray\.port belong to components"):
        bt.connect(s.mass.port, stray.port)
    with pytest.raises(InputError, match="rtol must be below 1"):
        bt.simulate(s, 1.0, rtol=10.0)
    with pytest.raises(InputError, match="system empty has no variables"):
        bt.simulate(bt.Component("empty"), 1.0)
    assert bt.der([s.mass.T]).shape == (1, 1)  # a list: each entry's derivative


def test_values_that_are_not_finite_numbers_are_named():
    from benchtwin.errors import ParameterRangeError
    s = rc()
    with pytest.raises(ParameterRangeError, match="G must be a finite number, got inf"):
        bt.simulate(s, 1.0, params={"wall.G": math.inf})
    with pytest.raises(ParameterRangeError, match="C must be a finite number"):
        HeatCapacitor("m", C=math.inf)
    with pytest.raises(InputError, match=r"x0\['mass.T'\] must be a number, got 'hot'"):
        bt.simulate(s, 1.0, x0={"mass.T": "hot"})
    with pytest.raises(InputError, match="t_end must be numbers of seconds"):
        bt.simulate(s, None)
    with pytest.raises(InputError, match="output times t must be numbers"):
        bt.simulate(s, 1.0, t=["a", "b"])


def test_nan_values_in_a_result_are_warned_of_by_name():
    from benchtwin.errors import NaNWarning

    class Root(bt.Component):
        def __init__(self, name):
            super().__init__(name)
            self.x = self.variable("x", start=1.0)
            self.y = self.variable("y")

        def equations(self):
            import casadi as ca
            return [bt.der(self.x) == -self.x, self.y == ca.sqrt(self.x - 5.0)]

    s = bt.Component("s")
    s.c = Root("c")
    res = bt.simulate(s, 1.0, dt=0.5)
    with pytest.warns(NaNWarning, match=r"c\.y \(from t = 0 s\)"):
        assert np.isnan(res["c.y"]).all()
    assert res["c.x"][-1] == pytest.approx(math.exp(-1.0), rel=1e-6)


def test_a_horizon_beside_output_times_that_end_elsewhere_is_refused():
    with pytest.raises(InputError, match="t_end = 10.0 but the output times t end at 25 s"):
        bt.simulate(rc(), 10.0, t=[0.0, 5.0, 25.0])


def test_a_steady_state_that_does_not_exist_names_the_worst_row():
    from benchtwin.errors import InitializationError
    from benchtwin.library.thermal import PrescribedHeatFlow
    s = bt.Component("s")
    s.m = HeatCapacitor("m", C=1.0)
    s.q = PrescribedHeatFlow("q")
    bt.connect(s.m.port, s.q.port)
    path = bt.build(s).info.u_paths[0]
    # a body heated at a constant rate warms for ever: der(m.T) = Q / C at any T (this was
    # CasADi's "the jacobian is structurally rank-deficient")
    with pytest.raises(InitializationError, match=r"no steady state: der\(m\.T\) cannot"):
        bt.steady_state(s, inputs={path: 10.0})
    # a steady state that structure allows but no real value satisfies names the worst row
    class NoRoot(bt.Component):
        def __init__(self, name):
            super().__init__(name)
            self.x = self.variable("x", start=1.0)

        def equations(self):
            return [bt.der(self.x) == -(self.x * self.x + 1.0)]

    s = bt.Component("s")
    s.c = NoRoot("c")
    with pytest.raises(InitializationError, match=r"worst: der\(c\.x\) = -"):
        bt.steady_state(s)
    assert bt.steady_state(rc())["mass.T"] == pytest.approx(300.0)


def test_a_result_is_read_by_variable_path():
    res = bt.simulate(rc(), 5.0, dt=0.5)
    with pytest.raises(TypeError, match="indexed by variable path, as res"):
        res[3]  # gave "unsupported operand type(s) for +: 'int' and 'str'"
    with pytest.raises(InputError, match="plot.. needs the variables to plot"):
        res.plot()  # drew empty axes, and matplotlib warned of a legend without labels


def test_what_is_not_a_system_is_named_by_each_entry_point():
    # build(42) and flatten(42) ended in AttributeErrors about __dict__ and walk
    for call, words in ((lambda: bt.build(42), "build() takes a Component, got int 42"),
                        (lambda: bt.flatten("rc"), "flatten() takes a Component, got str"),
                        (lambda: bt.steady_state(None), "steady_state() takes a Component"),
                        (lambda: bt.check_units(3.0), "check_units() takes a Component")):
        with pytest.raises(InputError, match=words.replace("(", r"\(").replace(")", r"\)")):
            call()
    built = bt.build(rc())
    with pytest.raises(InputError, match="built already"):
        bt.build(built)
    assert bt.check_units(built).consistent  # the system it was built of, as written


def test_the_other_entry_points_name_what_is_not_a_system_and_exports_take_one():
    from benchtwin.io.graph import component_graph, equation_graph
    from benchtwin.io.latex import latex_document, markdown_document
    from benchtwin.solver import Simulator
    from benchtwin.studies import Study, grid
    for call, words in ((lambda: bt.structure(42), "structure() takes the FlatModel"),
                        (lambda: Simulator(42), "Simulator() takes a CompiledSystem"),
                        (lambda: Study(42, grid(**{"a.b": [1.0]}), 1.0), "a study takes"),
                        (lambda: latex_document("rc"), "latex_document() takes a Component"),
                        (lambda: equation_graph(None), "equation_graph() takes a Component")):
        with pytest.raises(InputError, match=words.replace("(", r"\(").replace(")", r"\)")):
            call()
    # the exports take the system as the user holds it, built or not
    system = rc()
    assert equation_graph(system).number_of_nodes() == \
        equation_graph(bt.build(system)).number_of_nodes() > 0
    assert component_graph(system).number_of_nodes() > 0
    assert latex_document(system) == latex_document(bt.flatten(system))
    assert "mass" in markdown_document(bt.build(system))


def _pump_loop(drive_pump):
    from benchtwin import Component, connect
    from benchtwin.library.thermofluid import WATER_GLYCOL, ExpansionTank, Pipe, Pump
    s = Component("loop")
    s.tank = ExpansionTank("tank", p=1.5e5)
    s.pump = Pump("pump", H0=10.0, n0=3000.0, kH=1e6, eta=0.6, medium=WATER_GLYCOL)
    s.pipe = Pipe("pipe", V=1e-3, K=1e9, medium=WATER_GLYCOL, T_start=300.0)
    connect(s.tank.port, s.pump.port_a, s.pipe.port_b)
    connect(s.pump.port_b, s.pipe.port_a)
    if drive_pump:
        connect(s.input("n", unit="rpm", start=2000.0), s.pump.n)
    return s


def test_an_inner_input_nothing_drives_warns_with_its_start_value():
    import warnings
    from benchtwin.errors import OpenInputWarning
    with pytest.warns(OpenInputWarning, match=r"pump\.n = 0 rpm.*inputs=\{'pump\.n': \.\.\.\}"):
        res = bt.simulate(_pump_loop(False), 10.0)
    assert res.final("pipe.m_flow") == 0.0  # what the warning is about: a pump standing
    with warnings.catch_warnings():
        warnings.simplefilter("error", OpenInputWarning)
        # given by path, it is an input like any other
        given = bt.simulate(_pump_loop(False), 10.0, inputs={"pump.n": 2000.0})
        # the system's own input keeps its declared start without a word
        own = bt.simulate(_pump_loop(True), 10.0)
    assert given.final("pipe.m_flow") == pytest.approx(own.final("pipe.m_flow"), rel=1e-9)
    assert own.final("pipe.m_flow") > 0.1


def test_a_steady_state_warns_of_an_inner_input_nothing_drives_too():
    from benchtwin.errors import OpenInputWarning
    with pytest.warns(OpenInputWarning, match=r"in the steady state: pump\.n = 0 rpm"):
        bt.steady_state(_pump_loop(False))


@pytest.mark.parametrize("write", ["if", "max", "chained"])
def test_a_python_if_on_a_variable_is_named_with_the_symbolic_way_to_write_it(write):
    from benchtwin import THERMAL, Component, der
    from benchtwin.errors import ModelDefinitionError

    class Switched(Component):
        def __init__(self, name):
            super().__init__(name)
            self.port = self.port("port", THERMAL)
            self.T = self.variable("T", start=350.0, unit="K")

        def equations(self):
            if write == "if":
                q = 1.0 if self.T > 300.0 else 0.0
            elif write == "max":
                q = max(self.T - 300.0, 0.0)
            else:
                q = 1.0 if 300.0 < self.T < 400.0 else 0.0
            return [self.port.T == self.T, 10.0 * der(self.T) == self.port.Q_flow + q]

    s = Component("s")
    # said where the part is placed: its balance check is the first call of equations()
    with pytest.raises(ModelDefinitionError, match=r"(?s)part: equations\(\) used a symbolic "
                                                   r"expression where Python needs True.*"
                                                   r"ca\.if_else") as err:
        s.part = Switched("part")
    assert "Traceback" not in str(err.value) and "sx_elem" not in str(err.value)
