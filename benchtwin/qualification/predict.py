"""Wear prediction from the parametrized criterion model.

With the mean criterion ``Vw_mean`` of the fit, the criterion equality

    Vw(h; t) = rho V(h) v / (f_b(h) N t) = Vw_mean                       (1)

is an equation for the wear depth ``h`` (and with it the scar or strip width)
after a duration ``t`` (method paper, Fig. 12).  ``ln Vw`` increases strictly
with ``h``: ``d ln V / d ln h >= 3/2`` for a cap or a segment, while the film
term lowers it by ``u / (1 + u) h / g < 1``; so the root is unique, and it is
bracketed in ``(0, max_depth)`` and found by Brent's method.  The method's
own route -- minimizing ``|ln Vw(h) - ln Vw_mean|`` by random-search descent
over ``ln h`` -- is ``method="random"``, kept to compare.

The same equation at other conditions (load, speed, temperature, fuel) and
another geometry (:class:`~benchtwin.library.tribology.CylinderOnPlane` for a
plunger) is the extrapolation from the lab test to service.

Uncertainty of ``h``: by the implicit-function theorem,
``d ln h / d beta = -(d F / d beta) / (d F / d ln h)`` for
``F = ln Vw(h) - ln Vw_mean`` and ``beta = (log10 k_So, k_A, k_S, ln Vw_mean)``;
``var(ln h) = grad^T C grad`` with the fit's covariance ``C`` (delta method).
"""

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..errors import InputError
from ..library.tribology import criterion_for_depth, log_criterion_gradient, sommerfeld_number
from ..library.tribology._checks import check


@dataclass(frozen=True)
class Conditions:
    """Operating conditions of a contact.

    Parameters
    ----------
    load : float, normal load, N (> 0)
    speed : float, mean sliding speed, m/s (> 0)
    temperature : float, fuel temperature, K (> 0)
    acidity : float, fuel acidity, mg KOH / 100 cm^3 (>= 0)
    sulfur : float, fuel sulfur content, mass % (0..100)
    name : str, label for tables and plots
    """

    load: float
    speed: float
    temperature: float
    acidity: float
    sulfur: float
    name: str = "conditions"

    def __post_init__(self):
        for q, unit, lo, lo_open, hi in (("load", "N", 0.0, True, None),
                                         ("speed", "m/s", 0.0, True, None),
                                         ("temperature", "K", 0.0, True, None),
                                         ("acidity", "mg KOH/100 cm^3", 0.0, False, None),
                                         ("sulfur", "mass %", 0.0, False, 100.0)):
            check(f"{self.name}: {q}", getattr(self, q), unit=unit, lo=lo, lo_open=lo_open, hi=hi)


def _log_criterion(geometry, h, cond, mu, params, materials, duration):
    return np.log(criterion_for_depth(geometry, h, load=cond.load, speed=cond.speed,
                                      duration=duration, viscosity=mu, acidity=cond.acidity,
                                      sulfur=cond.sulfur, materials=materials, params=params))


def _random_root(F, lo, hi, seed, tol):
    """Random-search descent on |F(z)| over the interval [lo, hi] (the method's solver)."""
    rng = np.random.default_rng(seed)
    z = (lo + hi) / 2
    fz = abs(F(z))
    step = (hi - lo) / 4
    fails = 0
    while step > tol:
        y = float(np.clip(z + step * rng.choice((-1.0, 1.0)) * rng.uniform(0.5, 1.0), lo, hi))
        fy = abs(F(y))
        if fy < fz:
            z, fz, step, fails = y, fy, step * 1.5, 0
        else:
            fails += 1
            if fails >= 4:
                step, fails = step / 2, 0
    return z


