"""Dimensional consistency: unit strings read as dimensions, equations checked with them.

The bundled examples are the physics test: every equation whose dimensions can be
known must balance. Seeded mistakes show that the check sees what it claims to see.
"""

import casadi as ca
import pytest

import benchtwin as bt
from benchtwin.components.units import dimension
from benchtwin.io.examples import load_example
from benchtwin.library.control.continuous import gain_unit
from benchtwin.library.thermal import FixedTemperature, ThermalConductor


@pytest.mark.parametrize("unit, base", [
    ("1", "1"), ("", "1"), ("rad", "1"), ("deg", "1"), ("mg/kg", "1"),
    ("W", "kg.m2/s3 (W)"), ("N.m", "kg.m2/s2 (J)"), ("kPa", "kg/(m.s2) (Pa)"),
    ("J/(kg.K)", "m2/(s2.K)"), ("m3/(s.Pa)", "m4.s/kg"), ("Pa.s2/m6", "kg/m7"),
    ("N.m.s/rad", "kg.m2/s"), ("rpm", "1/s"), ("1/min", "1/s"), ("s-1", "1/s"),
    ("kg/m^3", "kg/m3"), ("mm", "m"), ("W/K", "kg.m2/(s3.K)"),
    ("mH", "kg.m2/(s2.A2)"), ("Ohm.s", "kg.m2/(s2.A2)"), ("uF", "s4.A2/(kg.m2)"),
    ("A.s/V", "s4.A2/(kg.m2)"), ("A.h", "s.A"), ("N.m/A", "kg.m2/(s2.A)"),
    ("V.s/rad", "kg.m2/(s2.A)"),
])
def test_unit_strings_read_as_si_dimensions(unit, base):
    assert dimension(unit).text() == base


@pytest.mark.parametrize("unit", ["m3/s/m^gamma", "ln(Pa.s)", "case", "m/", "furlong"])
def test_a_unit_that_cannot_be_read_is_not_guessed(unit):
    assert dimension(unit) is None


class Mistaken(bt.Component):
    """A heated mass whose equations a parameter turns wrong, one way at a time."""

    def __init__(self, name, mistake):
        super().__init__(name)
        self.port = self.port("port", bt.THERMAL)
        self.C = self.parameter("C", 10.0, unit="J/K")
        self.T = self.variable("T", start=300.0, unit="K")
        self.mistake = mistake

    def equations(self):
        T, Q = self.T, self.port.Q_flow
        balance = {
            None: self.C * bt.der(T) == Q,
            "sides": self.C * bt.der(T) == T,                   # W against K
            "sum": self.C * bt.der(T) == Q + T,                 # W + K
            "exp": self.C * bt.der(T) == Q * ca.exp(T),         # exp of K
            "derivative": self.C * T == Q,                      # J against W
        }[self.mistake]
        return [self.port.T == T, balance]


def _circuit(mistake):
    s = bt.Component("s")
    s.mass = Mistaken("mass", mistake)
    s.wall = ThermalConductor("wall", G=2.0)
    s.ambient = FixedTemperature("ambient", T=300.0)
    bt.connect(s.mass.port, s.wall.port_a)
    bt.connect(s.wall.port_b, s.ambient.port)
    return s


@pytest.mark.parametrize("mistake, words", [
    ("sides", "the two sides: kg.m2/s3 (W) against K"),
    ("sum", "a sum: kg.m2/s3 (W) against K"),
    ("exp", "exp: takes K, which must be dimensionless"),
    ("derivative", "the two sides: kg.m2/s2 (J) against kg.m2/s3 (W)"),
])
def test_a_mistaken_equation_is_named_with_its_dimensions(mistake, words):
    report = bt.check_units(_circuit(mistake))
    assert len(report.problems) == 1, report.describe()
    text = report.problems[0].describe()
    assert text.startswith("mass: 0 = ") and words in text, text
    assert bt.check_units(_circuit(None)).consistent


