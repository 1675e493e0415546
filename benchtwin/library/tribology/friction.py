"""Boundary friction of a fuel-lubricated contact: dry friction and a Sommerfeld number.

The method paper says the boundary-friction coefficient follows from the dry
coefficient and the Sommerfeld number, and that this number depends on the
viscosity, the sliding speed, the hardness and, besides, on the fuel's acidity
``A`` and sulfur content ``S``, with fitted factors on the Sommerfeld term, on
``A`` and on ``S``.  It gives no formulas; the ones adopted here are

    So   = mu v / (H h) * exp(k_A A + k_S S)                      (1)
    f_b  = f_dry / (1 + k_So So)                                   (2)

(1) is the Hersey-Sommerfeld group ``mu v / (p h)`` (viscous shear stress
over the normal stress, with the gap ``h`` as film length scale) with the
hardness ``H`` of the worn surface in place of the pressure, as the paper
names it.  Acids and sulfur compounds build boundary films and act like extra
film thickness, so they scale ``So`` by a positive factor; the exponential
keeps that factor positive whatever the sign of the fitted ``k_A``, ``k_S``.
(2) falls from ``f_dry`` (no film, ``So -> 0``) towards zero as the film takes
the load, the boundary branch of the Hersey-Stribeck curve.

Units: ``mu`` Pa.s, ``v`` m/s, ``H`` Pa, ``h`` m, ``A`` mg KOH / 100 cm^3 (the
fuel-acidity unit of GOST 5985), ``S`` mass %, ``k_A`` per (mg KOH / 100 cm^3),
``k_S`` per mass %, ``k_So`` dimensionless.

References
----------
M. D. Hersey, "The laws of lubrication of horizontal journal bearings",
J. Washington Acad. Sci. 4 (1914) 542-552.
B. J. Hamrock, S. R. Schmid, B. O. Jacobson, Fundamentals of Machine Elements,
ch. 8 (Sommerfeld number, Stribeck curve).
"""

import numpy as np

from ._checks import check


def sommerfeld_number(viscosity, speed, hardness, gap, acidity=0.0, sulfur=0.0, *,
                      k_A=0.0, k_S=0.0, where=None):
    """Sommerfeld number of the lubricated contact, eq. (1) of the module, dimensionless.

    Parameters
    ----------
    viscosity : float or array, Pa.s (> 0)
    speed : float or array, sliding speed, m/s (> 0)
    hardness : float, hardness of the worn surface, Pa (> 0)
    gap : float or array, gap in the contact (the wear depth for a ball), m (> 0)
    acidity : float or array, mg KOH / 100 cm^3 (>= 0)
    sulfur : float or array, mass % (0..100)
    k_A, k_S : float
        Fitted factors on acidity (per mg KOH / 100 cm^3) and sulfur (per %).

    Examples
    --------
    >>> float(sommerfeld_number(2e-3, 0.1, 6.5e9, 5e-6))  # doctest: +ELLIPSIS
    6.15...e-09
    """
    mu = check("viscosity", viscosity, unit="Pa.s", lo=0.0, lo_open=True, where=where)
    v = check("sliding speed", speed, unit="m/s", lo=0.0, lo_open=True, where=where)
    H = check("hardness", hardness, unit="Pa", lo=0.0, lo_open=True)
    h = check("gap", gap, unit="m", lo=0.0, lo_open=True, where=where)
    A = check("acidity", acidity, unit="mg KOH/100 cm^3", lo=0.0, where=where)
    S = check("sulfur content", sulfur, unit="mass %", lo=0.0, hi=100.0, where=where)
    return mu * v / (H * h) * np.exp(k_A * A + k_S * S)


def boundary_friction(f_dry, sommerfeld, k_So):
    """Boundary-friction coefficient ``f_dry / (1 + k_So So)``, eq. (2) of the module.

    Parameters
    ----------
    f_dry : float, dry-friction coefficient (> 0)
    sommerfeld : float or array, Sommerfeld number (>= 0)
    k_So : float, fitted factor on the Sommerfeld number (>= 0)

    Examples
    --------
    >>> float(boundary_friction(0.6, 1e-8, 1e8))
    0.3
    """
    f_dry = check("dry-friction coefficient", f_dry, unit="", lo=0.0, lo_open=True)
    So = check("Sommerfeld number", sommerfeld, unit="", lo=0.0)
    k = check("Sommerfeld factor k_So", k_So, unit="", lo=0.0)
    return f_dry / (1.0 + k * So)