def solve_depth(geometry, conditions, duration, *, params, mean_criterion, materials, viscosity,
                method="brent", seed=0):
    """Wear depth (m) after ``duration`` (s, >= 0) from eq. (1) of the module.

    Parameters
    ----------
    geometry : BallOnPlane or CylinderOnPlane
    conditions : Conditions
    duration : float, s
    params : CriterionParameters
    mean_criterion : float
    materials : Materials
    viscosity : callable, ``viscosity(T_K) -> Pa.s``
    method : {"brent", "random"}

    Raises
    ------
    InputError
        Negative or NaN duration; wear beyond the geometry (deeper than ``max_depth``).
    """
    from scipy.optimize import brentq
    t = float(check(f"{conditions.name}: duration", duration, unit="s", lo=0.0))
    if t == 0.0:
        return 0.0
    mu = float(viscosity(conditions.temperature))
    target = np.log(check("mean criterion", mean_criterion, unit="", lo=0.0, lo_open=True))
    z_lo = np.log(geometry.max_depth) - 40.0            # e^-40 of the radius: "no wear"
    z_hi = np.log(geometry.max_depth * (1 - 1e-9))

    def F(z):
        return float(_log_criterion(geometry, np.exp(z), conditions, mu, params, materials, t)
                     - target)
    if F(z_hi) < 0:
        raise InputError(f"{conditions.name}: after {t:g} s the predicted wear exceeds the "
                         f"geometry (depth > {geometry.max_depth:g} m)",
                         hint="shorten the duration; the model holds for shallow wear only")
    if F(z_lo) > 0:
        return float(np.exp(z_lo))
    if method == "brent":
        z = brentq(F, z_lo, z_hi, xtol=1e-13, rtol=1e-14, maxiter=500)
    elif method == "random":
        z = _random_root(F, z_lo, z_hi, seed, 1e-12)
    else:
        raise InputError(f"unknown method {method!r}", hint="use 'brent' or 'random'")
    return float(np.exp(z))


def depth_gradient(geometry, conditions, depth, duration, *, params, materials, viscosity):
    """``d ln h / d (log10 k_So, k_A, k_S, ln Vw_mean)`` at a solution of eq. (1)."""
    mu = float(viscosity(conditions.temperature))
    So = sommerfeld_number(mu, conditions.speed, materials.hardness, geometry.gap(depth),
                           conditions.acidity, conditions.sulfur, k_A=params.k_A, k_S=params.k_S)
    dF_dbeta = np.append(log_criterion_gradient(So, conditions.acidity, conditions.sulfur,
                                                params.k_So)[0], -1.0)
    eps = 1e-6
    lv = [_log_criterion(geometry, depth * np.exp(s * eps), conditions, mu, params, materials,
                         duration) for s in (-1.0, 1.0)]
    dF_dlnh = float((lv[1] - lv[0]) / (2 * eps))
    return -dF_dbeta / dF_dlnh


def forecast(fit, geometry, conditions, durations, *, materials, viscosity, method="brent"):
    """Wear against time at ``conditions``: one row per duration.

    Parameters
    ----------
    fit : Fit
        From :mod:`.parametrize` (factors, mean criterion, covariance).
    geometry : BallOnPlane or CylinderOnPlane
    conditions : Conditions
    durations : array of float, s (>= 0)

    Returns
    -------
    pandas.DataFrame
        ``time_s``, ``depth_m``, ``width_m``, ``volume_m3``, ``friction`` (boundary-friction
        coefficient), ``depth_rel_std`` (relative standard deviation of the depth, delta
        method); indexed by duration.
    """
    t = check(f"{conditions.name}: duration", np.atleast_1d(durations), unit="s", lo=0.0)
    mu = float(viscosity(conditions.temperature))
    rows = []
    for ti in t:
        h = solve_depth(geometry, conditions, ti, params=fit.params,
                        mean_criterion=fit.mean_criterion, materials=materials,
                        viscosity=viscosity, method=method)
        gap = float(geometry.gap(h))
        So = 0.0 if gap == 0.0 else sommerfeld_number(
            mu, conditions.speed, materials.hardness, gap, conditions.acidity, conditions.sulfur,
            k_A=fit.params.k_A, k_S=fit.params.k_S)
        f = materials.f_dry / (1 + fit.params.k_So * So)    # no gap: dry friction
        if h == 0.0:
            rows.append((ti, 0.0, 0.0, 0.0, float(f), 0.0))
            continue
        g = depth_gradient(geometry, conditions, h, ti, params=fit.params, materials=materials,
                           viscosity=viscosity)
        rows.append((ti, h, float(geometry.width(h)), float(geometry.volume(h)), float(f),
                     float(np.sqrt(g @ fit.covariance @ g))))
    df = pd.DataFrame(rows, columns=["time_s", "depth_m", "width_m", "volume_m3", "friction",
                                     "depth_rel_std"])
    df.index = pd.Index(df["time_s"], name="time_s")
    df.attrs["conditions"] = conditions.name
    return df
