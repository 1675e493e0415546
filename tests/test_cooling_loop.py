"""The cooling-loop example against the benchmark reference (README section 1)."""

import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from benchtwin import Component, connect, der
from benchtwin.errors import InputError, ParameterRangeError
from benchtwin.examples import cooling_loop

SHARED = Path(os.environ.get("BENCHTWIN_SHARED", "")) if os.environ.get("BENCHTWIN_SHARED") \
    else Path(__file__).resolve().parents[2] / "shared"
CSV = (SHARED / "benchmarks" if (SHARED / "benchmarks").is_dir() else SHARED) \
    / "cooling_loop_nominal.csv"

needs_csv = pytest.mark.skipif(not CSV.is_file(), reason=f"reference CSV not found at {CSV}")


@pytest.fixture(scope="module")
def reference():
    return pd.read_csv(CSV)


@pytest.fixture(scope="module")
def result(reference):
    return cooling_loop.run(reference)


@needs_csv
def test_table_has_the_reference_columns_and_times(reference, result):
    out = cooling_loop.table(result)
    assert list(out.columns) == list(reference.columns)
    np.testing.assert_array_equal(out.time_s.to_numpy(), reference.time_s.to_numpy())
    # inputs are applied by zero-order hold: each row holds its own value
    for col in ("heat_W", "pump_speed_rpm", "air_mass_flow_kg_s"):
        np.testing.assert_array_equal(out[col].to_numpy(), reference[col].to_numpy())


@needs_csv
def test_reproduces_reference_temperatures_and_flow(reference, result):
    out = cooling_loop.table(result)
    for col in ("T_engine_out_K", "T_radiator_out_K", "T_pump_in_K"):
        err = np.max(np.abs(out[col] - reference[col]))
        assert err < 0.05, (col, err)
    rel = np.max(np.abs(out.flow_m3_s / reference.flow_m3_s - 1.0))
    assert rel < 1e-3, rel


@needs_csv
def test_flow_at_switch_rows_uses_the_new_inputs(reference, result):
    # rows 600 and 1200 start a new span: the flow there is the new operating point
    out = cooling_loop.table(result).set_index("time_s")
    ref = reference.set_index("time_s")
    for t in (600, 1200):
        assert abs(out.flow_m3_s[t] / ref.flow_m3_s[t] - 1.0) < 1e-3


def test_steady_flow_is_kirchhoff_closed_form():
    # pump curve = jacket + (radiator || bypass) + return hose, all dp = K Q^2
    rho, g = 1050.0, 9.81
    K_par = 1.0 / (1.0 / np.sqrt(1.5e10) + 1.0 / np.sqrt(6e10)) ** 2
    K_tot = 1e10 + K_par + 0.5e10
    res = cooling_loop.run(pd.DataFrame({"time_s": [0.0, 1.0], "heat_W": [2e4, 2e4],
                                         "pump_speed_rpm": [2000.0, 2000.0],
                                         "air_mass_flow_kg_s": [1.0, 1.0]}))
    Q = np.sqrt(rho * g * 14.0 * (2000 / 3000) ** 2 / (K_tot + rho * g * 1.5e6))
    assert res["pump.V_flow"][-1] == pytest.approx(Q, rel=1e-6)
    assert res["radiator.V_flow"][-1] / res["bypass.V_flow"][-1] == pytest.approx(2.0, rel=1e-6)
    assert abs(res["tank.port.m_flow"][-1]) < 1e-9


class EnergyMeter(Component):
    """Integrates a power signal: der(E) = P."""

    def __init__(self, name):
        super().__init__(name)
        self.P = self.input("P", unit="W")
        self.E = self.variable("E", start=0.0, unit="J", nominal=1e6)

    def equations(self):
        return [der(self.E) == self.P]


@needs_csv
def test_energy_balance_closes(reference):
    s = cooling_loop.build()
    s.heat_in = EnergyMeter("heat_in")
    s.rejected = EnergyMeter("rejected")
    connect(s.heat_source.Q_flow, s.heat_in.P)
    connect(s.radiator.Q_flow, s.rejected.P)
    res = cooling_loop.run(reference, system=s)
    E_in = res["heat_in.E"][-1]
    assert E_in == pytest.approx(20e3 * 600 + 40e3 * 600 + 60e3 * 600, rel=1e-9)
    stored = cooling_loop.stored_energy(res, s)[-1]
    imbalance = E_in - res["rejected.E"][-1] - stored
    assert abs(imbalance) < 1e-3 * E_in, imbalance / E_in
    # much tighter in fact: only the integrator's tolerance is left
    assert abs(imbalance) < 1e-6 * E_in, imbalance / E_in


