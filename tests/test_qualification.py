"""Qualification workflow on synthetic lab data from known factors: recovery, prediction, norms,
and the errors of bad tables."""

import numpy as np
import pytest
from scipy.optimize import brentq

from benchtwin.errors import DataFileError, InputError
from benchtwin.library.tribology import (BallOnPlane, CriterionParameters, CylinderOnPlane,
                                         criterion_for_depth)
from benchtwin.qualification import (LabData, compare_fits, criterion_statistics, fit_gradient,
                                     fit_random_search, noise_floor, read_lab_table)
from benchtwin.qualification.norms import duration_to_depth, qualification_norm
from benchtwin.qualification.parametrize import _jacobian, _residuals
from benchtwin.qualification.predict import Conditions, forecast, solve_depth
from benchtwin.qualification.synthetic import (DIESEL, STEEL, TRUE_MEAN_CRITERION, TRUE_PARAMS,
                                               lab_table)

NOISE = 0.02
TRUTH = np.append(TRUE_PARAMS.vector, np.log(TRUE_MEAN_CRITERION))
PLUNGER = CylinderOnPlane(8e-3, length=10e-3, clearance=2e-6)
SERVICE = Conditions(load=20.0, speed=1.0, temperature=343.15, acidity=1.0, sulfur=0.05,
                     name="plunger")


@pytest.fixture(scope="module")
def lab():
    table = lab_table(60, seed=1, noise=NOISE)
    return table, LabData.from_table(table, STEEL, viscosity=DIESEL)


@pytest.fixture(scope="module")
def fits(lab):
    _, data = lab
    return fit_gradient(data), fit_random_search(data, seed=3)


def true_plunger_depth(t):
    """The generating model at service, written out independently of predict.py."""
    R, L, c0 = PLUNGER.R, PLUNGER.L, PLUNGER.c0
    p, m = TRUE_PARAMS, STEEL
    mu = DIESEL(SERVICE.temperature)

    def ln_vw(h):
        V = L * (R ** 2 * np.arccos(1 - h / R) - (R - h) * np.sqrt(h * (2 * R - h)))
        So = mu * SERVICE.speed / (m.hardness * (c0 + h)) * np.exp(p.k_A * SERVICE.acidity
                                                                  + p.k_S * SERVICE.sulfur)
        f = m.f_dry / (1 + p.k_So * So)
        return np.log(m.density * V * SERVICE.speed / (f * SERVICE.load * t))
    return brentq(lambda h: ln_vw(h) - np.log(TRUE_MEAN_CRITERION), 1e-9, 1e-3, xtol=1e-16)


# ---------------------------------------------------------------- the table


def test_fast_criterion_equals_the_general_route(lab):
    """LabData's precomputed ln Vw equals criterion_for_depth through BallOnPlane, row by row."""
    table, data = lab
    x = np.array([7.5, 0.2, 3.0])
    direct = criterion_for_depth(BallOnPlane(6e-3), data.scar.depth, load=data.load,
                                 speed=data.speed, duration=data.duration,
                                 viscosity=DIESEL(table.temperature_K.to_numpy()),
                                 acidity=data.acidity, sulfur=data.sulfur, materials=STEEL,
                                 params=CriterionParameters.from_vector(x))
    np.testing.assert_allclose(np.exp(data.log_criterion(x)), direct, rtol=1e-12)


def test_jacobian_against_finite_differences(lab):
    _, data = lab
    x = np.array([7.8, 0.3, 3.5])
    J, _ = _jacobian(data, x)
    for j in range(3):
        e = np.zeros(3)
        e[j] = 1e-6
        fd = (_residuals(data, x + e) - _residuals(data, x - e)) / 2e-6
        np.testing.assert_allclose(J[:, j], fd, rtol=1e-5, atol=1e-9)


def test_csv_round_trip_keeps_file_lines(tmp_path, lab):
    table, _ = lab
    path = tmp_path / "lab.csv"
    text = table.head(5).to_csv(index=False)
    lines = text.splitlines()
    path.write_text("# HFRR campaign, synthetic\n" + lines[0] + "\n\n" + "\n".join(lines[1:]))
    df = read_lab_table(path)
    assert list(df.index) == [4, 5, 6, 7, 8]           # comment line 1, header 2, blank 3
    np.testing.assert_allclose(df["d_max_m"].to_numpy(), table["d_max_m"].head(5).to_numpy(),
                               rtol=1e-15)
    data = LabData.from_table(df, STEEL, viscosity=DIESEL)
    assert data.where.path == str(path) and len(data) == 5


def _bad_csv(tmp_path, table, row, col, value):
    bad = table.head(4).drop(columns="depth_true_m").copy()
    bad[col] = bad[col].astype(object)
    bad.loc[row, col] = value
    path = tmp_path / f"bad_{col}.csv"
    bad.to_csv(path, index=False)
    return path


