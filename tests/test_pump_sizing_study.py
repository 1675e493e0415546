"""The pump-sizing study: where 24 V suffice the regulator holds its setpoint exactly,
past that the engine runs hot with the pump at its one full-voltage operating point, a
case of the study is the same run as a direct simulation, and more heat asks more of the
drive."""

import numpy as np
import pytest

import benchtwin as bt
from benchtwin.examples import electric_pump
from benchtwin.examples import pump_sizing_study as sizing
from benchtwin.studies import Study
from benchtwin.studies.cases import grid


@pytest.fixture(scope="module")
def results():
    return sizing.run(n=24, seed=3)


def test_the_envelope_straddles_the_drive_limit_and_integral_action_holds_inside(results):
    held, short = results[~results["saturated"]], results[results["saturated"]]
    assert len(held) >= 5 and len(short) >= 2
    np.testing.assert_allclose(held["T_engine_out_K"], sizing.T_SET, atol=0.05)
    assert np.all(held["voltage_V"] < sizing.V_MAX)
    assert np.all(short["T_engine_out_K"] > sizing.T_SET + 0.05)


def test_at_full_voltage_the_pump_has_one_operating_point(results):
    # constant coolant properties: at 24 V speed and power do not depend on temperature
    short = results[results["saturated"]]
    assert np.ptp(short["pump_speed_rpm"]) < 1e-6 * short["pump_speed_rpm"].mean()
    assert np.ptp(short["electric_power_W"]) < 1e-6 * short["electric_power_W"].mean()
    assert short["electric_power_W"].iloc[0] > results["electric_power_W"][
        ~results["saturated"]].max()


def test_a_case_is_the_run_simulate_gives(results):
    case = results.index[0]
    row = results.loc[case]
    params = {p: float(row[p]) for p in ("ambient.T", "radiator.UA")}
    res = bt.simulate(electric_pump.build(), sizing.T_END, dt=10.0, params=params,
                      inputs={"T_set": sizing.T_SET, "heat": float(row["heat"]),
                              "air_mass_flow": float(row["air_mass_flow"])})
    # the study evaluates the parameters its cases do not vary into the equations, so
    # the two runs differ by rounding, not more
    assert res.final("engine_out.T") == pytest.approx(row["T_engine_out_K"], rel=1e-8)
    assert sizing.electric_power(res) == pytest.approx(row["electric_power_W"], rel=1e-6)


def test_more_heat_asks_more_voltage_of_the_drive():
    study = Study(sizing.build(), grid(heat=[25e3, 35e3, 45e3]), sizing.T_END, dt=10.0,
                  inputs={"T_set": sizing.T_SET, "air_mass_flow": 1.2},
                  metrics=sizing.METRICS)
    out = study.run(executor="inline", progress=False)
    assert list(out["status"]) == ["ok"] * 3
    assert np.all(np.diff(out["voltage_V"]) > 0)
    assert np.all(np.diff(out["electric_power_W"]) > 0)
    np.testing.assert_allclose(out["T_engine_out_K"], sizing.T_SET, atol=0.05)


def test_the_boiling_margin_is_the_least_over_every_volume_and_the_run(results):
    case = results["boiling_margin_K"].idxmin()
    row = results.loc[case]
    params = {p: float(row[p]) for p in ("ambient.T", "radiator.UA")}
    res = bt.simulate(sizing.build(), sizing.T_END, dt=10.0, params=params,
                      inputs={"T_set": sizing.T_SET, "heat": float(row["heat"]),
                              "air_mass_flow": float(row["air_mass_flow"])})
    margins = {p: np.min(res[p]) for p in res.paths if p.endswith(".boiling_margin")}
    assert len(margins) == 5  # jacket, hot hose, radiator, bypass, return hose
    assert row["boiling_margin_K"] == pytest.approx(min(margins.values()), abs=1e-6)
    # cool cases keep a margin of tens of kelvin: the loop is pressurized to 1.5 bar
    held = results[~results["saturated"]]
    assert np.all(held["boiling_margin_K"] > 20.0)
    # the pump draws the return hose's coolant at the tank's pressure, which is that
    # hose's lower port pressure: with no NPSH required it cavitates only where the
    # return hose boils
    cavitating = results["NPSH_margin_m"] < 0
    assert not np.any(cavitating & (results["boiling_margin_K"] >= 0))
    assert np.all(held["NPSH_margin_m"] > 5.0)
