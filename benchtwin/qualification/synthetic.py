"""Synthetic lab tables from known factors, for checking the workflow end to end.

The generating model is the criterion model itself, solved here independently
of :mod:`.predict`: for a ball of radius ``R`` the equality ``Vw(h) = Vw_mean``
with ``V = pi h^2 (3R - h) / 3`` and ``1 + k_So So = (h + K) / h``,
``K = k_So mu v exp(k_A A + k_S S) / H``, is the cubic

    h (3R - h) (h + K) = 3 f_dry N t Vw_mean / (pi rho v),

whose root in (0, R) is unique (the left side increases there).  The true
scar (equal-area width ``d``) is given an aspect ``exp(+-delta)`` and is seen
under a tilt ``alpha``; both measured diameters carry independent
multiplicative noise ``exp(N(0, noise^2))``.
"""

import numpy as np
import pandas as pd

from ..library.tribology import CriterionParameters, Materials, ModifiedAndrade

#: Factors the synthetic data are generated with.
TRUE_PARAMS = CriterionParameters(log10_k_So=8.0, k_A=0.35, k_S=4.0)
#: Mean criterion the synthetic data are generated with.
TRUE_MEAN_CRITERION = 3.0e-14
#: Bearing-steel ball and plane: density kg/m^3, hardness Pa (about 62 HRC), dry friction.
STEEL = Materials(density=7800.0, hardness=7.5e9, f_dry=0.6)
#: Diesel-like fuel: 4.0, 2.6 and 1.0 mPa.s at 20, 40 and 100 C.
DIESEL = ModifiedAndrade.from_points([293.15, 313.15, 373.15], [4.0e-3, 2.6e-3, 1.0e-3])


def true_ball_depth(R, *, load, speed, duration, viscosity, acidity, sulfur,
                    params=TRUE_PARAMS, mean_criterion=TRUE_MEAN_CRITERION, materials=STEEL):
    """Wear depth of a ball (m) from the cubic of the module docstring, element by element."""
    args = np.broadcast_arrays(*(np.asarray(a, float) for a in
                                 (R, load, speed, duration, viscosity, acidity, sulfur)))
    out = np.empty(args[0].shape)
    for idx in np.ndindex(out.shape):
        r, N, v, t, mu, A, S = (a[idx] for a in args)
        K = params.k_So * mu * v * np.exp(params.k_A * A + params.k_S * S) / materials.hardness
        Q = 3 * materials.f_dry * N * t * mean_criterion / (np.pi * materials.density * v)
        # -h^3 + (3R - K) h^2 + 3 R K h - Q = 0
        roots = np.roots([-1.0, 3 * r - K, 3 * r * K, -Q])
        real = roots[np.abs(roots.imag) < 1e-9 * r].real
        out[idx] = real[(real > 0) & (real < r)][0]
    return out


def lab_table(n=60, *, seed=0, noise=0.02, ball_diameter=6e-3, params=TRUE_PARAMS,
              mean_criterion=TRUE_MEAN_CRITERION, materials=STEEL, viscosity=DIESEL):
    """A table of ``n`` HFRR-like tests over a spread of loads, speeds, temperatures and fuels.

    Parameters
    ----------
    n : int
        Number of tests.
    seed : int
        Seed of conditions and noise.
    noise : float
        Relative standard deviation of each measured scar diameter.

    Returns
    -------
    pandas.DataFrame
        Columns of :mod:`.labdata`, plus ``depth_true_m`` (not read by the fit).
    """
    rng = np.random.default_rng(seed)
    load = rng.uniform(1.0, 10.0, n)                   # N
    speed = rng.uniform(0.05, 0.4, n)                  # m/s
    duration = rng.uniform(1800.0, 4 * 3600.0, n)      # s
    T = rng.uniform(298.0, 373.0, n)                   # K
    A = rng.uniform(0.0, 4.0, n)                       # mg KOH / 100 cm^3
    S = rng.uniform(0.001, 0.35, n)                    # mass %
    R = ball_diameter / 2
    h = true_ball_depth(R, load=load, speed=speed, duration=duration, viscosity=viscosity(T),
                        acidity=A, sulfur=S, params=params, mean_criterion=mean_criterion,
                        materials=materials)
    d = 2 * np.sqrt(h * (2 * R - h))
    delta = rng.uniform(0.03, 0.12, n)                 # scar elongation
    tilt = rng.uniform(55.0, 90.0, n)                  # deg
    d1 = d * np.exp(delta) * np.exp(noise * rng.standard_normal(n))
    d2 = d * np.exp(-delta) * np.exp(noise * rng.standard_normal(n)) * np.sin(np.radians(tilt))
    return pd.DataFrame({
        "load_N": load, "speed_m_s": speed, "duration_s": duration, "temperature_K": T,
        "acidity_mgKOH_100ml": A, "sulfur_pct": S, "ball_diameter_m": ball_diameter,
        "d_max_m": np.maximum(d1, d2), "d_min_m": np.minimum(d1, d2), "tilt_deg": tilt,
        "depth_true_m": h})
