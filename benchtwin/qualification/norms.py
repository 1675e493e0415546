"""Qualification norms: the duration at which the wear depth reaches a limit.

Eq. (1) of :mod:`.predict` read the other way: at the limit depth ``h_lim``
the duration is explicit,

    t_lim = rho V(h_lim) v / (f_b(h_lim) N Vw_mean),                      (1)

so ``ln t_lim = ln(rho V v / (f_dry N)) + ln(1 + u(h_lim)) - ln Vw_mean`` and its
gradient against ``beta = (log10 k_So, k_A, k_S, ln Vw_mean)`` is
``(u / (1 + u) (ln 10, A, S), -1)``.

Uncertainty, two ways:

* ``"delta"`` -- ``var(ln t_lim) = grad^T C grad`` with the fit's covariance;
  the interval ``t_lim exp(+-z sd)`` (log-normal, as ``t_lim > 0``).
* ``"bootstrap"`` -- refit on tables resampled with replacement
  (:func:`~.parametrize.bootstrap`) and take percentiles of ``t_lim``
  (Efron & Tibshirani 1993, ch. 13).

References
----------
B. Efron, R. J. Tibshirani, An Introduction to the Bootstrap, Chapman & Hall
(1993), https://doi.org/10.1201/9780429246593
"""

from dataclasses import dataclass

import numpy as np

from ..library.tribology import CriterionParameters, log_criterion_gradient, sommerfeld_number
from ..library.tribology._checks import check
from ..errors import InputError


@dataclass(frozen=True)
class DurationNorm:
    """Duration to a wear-depth limit with its uncertainty."""

    depth_limit: float        #: m
    duration: float           #: s, from the fitted model
    ln_std: float             #: standard deviation of ln(duration)
    lower: float              #: s, lower end of the interval
    upper: float              #: s, upper end of the interval
    level: float              #: confidence level of [lower, upper]
    method: str               #: "delta" or "bootstrap"
    samples: np.ndarray = None  #: bootstrap durations, s

    @property
    def hours(self):
        return self.duration / 3600.0


def duration_to_depth(geometry, conditions, depth_limit, *, params, mean_criterion, materials,
                      viscosity):
    """Duration (s) after which the wear depth reaches ``depth_limit`` (m), eq. (1).

    Parameters
    ----------
    geometry : BallOnPlane or CylinderOnPlane
    conditions : predict.Conditions
    depth_limit : float, m, in (0, max_depth)
    params : CriterionParameters; mean_criterion : float
    materials : Materials; viscosity : callable ``T_K -> Pa.s``
    """
    h = float(check(f"{conditions.name}: wear-depth limit", depth_limit, unit="m", lo=0.0,
                    lo_open=True, hi=geometry.max_depth))
    mu = viscosity(conditions.temperature)
    So = sommerfeld_number(mu, conditions.speed, materials.hardness, geometry.gap(h),
                           conditions.acidity, conditions.sulfur, k_A=params.k_A, k_S=params.k_S)
    f = materials.f_dry / (1.0 + params.k_So * So)
    return float(materials.density * geometry.volume(h) * conditions.speed
                 / (f * conditions.load * mean_criterion))


def qualification_norm(fit, geometry, conditions, depth_limit, *, materials, viscosity,
                       method="delta", level=0.95, data=None, n_boot=200, seed=0):
    """The norm: duration to ``depth_limit`` with its confidence interval.

    Parameters
    ----------
    fit : parametrize.Fit
    method : {"delta", "bootstrap"}
    level : float
        Confidence level of the interval.
    data : LabData
        The fitted lab data; needed for ``method="bootstrap"``.
    n_boot, seed : int
        Bootstrap resamples and their seed.

    Returns
    -------
    DurationNorm
    """
    from scipy import stats
    kw = dict(materials=materials, viscosity=viscosity)
    t = duration_to_depth(geometry, conditions, depth_limit, params=fit.params,
                          mean_criterion=fit.mean_criterion, **kw)
    if method == "delta":
        mu = viscosity(conditions.temperature)
        So = sommerfeld_number(mu, conditions.speed, materials.hardness,
                               geometry.gap(depth_limit), conditions.acidity, conditions.sulfur,
                               k_A=fit.params.k_A, k_S=fit.params.k_S)
        g = np.append(log_criterion_gradient(So, conditions.acidity, conditions.sulfur,
                                             fit.params.k_So)[0], -1.0)
        sd = float(np.sqrt(g @ fit.covariance @ g))
        z = stats.norm.ppf(0.5 + level / 2)
        return DurationNorm(depth_limit, t, sd, t * np.exp(-z * sd), t * np.exp(z * sd), level,
                            "delta")
    if method == "bootstrap":
        if data is None:
            raise InputError("the bootstrap needs the lab data the fit was made on",
                             hint="pass data=LabData.from_table(...)")
        from .parametrize import bootstrap
        beta = bootstrap(data, fit, n_boot=n_boot, seed=seed)
        ts = np.array([duration_to_depth(geometry, conditions, depth_limit,
                                         params=CriterionParameters.from_vector(b[:3]),
                                         mean_criterion=float(np.exp(b[3])), **kw)
                       for b in beta])
        lo, hi = np.quantile(ts, [0.5 - level / 2, 0.5 + level / 2])
        return DurationNorm(depth_limit, t, float(np.std(np.log(ts), ddof=1)), float(lo),
                            float(hi), level, "bootstrap", ts)
    raise InputError(f"unknown method {method!r}", hint="use 'delta' or 'bootstrap'")
