"""Exhaust kinetics fed by the physical cylinder (examples/engine_exhaust.py)."""

import math

import numpy as np
import pytest

from benchtwin.examples import engine_exhaust as ee
from benchtwin.library.engine import ENGINE_GAS, equilibrium_fractions
from benchtwin.library.engine.coupling import burned_gas_temperature
from benchtwin.library.engine.gas import R_UNIVERSAL


# -- the burned-zone temperature ----------------------------------------------------------

def test_burned_zone_is_the_mixture_before_the_spark_and_after_combustion():
    g = ENGINE_GAS
    # before the spark: unburned = all fresh gas, at the mixture temperature
    assert burned_gas_temperature(g, 700.0, 0.06, 700.0, 0.94) == pytest.approx(700.0, rel=1e-12)
    # after combustion: everything is burned zone (lean: burned gas plus excess air)
    assert burned_gas_temperature(g, 2100.0, 0.9, 800.0, 0.0) == pytest.approx(2100.0, rel=1e-12)


@pytest.mark.parametrize("T, xb, T_u, y_u", [(2000.0, 0.5, 900.0, 0.4), (1500.0, 0.2, 700.0, 0.7),
                                              (2400.0, 0.85, 1000.0, 0.05)])
def test_burned_zone_temperature_splits_the_internal_energy(T, xb, T_u, y_u):
    g = ENGINE_GAS
    T_b = burned_gas_temperature(g, T, xb, T_u, y_u)
    # energy of the zones adds up to the single zone's
    zones = y_u * g.fresh.u(T_u) + (1 - y_u) * g.u(T_b, xb / (1 - y_u))
    assert zones == pytest.approx(g.u(T, xb), rel=1e-12)
    assert T_b > T > T_u  # the colder end gas leaves the burned gas hotter than the mean


def test_burned_zone_clips_an_unburned_fraction_beyond_the_fresh_gas():
    g = ENGINE_GAS
    # a richer charge than assumed would claim more than the fresh part: clipped to 1 - xb
    assert burned_gas_temperature(g, 800.0, 0.1, 800.0, 0.95) == pytest.approx(
        burned_gas_temperature(g, 800.0, 0.1, 800.0, 0.9), rel=1e-12)


# -- the cycle ----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def cycle():
    return ee.run()


def test_example_checks_hold(cycle):
    s = ee.check(cycle)
    assert s["T_burned_max_K"] > 2400.0  # hot enough for thermal NO


def test_spark_starts_a_new_parcel_without_no_or_co(cycle):
    # the event at the spark resets the fractions; the previous cycle's frozen NO is gone
    sl = ee.combustion(cycle)
    before = sl.start - 2
    assert cycle["kinetics.x_NO"][before] > 1e-3
    assert cycle["kinetics.x_NO"][sl.start] < 1e-12
    assert any(e.label == "spark: new burned gas" for e in ee.build().events())


def test_no_maximum_lies_on_the_equilibrium_curve(cycle):
    t, no, no_eq = ee.no_maximum(cycle)
    assert no == pytest.approx(no_eq, rel=1e-3)
    # and it is reached after the equilibrium's peak, during expansion
    sl = ee.combustion(cycle)
    t_peak = cycle.t[sl][np.argmax(cycle["kinetics.x_NO_eq"][sl])]
    assert t > t_peak


def test_co_relaxation_rate_is_heywoods_two_reactions(cycle):
    # 1 / tau = k1 [OH] + k2 [O2] with CO + OH = CO2 + H and CO + O2 = CO2 + O (Heywood 11.3)
    x_pe, inv_tau = ee.co_relaxation(cycle)
    sl = ee.combustion(cycle)
    i = sl.start + int(np.argmax(cycle["T_burned"][sl]))
    T, p = cycle["T_burned"][i], cycle["p_burned"][i]
    x = equilibrium_fractions(T, p, 1 / ee.LAMBDA, x_NO=cycle["kinetics.x_NO"][i])
    c = p / (R_UNIVERSAL * T) * 1e-6  # mol/cm3
    k1 = 6.76e10 * math.exp(T / 1102.0)
    k2 = 2.5e12 * math.exp(-24055.0 / T)
    assert inv_tau[i] == pytest.approx((k1 * float(x["OH"]) + k2 * float(x["O2"])) * c,
                                       rel=1e-10)
    assert x_pe[i] == pytest.approx(float(x["CO"]), rel=1e-12)
    # microseconds while hot: CO is fast there
    assert 1.0 / inv_tau[i] < 1e-5


def test_example_table_and_plot(cycle, tmp_path):
    df = ee.table(cycle)
    assert list(df.columns[:3]) == ["time_s", "phi_deg", "T_burned_K"]
    ee.plot(cycle, tmp_path / "exhaust.png")
    assert (tmp_path / "exhaust.png").stat().st_size > 0