@pytest.mark.parametrize("col,value,pattern", [
    ("load_N", -2.0, r"bad_load_N.csv:4: .*load_N \(load\) must be > 0 N, got -2 N"),
    ("d_max_m", 7e-3, r"bad_d_max_m.csv:4: .*larger than the ball"),
    ("duration_s", -60.0, r"bad_duration_s.csv:4: .*duration_s \(duration\) must be > 0 s"),
    ("sulfur_pct", np.nan, r"bad_sulfur_pct.csv:4: .*sulfur_pct .*not a finite number"),
    ("d_min_m", 1e-3, r"bad_d_min_m.csv:4: smallest scar diameter d_min = 0.001 m exceeds"),
    ("tilt_deg", 95.0, r"bad_tilt_deg.csv:4: .*tilt_deg .*<= 90 deg"),
    ("speed_m_s", "fast", r"bad_speed_m_s.csv:4: column speed_m_s: 'fast' is not a number"),
])
def test_bad_cells_name_file_line_and_quantity(tmp_path, lab, col, value, pattern):
    path = _bad_csv(tmp_path, lab[0], 2, col, value)          # third data row: line 4
    with pytest.raises(DataFileError, match=pattern):
        LabData.from_table(read_lab_table(path), STEEL, viscosity=DIESEL)


def test_bad_files(tmp_path, lab):
    with pytest.raises(DataFileError, match="cannot read"):
        read_lab_table(tmp_path / "missing.csv")
    path = tmp_path / "nocol.csv"
    lab[0].drop(columns=["sulfur_pct"]).head(3).to_csv(path, index=False)
    with pytest.raises(DataFileError, match=r"nocol.csv:1: .*missing column\(s\) sulfur_pct"):
        read_lab_table(path)
    path = tmp_path / "ragged.csv"
    lines = lab[0].head(3).to_csv(index=False).splitlines()
    lines[2] += ",1.0,2.0"
    path.write_text("\n".join(lines))
    with pytest.raises(DataFileError, match=r"ragged.csv:3: malformed CSV"):
        read_lab_table(path)


def test_in_memory_table_errors_name_the_row(lab):
    table = lab[0].copy()
    table.index = [f"test-{i}" for i in range(len(table))]
    table.loc["test-7", "load_N"] = -1.0
    with pytest.raises(InputError, match=r"row test-7: load_N \(load\) must be > 0 N"):
        LabData.from_table(table, STEEL, viscosity=DIESEL)


# ---------------------------------------------------------------- parametrization


def test_noise_free_data_make_the_criterion_invariant():
    """Without noise the true factors give zero variation and both optimizers find them."""
    data = LabData.from_table(lab_table(30, seed=5, noise=0.0), STEEL, viscosity=DIESEL)
    assert criterion_statistics(data, TRUE_PARAMS).variation < 1e-9
    for fit in (fit_gradient(data), fit_random_search(data, seed=0)):
        assert fit.variation < 1e-6, fit.method
        np.testing.assert_allclose(fit.vector, TRUTH, atol=1e-4)


def test_optimizers_agree(fits):
    """Random-search descent and trust-region least squares reach one optimum."""
    g, r = fits
    assert r.converged and g.converged
    assert abs(r.variation - g.variation) < 1e-9 * g.variation
    assert np.all(np.abs(r.vector - g.vector) < 0.01 * g.stderr)
    table = compare_fits(g, r)
    assert table.loc[r.method, "evaluations"] > table.loc[g.method, "evaluations"]


def test_parameters_recovered_within_confidence_intervals(lab, fits):
    _, data = lab
    g, _ = fits
    ci = g.intervals(0.997)
    inside = (ci["lower"] <= TRUTH) & (TRUTH <= ci["upper"])
    assert inside.all(), ci.assign(truth=TRUTH)
    # minimization: the truth cannot beat the optimum on the same data
    assert criterion_statistics(data, TRUE_PARAMS).variation >= g.variation


def test_variation_at_the_noise_floor(lab, fits):
    """Residual scale s against the variation 2 % diameter noise alone leaves; s^2 dof / floor^2
    is chi-square, so s / floor lies within 1 +- 3 / sqrt(2 dof)."""
    _, data = lab
    g, _ = fits
    floor = noise_floor(data, g.params, NOISE)
    dof = g.n - 4
    assert abs(g.sigma / floor - 1) < 3 / np.sqrt(2 * dof), (g.sigma, floor)


def test_interval_coverage_over_seeds():
    """95 % intervals cover the truth in about 95 % of repeated campaigns (40 seeds; binomial
    3-sigma lower bound 0.95 - 3 sqrt(0.95 0.05 / 40) = 0.85)."""
    hits = np.zeros(4)
    n_seeds = 40
    for seed in range(100, 100 + n_seeds):
        data = LabData.from_table(lab_table(40, seed=seed, noise=NOISE), STEEL, viscosity=DIESEL)
        ci = fit_gradient(data, start=TRUE_PARAMS).intervals(0.95)
        hits += ((ci["lower"] <= TRUTH) & (TRUTH <= ci["upper"])).to_numpy()
    assert np.all(hits / n_seeds >= 0.85), hits / n_seeds


def test_unidentifiable_factors_are_reported(lab):
    table = lab[0].assign(acidity_mgKOH_100ml=0.0)
    data = LabData.from_table(table, STEEL, viscosity=DIESEL)
    with pytest.raises(InputError, match="not identifiable"):
        fit_gradient(data)


