"""Parametrization of the criterion model: the factors that make the criterion an invariant.

For chosen factors ``x = (log10 k_So, k_A, k_S)`` every lab test gives a
criterion value ``Vw_i(x)`` (:mod:`benchtwin.library.tribology.criterion`);
their statistics (mean, standard deviation, variation ``dVw = std / mean``) say
how well the model makes the tests similar.  The factors chosen minimize the
variation (method paper, Fig. 11), and the mean criterion at the optimum is the
one wear is predicted with.

Two optimizers on one objective, to compare:

* :func:`fit_random_search` -- the method's random-search descent: from the
  current point try a step of length ``s`` along a random unit direction (and
  its opposite); accept an improvement and lengthen the step by 1.5, else after
  ``2 p`` failures halve it; stop when ``s`` falls below ``tol`` (Rastrigin's
  adaptive random search).  Seeded, so it repeats.
* :func:`fit_gradient` -- trust-region least squares (``scipy.optimize.least_squares``)
  on the residuals ``r_i = Vw_i / mean(Vw) - 1`` (so ``sum r_i^2 = n dVw^2``),
  with the analytic Jacobian.

Uncertainty.  At the optimum the estimates are linearized in each test's
residual (least-squares asymptotics, Seber & Wild 2003, ch. 2) and their
covariance is the heteroscedasticity-consistent sandwich of
:func:`covariance_at`; the residual scale is ``s^2 = sum r_i^2 / (n - p - 1)``
(one degree of freedom for the mean, p for the factors).  The level enters
through ``ln mean = ln mean(Vw(x))``, ``g = d ln(mean) / dx``.
:func:`bootstrap` refits resampled tables instead.

:func:`noise_floor` is the variation measurement noise alone would leave, for
a relative scatter of the scar diameters: a fitted variation near it means the
model explains the data down to the noise.

References
----------
L. A. Rastrigin, "The convergence of the random search method in the
extremal control of a many-parameter system", Automation and Remote Control
24 (1963) 1337-1342.
G. A. F. Seber, C. J. Wild, Nonlinear Regression, Wiley (2003),
https://doi.org/10.1002/0471725315
"""

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..errors import InputError
from ..library.tribology import CriterionParameters
from ..library.tribology.criterion import LN10
from .labdata import LabData

#: Search box for (log10 k_So, k_A, k_S): wide enough for fuels in boundary lubrication.
DEFAULT_BOUNDS = (np.array([0.0, -5.0, -50.0]), np.array([16.0, 5.0, 50.0]))


@dataclass(frozen=True)
class CriterionStatistics:
    """Criterion values of the lab tests for given factors, and their statistics."""

    values: np.ndarray    #: Vw per test
    mean: float           #: mean criterion
    std: float            #: standard deviation (population, ddof = 0)
    variation: float      #: std / mean
    n: int


def criterion_statistics(data, params):
    """Statistics of the criterion over the lab tests for factors ``params``.

    Parameters
    ----------
    data : LabData
    params : CriterionParameters or array (log10_k_So, k_A, k_S)
    """
    x = params.vector if isinstance(params, CriterionParameters) else np.asarray(params, float)
    v = np.exp(data.log_criterion(x))
    m = float(v.mean())
    s = float(v.std())
    return CriterionStatistics(values=v, mean=m, std=s, variation=s / m, n=len(v))


def variation(data, x):
    """Variation ``std / mean`` of the criterion for factor vector ``x``."""
    v = np.exp(data.log_criterion(np.asarray(x, float)))
    return float(v.std() / v.mean())


def _residuals(data, x):
    v = np.exp(data.log_criterion(x))
    return v / v.mean() - 1.0


def _jacobian(data, x):
    """d r_i / d x of r_i = Vw_i / mean - 1 (analytic, eq. (2) of the criterion module)."""
    u = data.film_term(x)
    w = u / (1.0 + u)
    G = np.column_stack([LN10 * w, w * data.acidity, w * data.sulfur])   # d ln Vw_i / dx
    v = np.exp(data.log_criterion(x))
    q = v / v.mean()
    g = (q[:, None] * G).mean(axis=0)                                   # d ln mean / dx
    return q[:, None] * (G - g), g


