"""Boiling margins: water's IAPWS-IF97 saturation line, a water-glycol's by Raoult's law,
and the margin every coolant volume of such a medium reports and warns of."""

import warnings

import numpy as np
import pytest

import benchtwin as bt
from benchtwin.errors import BoundWarning, ModelDefinitionError
from benchtwin.examples import cooling_loop
from benchtwin.library.thermofluid import (WATER_GLYCOL, WATER_MOLE_FRACTION_50_50, Medium,
                                           water_saturation_pressure,
                                           water_saturation_temperature)

VOLUMES = ("jacket", "hot_hose", "radiator", "bypass", "return_hose")


@pytest.mark.parametrize("T, p_MPa", [(300.0, 0.353658941e-2), (500.0, 0.263889776e1),
                                      (600.0, 0.123443146e2)])
def test_vapour_pressure_matches_iapws_if97_table_35(T, p_MPa):
    # the table gives 9 digits
    assert water_saturation_pressure(T) / 1e6 == pytest.approx(p_MPa, rel=5e-9)


@pytest.mark.parametrize("p_MPa, T", [(0.1, 372.755919), (1.0, 453.035632),
                                      (10.0, 584.149488)])
def test_boiling_temperature_matches_iapws_if97_table_36(p_MPa, T):
    assert water_saturation_temperature(p_MPa * 1e6) == pytest.approx(T, abs=1e-6)


def test_the_two_equations_invert_each_other_and_water_boils_at_100_degC_at_1_atm():
    for T in np.linspace(280.0, 640.0, 37):
        assert water_saturation_temperature(water_saturation_pressure(T)) == \
            pytest.approx(T, abs=1e-6)
    assert water_saturation_temperature(101325.0) == pytest.approx(373.124, abs=1e-3)


def test_a_glycol_mixture_boils_where_its_water_partial_pressure_reaches_p():
    mix = WATER_GLYCOL.replace(water_mole_fraction=WATER_MOLE_FRACTION_50_50)
    assert mix.rho() == WATER_GLYCOL.rho() and mix.cp == WATER_GLYCOL.cp
    for p in (1.0e5, 1.5e5, 2.5e5):
        T = mix.T_sat(p)
        assert mix.p_sat(T) == pytest.approx(p, rel=1e-9)  # Raoult: x_w p_w,sat(T) = p
        assert T > water_saturation_temperature(p)  # the glycol raises the boiling point
    # 50/50 water-glycol at 1 atm: manufacturers' tables give 106-107 degC
    assert 106.0 < mix.T_sat(101325.0) - 273.15 < 109.0
    # pressurizing the loop to 1.5 bar lifts it by about 12 K
    assert mix.T_sat(1.5e5) - mix.T_sat(1.0e5) == pytest.approx(12.0, abs=1.0)


def test_a_medium_without_a_boiling_line_says_how_to_give_one():
    with pytest.raises(ModelDefinitionError, match="water_mole_fraction"):
        WATER_GLYCOL.T_sat(1e5)
    with pytest.raises(ModelDefinitionError, match=r"\(0, 1\]"):
        Medium("bad", rho=1000.0, cp=4000.0, water_mole_fraction=1.5)
    with pytest.raises(ModelDefinitionError, match="no property 'kappa'"):
        WATER_GLYCOL.replace(kappa=1.0)
    # and its volumes have no margin (nothing is added to models that do not ask)
    assert "jacket.boiling_margin" not in bt.build(cooling_loop.build()).result_paths


def _run(heat, air):
    system = cooling_loop.build(medium=cooling_loop.BOILING_COOLANT)
    return bt.simulate(system, 900.0, dt=10.0, inputs={"heat": heat, "pump_speed": 2500.0,
                                                      "air_mass_flow": air})


def test_every_volume_reports_its_margin_at_its_lower_port_pressure():
    with warnings.catch_warnings():
        warnings.simplefilter("error", BoundWarning)  # 40 kW with good air: no boiling
        res = _run(40e3, 1.0)
    md = cooling_loop.BOILING_COOLANT
    for v in VOLUMES:
        p_low = np.minimum(res[f"{v}.port_a.p"], res[f"{v}.port_b.p"])
        expected = np.array([md.T_sat(p) for p in p_low]) - res[f"{v}.T"]
        np.testing.assert_allclose(res[f"{v}.boiling_margin"], expected, atol=1e-9)
        assert res.units[f"{v}.boiling_margin"] == "K"
    # the pump lifts the jacket above the tank: its coolant boils later than the return's
    assert res.final("jacket.port_b.p") > res.final("return_hose.port_b.p") + 1e4
    assert md.T_sat(res.final("jacket.port_b.p")) > md.T_sat(1.5e5) + 5.0


def test_a_run_where_the_coolant_boils_warns_naming_the_volume():
    with pytest.warns(BoundWarning, match=r"boiling_margin = -[0-9.]+ at t = ") as said:
        res = _run(80e3, 0.3)  # 80 kW into a radiator starved of air
    # the margin's own description says what passing its bound means
    assert "below 0 the coolant boils" in str(said[0].message)
    hottest = max(VOLUMES, key=lambda v: res.final(f"{v}.T"))
    assert res.final(f"{hottest}.boiling_margin") < 0
    assert res.final(f"{hottest}.T") > cooling_loop.BOILING_COOLANT.T_sat(1.5e5)