# ---------------------------------------------------------------- prediction and norms


@pytest.mark.parametrize("method", ["brent", "random"])
def test_prediction_at_lab_conditions_solves_the_generating_cubic(lab, method):
    table, _ = lab
    ball = BallOnPlane(6e-3)
    for _, row in table.head(6).iterrows():
        cond = Conditions(row.load_N, row.speed_m_s, row.temperature_K,
                          row.acidity_mgKOH_100ml, row.sulfur_pct, name="lab")
        h = solve_depth(ball, cond, row.duration_s, params=TRUE_PARAMS,
                        mean_criterion=TRUE_MEAN_CRITERION, materials=STEEL, viscosity=DIESEL,
                        method=method)
        assert h == pytest.approx(row.depth_true_m, rel=1e-9)


def test_service_forecast_matches_generating_model(fits):
    """Fitted model at plunger service conditions against the generating model: within
    3 delta-method standard deviations, and within 3 % in absolute terms."""
    g, _ = fits
    hours = np.array([100.0, 500.0, 1000.0, 2000.0])
    fc = forecast(g, PLUNGER, SERVICE, hours * 3600, materials=STEEL, viscosity=DIESEL)
    truth = np.array([true_plunger_depth(t) for t in hours * 3600])
    err = np.log(fc["depth_m"].to_numpy() / truth)
    assert np.all(np.abs(err) < 3 * fc["depth_rel_std"].to_numpy()), (err, fc["depth_rel_std"])
    assert np.all(np.abs(err) < 0.03)
    assert np.all(np.diff(fc["depth_m"]) > 0)                          # wear grows with time
    assert np.all(np.diff(fc["friction"]) > 0)                         # the film thins relative


def test_norm_is_the_inverse_of_the_forecast(fits):
    g, _ = fits
    kw = dict(materials=STEEL, viscosity=DIESEL)
    t = duration_to_depth(PLUNGER, SERVICE, 10e-6, params=g.params,
                          mean_criterion=g.mean_criterion, **kw)
    h = solve_depth(PLUNGER, SERVICE, t, params=g.params, mean_criterion=g.mean_criterion, **kw)
    assert h == pytest.approx(10e-6, rel=1e-9)


def test_norm_uncertainty_delta_and_bootstrap(lab, fits):
    """Delta-method and bootstrap intervals agree; the generating model's duration lies within."""
    _, data = lab
    g, _ = fits
    kw = dict(materials=STEEL, viscosity=DIESEL)
    d = qualification_norm(g, PLUNGER, SERVICE, 10e-6, method="delta", level=0.997, **kw)
    b = qualification_norm(g, PLUNGER, SERVICE, 10e-6, method="bootstrap", data=data,
                           n_boot=200, seed=2, **kw)
    t_true = duration_to_depth(PLUNGER, SERVICE, 10e-6, params=TRUE_PARAMS,
                               mean_criterion=TRUE_MEAN_CRITERION, **kw)
    assert d.lower <= t_true <= d.upper
    # sd of a bootstrap sd from 200 resamples is about 1/sqrt(400) = 5 %, plus the
    # delta method's own approximation: agree to 35 %
    assert abs(b.ln_std / d.ln_std - 1) < 0.35, (b.ln_std, d.ln_std)
    assert b.lower < d.duration < b.upper


def test_prediction_errors():
    kw = dict(params=TRUE_PARAMS, mean_criterion=TRUE_MEAN_CRITERION, materials=STEEL,
              viscosity=DIESEL)
    with pytest.raises(InputError, match="plunger: duration must be >= 0 s"):
        solve_depth(PLUNGER, SERVICE, -3600.0, **kw)
    with pytest.raises(InputError, match="duration"):
        solve_depth(PLUNGER, SERVICE, np.nan, **kw)
    with pytest.raises(InputError, match="exceeds the geometry"):
        solve_depth(BallOnPlane(6e-3), SERVICE, 1e13, **kw)
    with pytest.raises(InputError, match="plunger: load must be > 0 N"):
        Conditions(load=-20.0, speed=1.0, temperature=343.15, acidity=1.0, sulfur=0.05,
                   name="plunger")
    with pytest.raises(InputError, match="wear-depth limit"):
        duration_to_depth(PLUNGER, SERVICE, 5e-3, **kw)
    with pytest.raises(InputError, match="unknown method"):
        solve_depth(PLUNGER, SERVICE, 3600.0, method="newton", **kw)
    assert solve_depth(PLUNGER, SERVICE, 0.0, **kw) == 0.0


def test_wear_qualification_example_runs(tmp_path, monkeypatch):
    """The example's main() asserts recovery, forecast and norm against the truth."""
    from benchtwin.examples import wear_qualification
    monkeypatch.chdir(tmp_path)
    wear_qualification.main()
    assert (tmp_path / "wear_qualification.png").stat().st_size > 10_000
    res = wear_qualification.run(n_boot=20)
    df = wear_qualification.table(res)
    assert df.columns[0] == "time_s" and len(df) == len(wear_qualification.HOURS)
