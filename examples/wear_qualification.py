"""Virtual qualification of a fuel's anti-wear properties: from a lab campaign to a plunger norm.

Sixty HFRR-like ball-on-plane tests (6 mm steel ball; loads, speeds, temperatures,
fuel acidity and sulfur varied; scar diameters measured with 2 % noise under a
tilt) are generated from known criterion factors, written to CSV and read back.
The factors that make the volumetric-wear criterion an invariant are found by
the method's random-search descent and by scipy least squares; with the mean
criterion the wear of a fuel-injection-pump plunger (8 mm, 10 mm contact,
2 um clearance, 20 N side force, 1 m/s, 70 C) is forecast against time, and the
norm -- the service time to a 10 um wear depth -- is given with its interval.

What to look at (``wear_qualification.png``): the criterion's scatter before
and after the fit, the descent reaching the noise floor, measured against
predicted lab wear depths, and the plunger forecast with its 95 % band, the
generating model (dashed) and the norm.  ``main()`` checks each against the
known truth.

The plunger forecast agreeing with the generating model checks the machinery
(fit, intervals, extrapolation), not the physics: the synthetic truth is the
criterion model itself.
"""

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from benchtwin.library.tribology import BallOnPlane, CylinderOnPlane
from benchtwin.qualification import (LabData, compare_fits, criterion_statistics, fit_gradient,
                                     fit_random_search, noise_floor, read_lab_table)
from benchtwin.qualification.norms import duration_to_depth, qualification_norm
from benchtwin.qualification.predict import Conditions, forecast, solve_depth
from benchtwin.qualification.synthetic import (DIESEL, STEEL, TRUE_MEAN_CRITERION, TRUE_PARAMS,
                                               lab_table)

NOISE = 0.02                 # relative scatter of each measured scar diameter
DEPTH_LIMIT = 10e-6          # m, admissible wear depth of the plunger
PLUNGER = CylinderOnPlane(8e-3, length=10e-3, clearance=2e-6)
SERVICE = Conditions(load=20.0, speed=1.0, temperature=343.15, acidity=1.0, sulfur=0.05,
                     name="plunger in service")
HOURS = np.linspace(0.0, 2000.0, 81)


@dataclass
class WearStudy:
    """Everything the example computes."""

    data: LabData
    start: object
    random: object
    gradient: object
    floor: float
    lab_predicted: np.ndarray
    service: pd.DataFrame
    service_true: np.ndarray
    norm_delta: object
    norm_boot: object
    norm_true: float


def build(n=60, seed=1):
    """The lab campaign as a table (this example has no DAE: build() returns data, not a system)."""
    return lab_table(n, seed=seed, noise=NOISE)


def _true_service_depth(t):
    return solve_depth(PLUNGER, SERVICE, t, params=TRUE_PARAMS, mean_criterion=TRUE_MEAN_CRITERION,
                       materials=STEEL, viscosity=DIESEL)


def run(n=60, seed=1, n_boot=300):
    # the campaign goes through a CSV file, as a real one would
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "hfrr_campaign.csv"
        build(n, seed).drop(columns="depth_true_m").to_csv(path, index=False)
        data = LabData.from_table(read_lab_table(path), STEEL, viscosity=DIESEL)
    # parametrization: the method's random-search descent and a gradient optimizer
    random = fit_random_search(data, seed=0)
    gradient = fit_gradient(data)
    floor = noise_floor(data, gradient.params, NOISE)
    # every lab test predicted back from the mean criterion
    lab_predicted = np.array([
        solve_depth(BallOnPlane(D), Conditions(N, v, T, A, S, name="lab"), t,
                    params=gradient.params, mean_criterion=gradient.mean_criterion,
                    materials=STEEL, viscosity=DIESEL)
        for D, N, v, T, A, S, t in zip(data.ball_diameter, data.load, data.speed,
                                       data.temperature, data.acidity, data.sulfur,
                                       data.duration)])
    # extrapolation to the plunger in service, and the norm
    kw = dict(materials=STEEL, viscosity=DIESEL)
    service = forecast(gradient, PLUNGER, SERVICE, HOURS * 3600.0, **kw)
    service_true = np.array([_true_service_depth(t) for t in HOURS * 3600.0])
    norm_delta = qualification_norm(gradient, PLUNGER, SERVICE, DEPTH_LIMIT, method="delta", **kw)
    norm_boot = qualification_norm(gradient, PLUNGER, SERVICE, DEPTH_LIMIT, method="bootstrap",
                                   data=data, n_boot=n_boot, seed=0, **kw)
    norm_true = duration_to_depth(PLUNGER, SERVICE, DEPTH_LIMIT, params=TRUE_PARAMS,
                                  mean_criterion=TRUE_MEAN_CRITERION, **kw)
    return WearStudy(data, criterion_statistics(data, [8.0, 0.0, 0.0]), random, gradient, floor,
                     lab_predicted, service, service_true, norm_delta, norm_boot, norm_true)


