"""Noise from the data, whiteness, and windows where the residual exceeds the noise."""

import numpy as np
import pytest

from benchtwin.discovery.residuals import analyse, ljung_box, noise_model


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