@dataclass(frozen=True)
class Fit:
    """Factors that minimize the criterion's variation, with their uncertainty.

    ``covariance`` is over ``(log10_k_So, k_A, k_S, ln_mean)``.
    """

    method: str
    params: CriterionParameters
    mean_criterion: float
    variation: float
    sigma: float
    covariance: np.ndarray
    n: int
    evaluations: int
    converged: bool
    history: np.ndarray = field(default=None, repr=False)   #: variation after each improvement

    NAMES = CriterionParameters.NAMES + ("ln_mean",)

    @property
    def vector(self):
        """``(log10_k_So, k_A, k_S, ln mean criterion)``."""
        return np.append(self.params.vector, np.log(self.mean_criterion))

    @property
    def stderr(self):
        return np.sqrt(np.diag(self.covariance))

    def intervals(self, level=0.95):
        """Estimates with Student-t confidence intervals (``n - 4`` degrees of freedom)."""
        from scipy import stats
        q = stats.t.ppf(0.5 + level / 2, self.n - len(self.NAMES))
        est, se = self.vector, self.stderr
        return pd.DataFrame({"estimate": est, "stderr": se, "lower": est - q * se,
                             "upper": est + q * se}, index=list(self.NAMES))


def covariance_at(data, x):
    """Covariance of ``(x, ln mean)`` at factors ``x`` and the residual scale ``s``.

    Heteroscedasticity-consistent (sandwich, HC3 leverage correction): the
    criterion's scatter differs from test to test (its sensitivity to the scar
    diameters falls as the film term grows), which the plain ``s^2 (J^T J)^-1``
    ignores; on repeated synthetic campaigns the plain form covered the truth
    in 86-89 % of 95 % intervals, the sandwich in 92-96 %.  Each test's
    influence is ``phi_i = -(J^T J)^-1 J_i r_i~`` on the factors and
    ``r_i~ / n + g^T phi_i`` on ``ln mean``, ``r_i~ = r_i / (1 - H_ii)``;
    the covariance is ``sum_i phi_i phi_i^T``.

    References
    ----------
    J. G. MacKinnon, H. White, "Some heteroskedasticity-consistent covariance matrix
    estimators with improved finite sample properties", J. Econometrics 29 (1985)
    305-325, https://doi.org/10.1016/0304-4076(85)90158-7
    """
    x = np.asarray(x, dtype=float)
    n, p = len(data), len(x)
    if n <= p + 1:
        raise InputError(f"{n} lab tests cannot fix {p} factors and a mean criterion",
                         hint=f"give at least {p + 2} tests (far more for useful intervals)")
    r = _residuals(data, x)
    J, g = _jacobian(data, x)
    s2 = float(r @ r) / (n - p - 1)
    JTJ = J.T @ J
    if np.linalg.cond(JTJ) > 1e14:
        raise InputError("the factors are not identifiable from these tests (singular J^T J)",
                         hint="vary acidity, sulfur, viscosity, speed and load between tests; "
                              "with the film term u = k_So So >> 1 everywhere k_So merges "
                              "into the mean criterion")
    A = np.linalg.inv(JTJ)
    leverage = np.einsum("ij,jk,ik->i", J, A, J)
    r_adj = r / (1.0 - np.minimum(leverage, 0.99))
    phi_x = -(J * r_adj[:, None]) @ A                      # Gauss-Newton step, (n, p)
    phi = np.column_stack([phi_x, r_adj / n + phi_x @ g])
    return phi.T @ phi, float(np.sqrt(s2))


def _make_fit(data, x, method, evaluations, converged, history=None):
    stats_ = criterion_statistics(data, x)
    cov, s = covariance_at(data, x)
    return Fit(method=method, params=CriterionParameters.from_vector(x),
               mean_criterion=stats_.mean, variation=stats_.variation, sigma=s,
               covariance=cov, n=len(data), evaluations=evaluations, converged=converged,
               history=history)


def _start_and_bounds(start, bounds):
    lo, hi = (np.asarray(b, dtype=float) for b in (bounds or DEFAULT_BOUNDS))
    x0 = (lo + hi) / 2 if start is None else (
        start.vector if isinstance(start, CriterionParameters) else np.asarray(start, float))
    if np.any(x0 < lo) or np.any(x0 > hi):
        raise InputError(f"start {x0} lies outside the search box [{lo}, {hi}]")
    return x0, lo, hi


def fit_random_search(data, *, start=None, bounds=None, seed=0, step=0.25, tol=1e-7,
                      max_evaluations=20000):
    """Random-search descent on the criterion's variation (the method's optimizer).

    Parameters
    ----------
    data : LabData
    start : CriterionParameters or array, optional
        First point; the centre of ``bounds`` by default.
    bounds : (lower, upper) arrays, optional
        Search box of (log10_k_So, k_A, k_S); :data:`DEFAULT_BOUNDS` by default.
    seed : int
        Seed of the random directions.
    step : float
        First step, as a fraction of the box size in each coordinate.
    tol : float
        Stop when the step (fraction of the box) is below ``tol``.

    Returns
    -------
    Fit
    """
    x, lo, hi = _start_and_bounds(start, bounds)
    scale = hi - lo
    rng = np.random.default_rng(seed)
    fx = variation(data, x)
    evals, fails, p = 1, 0, len(x)
    history = [fx]
    while step > tol and evals < max_evaluations:
        d = rng.normal(size=p)
        d /= np.linalg.norm(d)
        for sign in (1.0, -1.0):
            y = np.clip(x + sign * step * scale * d, lo, hi)
            fy = variation(data, y)
            evals += 1
            if fy < fx:
                x, fx = y, fy
                history.append(fx)
                step *= 1.5
                fails = 0
                break
        else:
            fails += 1
            if fails >= 2 * p:
                step *= 0.5
                fails = 0
    return _make_fit(data, x, "random search", evals, step <= tol, np.array(history))