def test_overrides_and_options():
    s = cooling_loop.build(**{"radiator.UA": 1500.0}, pump__H0=12.0)
    assert s.radiator.parameters["UA"].value == 1500.0
    assert s.pump.parameters["H0"].value == 12.0
    with pytest.raises(InputError, match="radiator.UAX"):
        cooling_loop.build(**{"radiator.UAX": 1.0})
    with pytest.raises(ParameterRangeError, match="UA"):
        cooling_loop.build(**{"jacket.UA": -5.0})


def test_thermostat_variant_keeps_radiator_shut_when_cold():
    s = cooling_loop.build(thermostat=True)
    df = pd.DataFrame({"time_s": np.arange(0.0, 121.0, 10.0)})
    df["heat_W"], df["pump_speed_rpm"], df["air_mass_flow_kg_s"] = 2e4, 2500.0, 1.0
    res = cooling_loop.run(df, system=s)
    # at 298-310 K the wax is far below T_open: the radiator path only leaks,
    # through K_radiator / leakage^2 in series with the radiator
    assert np.all(res["thermostat.y"] == 0.0)
    th = s.thermostat.parameters
    leak = th["leakage"].value
    K_rad = th["K_radiator"].value / leak ** 2 + 1.5e10
    K_byp = th["K_bypass"].value + 6e10
    # equal pressure drop over both paths, each K Q sqrt(Q^2 + Q_small^2)
    Qs = s.thermostat.V_flow_small
    Qb = res["bypass.V_flow"]
    a = K_byp * Qb * np.sqrt(Qb ** 2 + Qs ** 2) / K_rad
    Qr = np.sqrt((-Qs ** 2 + np.sqrt(Qs ** 4 + 4 * a ** 2)) / 2)
    np.testing.assert_allclose(res["radiator.V_flow"], Qr, rtol=1e-6)
    assert np.all(Qr / Qb < 1e-2)


def test_hose_heat_loss_variant_loses_heat_to_ambient():
    df = pd.DataFrame({"time_s": np.arange(0.0, 601.0, 20.0)})
    df["heat_W"], df["pump_speed_rpm"], df["air_mass_flow_kg_s"] = 2e4, 1500.0, 0.6
    base = cooling_loop.run(df)
    lossy = cooling_loop.run(df, system=cooling_loop.build(hose_heat_loss=True, UA_hose=20.0))
    assert lossy["jacket.T"][-1] < base["jacket.T"][-1]
    assert lossy["ambient.port.Q_flow"][-1] > 0  # heat flows into the surroundings


def test_pump_stop_and_restart_in_the_loop():
    # the pump stops for 100 s: the flow is exactly zero, the jacket and block
    # take all the heat, and the run's energy balance still closes
    s = cooling_loop.build()
    s.heat_in = EnergyMeter("heat_in")
    s.rejected = EnergyMeter("rejected")
    connect(s.heat_source.Q_flow, s.heat_in.P)
    connect(s.radiator.Q_flow, s.rejected.P)
    t = np.arange(0.0, 1201.0, 1.0)
    df = pd.DataFrame({"time_s": t, "heat_W": 2e4, "air_mass_flow_kg_s": 1.0,
                       "pump_speed_rpm": np.where((t >= 300) & (t < 400), 0.0, 2500.0)})
    res = cooling_loop.run(df, system=s)
    stop = (t >= 300) & (t < 400)
    assert np.max(np.abs(res["pump.V_flow"][stop])) < 1e-12
    C_block = s.jacket.parameters["C_block"].value
    C_cool = 1050.0 * 3e-3 * 3500.0
    E = C_block * res["jacket.T_block"] + C_cool * res["jacket.T"]
    # 99 s of 20 kW; the smooth upwind switch exchanges 5e-7 kg/s at zero flow
    # (0.1 W at 70 K difference), 5e-6 of the heat
    assert E[399] - E[300] == pytest.approx(2e4 * 99.0, rel=1e-4)
    assert np.all(np.isfinite(res["jacket.T"])) and np.max(res["jacket.T_block"]) < 420.0
    imbalance = res["heat_in.E"][-1] - res["rejected.E"][-1] - cooling_loop.stored_energy(res, s)[-1]
    assert abs(imbalance) < 1e-6 * res["heat_in.E"][-1]
    # after the restart the hot slug reaches the radiator: its outlet warms
    assert res["radiator.T"][420] > res["radiator.T"][299]


@needs_csv
def test_a_misspelt_or_component_path_in_the_result_gets_suggestions(result):
    with pytest.raises(KeyError, match=r"did you mean jacket\.T\b"):
        result["jacket.TT"]
    with pytest.raises(KeyError, match=r"radiator is a component: its variables include "
                                       r"radiator\.\w+"):
        result["radiator"]
    with pytest.raises(KeyError) as info:
        result["nothing_like_it"]
    assert "did you mean" not in str(info.value)
