"""Noise from the data, whiteness, and windows where the residual exceeds the noise."""

import numpy as np
import pytest

from benchtwin.discovery.residuals import (
    ACCURACY_FLOOR, analyse, ljung_box, noise_floor, noise_model, resolution)


def test_noise_level_of_a_smooth_signal_with_steps():
    rng = np.random.default_rng(0)
    t = np.arange(0.0, 1800.0)
    y = 330 + 30 * (1 - np.exp(-t / 120)) + 5 * (t >= 600) + 0.15 * rng.standard_normal(t.size)
    s = noise_model(y)
    # 1800 samples: the MAD estimate is good to a few per cent
    assert np.mean(s) == pytest.approx(0.15, rel=0.08)


def test_noise_proportional_to_the_reading():
    rng = np.random.default_rng(1)
    level = np.repeat([1e-3, 2e-3, 3e-3], 600)
    y = level * (1 + 0.005 * rng.standard_normal(level.size))
    s = noise_model(y)
    for lo, v in ((0, 1e-3), (600, 2e-3), (1200, 3e-3)):
        assert np.mean(s[lo:lo + 600]) == pytest.approx(0.005 * v, rel=0.15)


def test_ljung_box_separates_white_from_coloured():
    rng = np.random.default_rng(2)
    e = rng.standard_normal(1800)
    assert ljung_box(e)[1] > 0.01
    assert ljung_box(e + 0.5 * np.sin(np.arange(1800) / 50))[1] < 1e-6


def test_window_found_where_the_model_is_off_and_labelled():
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 1800.0)
    heat = np.where(t < 600, 2e4, np.where(t < 1200, 4e4, 6e4))
    meas = 300 + 0.15 * rng.standard_normal(t.size)
    pred = np.full(t.size, 300.0)
    pred[(t >= 1300) & (t < 1500)] += 1.0  # model off by 1 K at high load
    ana = analyse(t, {"T_K": meas}, {"T_K": pred}, {"T_K": np.full(t.size, 0.15)},
                  inputs={"heat_W": heat})
    (w,) = ana.windows
    assert abs(w["start_s"] - 1300) < 30 and abs(w["end_s"] - 1500) < 30
    assert "heat high" in w["region"]
    assert not ana.adequate and ana.discrepant() == ["T_K"]


def test_noise_only_residual_is_adequate():
    rng = np.random.default_rng(4)
    t = np.arange(0.0, 1800.0)
    meas = 300 + 0.15 * rng.standard_normal(t.size)
    ana = analyse(t, {"T_K": meas}, {"T_K": np.full(t.size, 300.0)},
                  {"T_K": noise_model(meas)})
    assert ana.adequate and ana.windows == []


def _warm_up(t):
    return 330 + 30 * (1 - np.exp(-t / 120)) + 5 * (t >= 600)


def test_a_logger_resolution_is_found_and_bounds_the_noise():
    t = np.arange(0.0, 1800.0)
    logged = np.round(_warm_up(t) / 0.1) * 0.1  # a logger writing 0.1 K steps
    assert resolution(logged) == pytest.approx(0.1)
    floor, reason = noise_floor(logged, 1e-7)
    # rounding to q is uniform noise of variance q^2 / 12
    assert reason == "resolution" and floor == pytest.approx(0.1 / np.sqrt(12.0))
    s = noise_model(logged, floor=floor)
    assert np.all(s == floor)
    # on a signal sweeping many steps, a model matching it exactly leaves the rounding,
    # at the floor's level
    swept = 340 + 5 * np.sin(t / 100)
    rms = np.sqrt(np.mean((np.round(swept / 0.1) * 0.1 - swept) ** 2))
    assert rms == pytest.approx(floor, rel=0.05)


def test_smooth_or_noisy_records_have_no_resolution():
    t = np.arange(0.0, 1800.0)
    rng = np.random.default_rng(5)
    assert resolution(_warm_up(t)) == 0.0
    assert resolution(_warm_up(t) + 0.15 * rng.standard_normal(t.size)) == 0.0
    # a noise-free record is weighted at the fits' accuracy, not at 1e-12 of its reading
    floor, reason = noise_floor(_warm_up(t), 1e-7)
    assert reason == "solver accuracy"
    assert floor == pytest.approx(ACCURACY_FLOOR * 1e-7 * np.max(_warm_up(t)))
    assert np.all(noise_model(_warm_up(t), floor=floor) == floor)


def test_noise_above_the_floor_is_measured_as_before():
    rng = np.random.default_rng(6)
    t = np.arange(0.0, 1800.0)
    y = _warm_up(t) + 0.15 * rng.standard_normal(t.size)
    floor, _ = noise_floor(y, 1e-7)
    assert np.array_equal(noise_model(y, floor=floor), noise_model(y))


def test_a_floored_column_is_judged_by_its_size_only():
    """Solver error is smooth, so never white; under the floor it must not count as a
    discrepancy, above it it must."""
    t = np.arange(0.0, 1800.0)
    meas = _warm_up(t)
    sigma = np.full(t.size, 1e-3)
    drift = 2e-4 * np.sin(t / 200)  # an integrator's smooth error, a fifth of the floor
    for floored, adequate in ((("T_K",), True), ((), False)):
        ana = analyse(t, {"T_K": meas}, {"T_K": meas + drift}, {"T_K": sigma},
                      floored=floored)
        assert not ana.signals["T_K"].white
        assert ana.adequate is adequate
    off = analyse(t, {"T_K": meas}, {"T_K": meas + 10 * drift}, {"T_K": sigma},
                  floored=("T_K",))
    assert not off.adequate