def fit_gradient(data, *, start=None, bounds=None):
    """Trust-region least squares on ``r_i = Vw_i / mean - 1`` (scipy), analytic Jacobian.

    Same objective as :func:`fit_random_search`: ``sum r_i^2 = n variation^2``.
    """
    from scipy.optimize import least_squares
    x0, lo, hi = _start_and_bounds(start, bounds)
    sol = least_squares(lambda x: _residuals(data, x), x0, jac=lambda x: _jacobian(data, x)[0],
                        bounds=(lo, hi), method="trf", x_scale="jac", xtol=1e-14, ftol=1e-15,
                        gtol=1e-15, max_nfev=2000)
    return _make_fit(data, sol.x, "gradient (scipy least_squares)", int(sol.nfev + sol.njev),
                     bool(sol.status > 0))


def compare_fits(*fits):
    """One row per fit: factors, mean criterion, variation, evaluations."""
    rows = {f.method: dict(zip(Fit.NAMES, f.vector), variation=f.variation,
                           evaluations=f.evaluations, converged=f.converged) for f in fits}
    return pd.DataFrame(rows).T


def noise_floor(data, params, rel_sigma):
    """Variation of the criterion that scar-measurement noise alone leaves.

    Each measured diameter (``d_max``, ``d_min``) scatters with relative standard
    deviation ``rel_sigma``; the criterion's sensitivity to each is taken by
    central differences through the whole chain (tilt, equal-area width, depth,
    volume, Sommerfeld number), so ``floor^2 = mean_i sum_k (d ln Vw_i / d ln d_k)^2
    rel_sigma^2``.
    """
    x = params.vector if isinstance(params, CriterionParameters) else np.asarray(params, float)
    from ..library.tribology import scar_from_diameters
    # d_min as measured is d_2 sin(tilt): its relative error is that of d_2, so the
    # scar is rebuilt from (d_1, d_2) seen face on
    eps = 1e-6
    m, f, H = data.materials.density, data.materials.f_dry, data.materials.hardness
    var = np.zeros(len(data))
    for k in range(2):
        lnv = []
        for sgn in (-1.0, 1.0):
            d1 = data.scar.d_1 * (np.exp(sgn * eps) if k == 0 else 1.0)
            d2 = data.scar.d_2 * (np.exp(sgn * eps) if k == 1 else 1.0)
            s = scar_from_diameters(data.ball_diameter, np.maximum(d1, d2), np.minimum(d1, d2))
            base = np.log(m * s.volume * data.speed / (f * data.load * data.duration))
            u = np.exp(LN10 * x[0] + np.log(data.viscosity * data.speed / (H * s.depth))
                       + x[1] * data.acidity + x[2] * data.sulfur)
            lnv.append(base + np.log1p(u))
        var += ((lnv[1] - lnv[0]) / (2 * eps)) ** 2
    return float(rel_sigma * np.sqrt(var.mean()))


def bootstrap(data, fit, *, n_boot=200, seed=0):
    """Refit the factors on ``n_boot`` tables resampled with replacement (gradient optimizer).

    Returns
    -------
    numpy.ndarray, shape (n_boot, 4)
        ``(log10_k_So, k_A, k_S, ln mean)`` of each refit, started at ``fit``.
    """
    from scipy.optimize import least_squares
    rng = np.random.default_rng(seed)
    lo, hi = DEFAULT_BOUNDS
    out = np.empty((n_boot, 4))
    n = len(data)
    for b in range(n_boot):
        sub = data.subset(rng.integers(0, n, n))
        sol = least_squares(lambda x, sub=sub: _residuals(sub, x), fit.params.vector,
                            jac=lambda x, sub=sub: _jacobian(sub, x)[0], bounds=(lo, hi), method="trf",
                            x_scale="jac", xtol=1e-12, ftol=1e-12)
        out[b, :3] = sol.x
        out[b, 3] = np.log(np.exp(sub.log_criterion(sol.x)).mean())
    return out


__all__ = ["LabData", "CriterionStatistics", "criterion_statistics", "variation", "Fit",
           "covariance_at", "fit_random_search", "fit_gradient", "compare_fits", "noise_floor",
           "bootstrap", "DEFAULT_BOUNDS"]