def test_numbers_take_the_dimension_a_sum_gives_them_and_products_with_them_are_not_known():
    class Offsets(bt.Component):
        def __init__(self, name):
            super().__init__(name)
            self.port = self.port("port", bt.THERMAL)
            self.v = self.variable("v", unit="m/s")
            self.m = self.parameter("m", 2.0, unit="kg")
            self.E = self.variable("E", unit="J")

        def equations(self):
            return [self.port.T - 273.15 == 20.0,                  # a number in a sum
                    self.E == 0.5 * self.m * self.v ** 2 + 1e3,    # 1/2 m v^2: J
                    self.port.Q_flow == 4186.0 * self.v]           # 4186 may carry a unit

    s = bt.Component("s")
    s.offsets = Offsets("offsets")
    report = bt.check_units(s)
    # 1/2 m v^2 and 4186 v are not known: those two equations are checked in part only,
    # and the report says so (the others: the temperature, the unconnected port's flow)
    assert report.consistent and (report.n_full, report.n_checked) == (2, 4)
    assert "2 of them in full" in report.describe()

    class Momentum(Offsets):
        def equations(self):
            return [self.port.T == 293.15, self.E == self.m * self.v,  # kg.m/s is not J
                    self.port.Q_flow == 3.0 * self.v]  # 3 may be 3 W.s/m: not known

    s = bt.Component("s")
    s.wrong = Momentum("wrong")
    report = bt.check_units(s)
    assert [p.operation for p in report.problems] == ["the two sides"], report.describe()
    assert "kg.m2/s2 (J) against kg.m/s" in report.problems[0].describe()


def test_a_mediums_numbers_carry_its_units():
    # rho = 1050 kg/m3 and cp = 3500 J/(kg K) enter equations as numbers (rho cp folded
    # into 3.675e6): known as the medium's, an energy balance without cp is caught
    from benchtwin.library.thermofluid.media import WATER_GLYCOL

    class Volume(bt.Component):
        def __init__(self, name, forget_cp):
            super().__init__(name)
            self.medium, self.forget_cp = WATER_GLYCOL, forget_cp
            self.V = self.parameter("V", 1e-3, unit="m3")
            self.T = self.variable("T", start=300.0, unit="K")
            self.Q = self.variable("Q", unit="W")
            self.m = self.variable("m", unit="kg")

        def equations(self):
            md = self.medium
            heat = md.rho0 * self.V * (1.0 if self.forget_cp else md.cp)
            return [heat * bt.der(self.T) == self.Q, self.Q == 100.0,
                    self.m == md.rho0 * self.V]

    for forget_cp, problems in ((False, []), (True, ["kg.K/s against kg.m2/s3 (W)"])):
        s = bt.Component("s")
        s.volume = Volume("volume", forget_cp)
        report = bt.check_units(s)
        assert [p.describe().splitlines()[-1].split(": ")[-1] for p in report.problems] \
            == problems, report.describe()


def test_a_table_of_values_against_time_is_not_mistaken_for_a_time():
    # a linear table's slopes are numbers with a unit (value per second)
    from benchtwin.library.control.sources import TimeTable
    s = bt.Component("s")
    s.lin = TimeTable("lin", times=[0.0, 1.0, 3.0], values=[0.0, 2.0, 0.0], kind="linear")
    report = bt.check_units(s)  # a slope of -1 folds away: lin.y - (... - (time - 1))
    assert report.consistent and report.n_checked == 0
    assert "slopes are numbers without their unit" in report.unchecked["lin"]


def test_a_mode_flag_may_select_equations_of_two_kinds_but_each_must_balance():
    # the engine friction's stiction: (1 - locked) (tau - f(w)) + locked der(w) = 0
    report = bt.check_units(load_example("engine_step_loading").build())
    assert report.consistent and "friction" not in report.unchecked

    class Stick(bt.Component):
        def __init__(self, name):
            super().__init__(name)
            self.flange = self.port("flange", bt.ROTATIONAL)
            self.locked = self.discrete("locked", 0.0)

        def equations(self):
            w, tau = self.flange.w, self.flange.tau
            return [(1 - self.locked) * (tau - w) + self.locked * bt.der(w) == 0]

    s = bt.Component("s")
    s.stick = Stick("stick")
    problems = bt.check_units(s).problems
    assert len(problems) == 1 and "a difference: kg.m2/s2 (J) against 1/s" in \
        problems[0].describe()


EXAMPLES = ["thermal_rc", "cooling_loop", "engine_coastdown", "engine_cooling",
            "engine_cycle", "engine_exhaust", "engine_frequency_control",
            "engine_step_loading", "indirect_cooling", "parallel_cooling", "pump_dropout",
            "simple_cooling", "electric_pump", "fan_cooling", "engine_genset"]
#: Modelica FluidHeatFlow's classics use its unit medium (every property 1)
UNIT_MEDIUM = {"indirect_cooling", "parallel_cooling", "pump_dropout", "simple_cooling"}