def table(res):
    """The plunger forecast, ``time_s`` first."""
    df = res.service.reset_index(drop=True)
    return df.assign(depth_true_m=res.service_true)


def plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    # 1 criterion per test: no acidity or sulfur effect against the fitted factors
    fitted = criterion_statistics(res.data, res.gradient.params)
    a = ax[0, 0]
    a.semilogy(res.start.values / res.start.mean, "o", mfc="none",
               label=f"k_So = 1e8, k_A = k_S = 0: variation {res.start.variation:.2f}")
    a.semilogy(fitted.values / fitted.mean, ".", label=f"fitted: variation {fitted.variation:.3f}")
    a.axhline(1.0, color="k", lw=0.8)
    a.set_xlabel("lab test")
    a.set_ylabel("Vw / mean Vw")
    a.set_title("criterion made an invariant")
    a.legend(fontsize=8)
    # 2 the random-search descent
    a = ax[0, 1]
    a.semilogy(res.random.history, label=f"random search ({res.random.evaluations} evaluations)")
    a.axhline(res.gradient.variation, color="C1", ls="--",
              label=f"least squares ({res.gradient.evaluations} evaluations)")
    a.axhline(res.floor, color="k", ls=":", label=f"noise floor {res.floor:.3f}")
    a.set_xlabel("improvement")
    a.set_ylabel("variation of the criterion")
    a.set_title("parametrization")
    a.legend(fontsize=8)
    # 3 lab tests: measured against predicted depth
    a = ax[1, 0]
    h = res.data.scar.depth * 1e6
    a.loglog(h, res.lab_predicted * 1e6, ".")
    a.loglog([h.min(), h.max()], [h.min(), h.max()], "k-", lw=0.8)
    a.set_xlabel("measured wear depth [um]")
    a.set_ylabel("predicted wear depth [um]")
    a.set_title("lab tests predicted back")
    # 4 plunger forecast and norm
    a = ax[1, 1]
    d = res.service["depth_m"].to_numpy() * 1e6
    s = res.service["depth_rel_std"].to_numpy()
    a.plot(HOURS, d, label="forecast")
    a.fill_between(HOURS, d * np.exp(-1.96 * s), d * np.exp(1.96 * s), alpha=0.3, label="95 %")
    a.plot(HOURS, res.service_true * 1e6, "k--", lw=1, label="generating model")
    a.axhline(DEPTH_LIMIT * 1e6, color="r", lw=0.8)
    n = res.norm_delta
    a.axvspan(n.lower / 3600, n.upper / 3600, color="r", alpha=0.2)
    a.axvline(n.hours, color="r", lw=0.8, label=f"norm {n.hours:.0f} h "
              f"[{n.lower / 3600:.0f}, {n.upper / 3600:.0f}]")
    a.set_xlabel("service time [h]")
    a.set_ylabel("plunger wear depth [um]")
    a.set_title("extrapolation to the plunger")
    a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    res = run()
    plot(res, "wear_qualification.png")
    g, r = res.gradient, res.random
    print(compare_fits(r, g).to_string())
    print(g.intervals().assign(truth=np.append(TRUE_PARAMS.vector,
                                               np.log(TRUE_MEAN_CRITERION))).to_string())
    # the two optimizers agree
    assert abs(r.variation / g.variation - 1) < 1e-9
    # the generating factors lie in the 99.7 % intervals
    ci = g.intervals(0.997)
    truth = np.append(TRUE_PARAMS.vector, np.log(TRUE_MEAN_CRITERION))
    assert ((ci["lower"] <= truth) & (truth <= ci["upper"])).all()
    # the residual scale is at the noise floor (chi-square, 3 sigma)
    assert abs(g.sigma / res.floor - 1) < 3 / np.sqrt(2 * (g.n - 4)), (g.sigma, res.floor)
    # the plunger forecast matches the generating model within 3 standard deviations
    err = np.log(res.service["depth_m"].to_numpy()[1:] / res.service_true[1:])
    assert np.all(np.abs(err) < 3 * res.service["depth_rel_std"].to_numpy()[1:])
    # the norm: the generating model's duration lies in the interval, both methods agree
    nd, nb = res.norm_delta, res.norm_boot
    assert nd.lower <= res.norm_true <= nd.upper
    assert abs(nb.ln_std / nd.ln_std - 1) < 0.35
    print(f"variation: {res.start.variation:.3f} (k_A = k_S = 0) -> {g.variation:.4f} fitted, "
          f"noise floor {res.floor:.4f}")
    print(f"plunger forecast vs generating model: max |error| {np.max(np.abs(err)) * 100:.2f} %")
    print(f"norm: {DEPTH_LIMIT * 1e6:.0f} um after {nd.hours:.0f} h, 95 % "
          f"[{nd.lower / 3600:.0f}, {nd.upper / 3600:.0f}] h (delta), "
          f"[{nb.lower / 3600:.0f}, {nb.upper / 3600:.0f}] h (bootstrap); "
          f"generating model {res.norm_true / 3600:.0f} h; plot in wear_qualification.png")


if __name__ == "__main__":
    main()