def test_a_mixing_volume_and_both_sides_of_a_heat_exchanger_report_margins():
    """Every part holding coolant of a boiling medium: a MixingVolume at its one pressure,
    a HeatExchanger on each side at that side's lower port pressure."""
    from benchtwin import Component, connect
    from benchtwin.library.thermofluid import (ExpansionTank, HeatExchanger, MixingVolume,
                                               Pump)
    hot = WATER_GLYCOL.replace(water_mole_fraction=WATER_MOLE_FRACTION_50_50)
    water = WATER_GLYCOL.replace(name="water", water_mole_fraction=1.0)
    s = Component("two_loops")
    for k, md, p_tank in ((1, hot, 1.5e5), (2, water, 1.0e5)):
        setattr(s, f"tank{k}", ExpansionTank(f"tank{k}", p=p_tank))
        setattr(s, f"pump{k}", Pump(f"pump{k}", H0=10.0, n0=3000.0, kH=1e6, eta=0.6,
                                    medium=md))
        connect(s.input(f"n{k}", unit="rpm", start=2500.0), getattr(s, f"pump{k}").n)
    s.mix = MixingVolume("mix", n=2, V=1e-3, medium=hot, T_start=390.0)
    s.hx = HeatExchanger("hx", UA=500.0, V_1=1e-3, V_2=1e-3, K_1=1e9, K_2=1e9,
                         medium_1=hot, medium_2=water, T_start_1=390.0, T_start_2=300.0)
    connect(s.tank1.port, s.pump1.port_a, s.mix.port_2)
    connect(s.pump1.port_b, s.hx.port_a)
    connect(s.hx.port_b, s.mix.port_1)
    connect(s.tank2.port, s.pump2.port_a, s.hx.port_d)
    connect(s.pump2.port_b, s.hx.port_c)
    res = bt.simulate(s, 60.0, dt=5.0)
    np.testing.assert_allclose(res["mix.boiling_margin"],
                               [hot.T_sat(p) for p in res["mix.p"]] - res["mix.T"], atol=1e-9)
    for side, md, a, b in ((1, hot, "port_a", "port_b"), (2, water, "port_c", "port_d")):
        p_low = np.minimum(res[f"hx.{a}.p"], res[f"hx.{b}.p"])
        np.testing.assert_allclose(res[f"hx.boiling_margin_{side}"],
                                   [md.T_sat(p) for p in p_low] - res[f"hx.T_{side}"],
                                   atol=1e-9)


def test_a_steady_state_past_the_boiling_point_warns_as_a_run_does():
    system = cooling_loop.build(medium=cooling_loop.BOILING_COOLANT)
    inputs = {"pump_speed": 2500.0, "air_mass_flow": 0.3}
    with pytest.warns(BoundWarning, match=r"jacket\.boiling_margin = -[0-9.]+ in the steady "
                                          r"state"):
        hot = bt.steady_state(system, inputs=dict(inputs, heat=80e3))
    assert hot["jacket.boiling_margin"] < 0
    with warnings.catch_warnings():
        warnings.simplefilter("error", BoundWarning)
        cool = bt.steady_state(system, inputs=dict(inputs, heat=20e3))
    assert cool["jacket.boiling_margin"] > 0


def test_a_pump_reports_its_suction_head_margin_and_warns_when_it_cavitates():
    """NPSH available minus required: (suction pressure - vapour pressure at the inlet
    temperature) / (rho g) - NPSH_r. The benchmark's tank at 1.5 bar leaves the pump
    about 12 m at 343 K; an open tank (1 bar) with 363 K coolant and 8 m required
    cavitates."""
    md = cooling_loop.BOILING_COOLANT
    res = _run(40e3, 1.0)
    T_in = res.final("return_hose.T")  # the pump draws the return hose's coolant
    available = (res.final("pump.port_a.p") - md.p_sat(T_in)) / (md.rho() * 9.81)
    assert res.final("pump.NPSH_margin") == pytest.approx(available, rel=1e-9)
    assert 10.0 < available < 15.0
    assert "pump.NPSH_r" in bt.build(cooling_loop.build(medium=md)).info.p_paths
    # no boiling line, no NPSH parameter either: models that do not ask are unchanged
    assert "pump.NPSH_r" not in bt.build(cooling_loop.build()).info.p_paths
    open_tank = cooling_loop.build(medium=md, **{"tank.p": 1.0e5, "pump.NPSH_r": 8.0})
    with pytest.warns(BoundWarning, match=r"pump\.NPSH_margin = -[0-9.]+ .*the pump "
                                          r"cavitates"):
        hot = bt.steady_state(open_tank, inputs={"heat": 40e3, "pump_speed": 2500.0,
                                                 "air_mass_flow": 0.45})
    assert hot["pump.NPSH_margin"] < 0