@pytest.mark.parametrize("name", EXAMPLES)
def test_every_bundled_example_balances_its_units(name):
    report = bt.check_units(load_example(name).build())
    assert report.consistent, report.describe()
    # rho = cp = 1 vanish from cp (T - T_ref): those parts' equations are not read, nor
    # a linear table's (its slopes are numbers); the rest are
    media = [p for p, why in report.unchecked.items() if "rho = 1 kg/m3, cp = 1" in why]
    tables = [p for p, why in report.unchecked.items() if "a table's slopes" in why]
    assert sorted(media + tables) == sorted(report.unchecked)
    assert bool(media) == (name in UNIT_MEDIUM) and report.n_checked > 0
    assert report.n_checked > report.n_equations / 3
    # most equations are checked term by term; the thermal RC has no number at all
    assert report.n_checked / 2 < report.n_full <= report.n_checked
    assert name != "thermal_rc" or report.n_full == report.n_checked


def test_a_regulator_gain_has_the_unit_of_output_per_error():
    assert gain_unit("1", "rad/s") == "1/(rad/s)" and gain_unit("W", "K") == "W/K"
    assert gain_unit("1", "1") == "1"
    governor = load_example("engine_frequency_control").build().governor
    assert dimension(governor.parameters["k"].unit).text() == "s"


def test_check_prints_the_unit_report_and_strict_fails_on_a_mix(capsys, tmp_path):
    from benchtwin.cli import main
    assert main(["check", "cooling_loop", "--strict"]) == 0
    assert "units: consistent in all 81 equations" in capsys.readouterr().out
    example = tmp_path / "wrong.py"
    example.write_text(
        "from benchtwin import Component, THERMAL, der\n"
        "class Mass(Component):\n"
        "    def __init__(self, name):\n"
        "        super().__init__(name)\n"
        "        self.port = self.port('port', THERMAL)\n"
        "        self.C = self.parameter('C', 10.0, unit='J/K')\n"
        "        self.T = self.variable('T', start=400.0, unit='K')\n"
        "    def equations(self):\n"
        "        return [self.port.T == self.T, self.C * der(self.T) == self.T]\n"
        "def build():\n"
        "    s = Component('s')\n"
        "    s.mass = Mass('mass')\n"
        "    return s\n"
        "def run(**kw):\n"
        "    raise NotImplementedError  # check does not run it\n")
    assert main(["check", str(example)]) == 0  # a report
    out = capsys.readouterr().out
    assert "the two sides: kg.m2/s3 (W) against K" in out
    assert main(["check", str(example), "--strict"]) == 2
    assert "1 equations mix dimensions (--strict)" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["cooling_loop", "engine_coastdown"])
def test_every_catalogue_effect_keeps_the_units_balanced(name):
    # what discovery adds to a model (a thermostat, windage, a fouled radiator) is physics
    # too: each variant it would try must balance its units
    from benchtwin.discovery.effects import COOLING, ENGINE
    from benchtwin.discovery.subject import make_subject
    from benchtwin.discovery.synthetic import coastdown_data, cooling_data
    from benchtwin.discovery.systems import profile_for
    frame = cooling_data(seed=1, t_end=20.0, step=1.0) if name == "cooling_loop" else \
        coastdown_data(seed=1, t_end=2.0, step=0.05)
    module = load_example(name)
    subject = make_subject(module, name, list(frame.columns), profile=profile_for(name, module))
    tried = 0
    for effect in COOLING if name == "cooling_loop" else ENGINE:
        if effect.attach(subject) is None:
            continue
        system = subject.build(effect.options(subject))
        effect.graft(system, subject)
        report = bt.check_units(system)
        assert report.consistent and not report.unchecked, (effect.id, report.describe())
        tried += 1
    assert tried >= 3


@pytest.mark.parametrize("name", ["controls.inp", "isolated.inp"])
def test_epanet_networks_balance_their_units(name):
    # rho g (998.2 kg/m3 x 9.80665 m/s2) is the water's: heads, pressures and flows meet;
    # a link's law chosen by its status (closed: Q = 0, open: a head loss) is a mode
    import os

    from benchtwin.io.epanet import build_network
    network = build_network(os.path.join(os.path.dirname(__file__), "data", name))
    report = bt.check_units(network.system)
    assert report.consistent and report.n_checked == report.n_equations, report.describe()


def test_check_reports_the_structure_when_the_unit_check_itself_fails(capsys, monkeypatch):
    import benchtwin.solver.dimensions as dimensions
    from benchtwin.cli import main

    def broken(system):
        raise RuntimeError("an operation the check does not know")

    monkeypatch.setattr(dimensions, "check_units", broken)
    assert main(["check", "thermal_rc"]) == 0
    out = capsys.readouterr().out
    assert "states:" in out and "units: not checked: the unit check failed (RuntimeError: " \
        "an operation the check does not know)" in out
    assert main(["check", "thermal_rc", "--strict"]) == 2
