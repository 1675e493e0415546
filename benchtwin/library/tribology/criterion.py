"""Volumetric-wear similarity criterion.

The method paper defines the criterion as the ratio of the impulse of the worn
material to the impulse of the friction force, built from the density of the
worn material, the sliding speed, the normal pressure in the contact and the
duration of wear.  Adopted form: the worn mass ``rho V`` moving at the sliding
speed ``v`` against the friction force ``f_b p A_c = f_b N`` acting for the
duration ``t``,

    Vw = rho V v / (f_b p A_c t) = rho V v / (f_b N t),            (1)

dimensionless (kg m/s over N s), with ``p A_c = N`` the normal pressure times
the contact area, i.e. the normal load.  Lab test and plunger are similar when
their ``Vw`` are equal; the fitted model treats ``Vw`` as an invariant.

With the boundary friction of :mod:`.friction`, ``f_b = f_dry / (1 + k_So So)``
and ``So = mu v / (H g) exp(k_A A + k_S S)``, ``g`` the gap:

    ln Vw = ln(rho V v / (f_dry N t)) + ln(1 + u),
    u = k_So So = exp(ln k_So + ln(mu v / (H g)) + k_A A + k_S S),    (2)

so ``d ln Vw / d(ln k_So, k_A, k_S) = u / (1 + u) (1, A, S)``
(:func:`log_criterion_gradient`).
"""

from dataclasses import dataclass

import numpy as np

from ._checks import check
from .friction import boundary_friction, sommerfeld_number

LN10 = np.log(10.0)


@dataclass(frozen=True)
class Materials:
    """Materials of the rubbing pair.

    Parameters
    ----------
    density : float
        Density of the worn material, kg/m^3 (bearing steel 7800).
    hardness : float
        Hardness of the worn surface, Pa (62 HRC bearing steel about 7.5e9).
    f_dry : float
        Dry-friction coefficient of the pair (steel on steel 0.5-0.8).
    """

    density: float
    hardness: float
    f_dry: float

    def __post_init__(self):
        check("density", self.density, unit="kg/m^3", lo=0.0, lo_open=True)
        check("hardness", self.hardness, unit="Pa", lo=0.0, lo_open=True)
        check("dry-friction coefficient", self.f_dry, unit="", lo=0.0, lo_open=True, hi=2.0)


@dataclass(frozen=True)
class CriterionParameters:
    """The fitted factors: on the Sommerfeld number, on acidity and on sulfur.

    ``k_So`` is dimensionless (>= 0; it multiplies a Sommerfeld number of order
    1e-8 in boundary lubrication, so it is fitted as ``log10_k_So``), ``k_A``
    per mg KOH / 100 cm^3, ``k_S`` per mass %.
    """

    log10_k_So: float
    k_A: float
    k_S: float

    NAMES = ("log10_k_So", "k_A", "k_S")

    @property
    def k_So(self):
        return 10.0 ** self.log10_k_So

    @property
    def vector(self):
        return np.array([self.log10_k_So, self.k_A, self.k_S], dtype=float)

    @classmethod
    def from_vector(cls, x):
        x = np.asarray(x, dtype=float).ravel()
        return cls(float(x[0]), float(x[1]), float(x[2]))


def volumetric_wear_criterion(density, volume, speed, load, duration, friction):
    """Criterion ``rho V v / (f_b N t)``, eq. (1) of the module, dimensionless.

    Parameters
    ----------
    density : kg/m^3; volume : worn volume, m^3; speed : sliding speed, m/s;
    load : normal load ``N = p A_c``, N; duration : s; friction : f_b.

    Examples
    --------
    >>> volumetric_wear_criterion(7800.0, 1e-13, 0.1, 2.0, 3600.0, 0.3)  # doctest: +ELLIPSIS
    3.61...e-14
    """
    return density * volume * speed / (friction * load * duration)


def criterion_for_depth(geometry, depth, *, load, speed, duration, viscosity, acidity,
                        sulfur, materials, params, where=None):
    """Criterion of a contact worn to ``depth``, through eqs. (1)-(2).

    Parameters
    ----------
    geometry : BallOnPlane or CylinderOnPlane
        Gives the worn volume and the gap at ``depth``.
    depth : float or array, wear depth, m (> 0)
    load : N; speed : m/s; duration : s; viscosity : Pa.s;
    acidity : mg KOH / 100 cm^3; sulfur : mass %
    materials : Materials
    params : CriterionParameters

    Returns
    -------
    numpy.ndarray
        ``Vw`` for each element.
    """
    N = check("load", load, unit="N", lo=0.0, lo_open=True, where=where)
    t = check("duration", duration, unit="s", lo=0.0, lo_open=True, where=where)
    h = check("wear depth", depth, unit="m", lo=0.0, lo_open=True, where=where)
    So = sommerfeld_number(viscosity, speed, materials.hardness, geometry.gap(h), acidity,
                           sulfur, k_A=params.k_A, k_S=params.k_S, where=where)
    f_b = boundary_friction(materials.f_dry, So, params.k_So)
    return volumetric_wear_criterion(materials.density, geometry.volume(h), speed, N, t, f_b)


def log_criterion_gradient(sommerfeld, acidity, sulfur, k_So):
    """Gradient of ``ln Vw`` against ``(log10_k_So, k_A, k_S)``, one row per element.

    ``sommerfeld`` is the Sommerfeld number with the acidity and sulfur factor
    included; see eq. (2) of the module.
    """
    u = k_So * np.asarray(sommerfeld, dtype=float)
    w = u / (1.0 + u)
    return np.column_stack([LN10 * w, w * np.asarray(acidity, float),
                            w * np.asarray(sulfur, float)])
