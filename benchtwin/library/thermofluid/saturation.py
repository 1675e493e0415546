"""Water's saturation line (IAPWS-IF97 region 4) and a coolant's boiling point by Raoult.

IAPWS-IF97's saturation-pressure equation and its backward form give water's boiling
temperature at a pressure, and its vapour pressure at a temperature, from the triple
point (273.16 K, 611.213 Pa) to the critical point (647.096 K, 22.064 MPa), each the
other's inverse to rounding. In a water-glycol mixture the glycol barely evaporates
(its normal boiling point is 470 K), so by Raoult's law the mixture's vapour pressure is
the water's times its mole fraction ``x_w``: it boils where ``p_w,sat(T) = p / x_w``.
For 50/50 by volume (``x_w`` = 0.756) that gives 381.2 K (108.0 degC) at 1 atm, within 1-2 K
of manufacturers' tables (106-107 degC); the glycol's small non-ideality is not modelled.

Reference
---------
IAPWS R7-97(2012), Revised Release on the IAPWS Industrial Formulation 1997 for the
Thermodynamic Properties of Water and Steam, equations 30 and 31; verification values in
its tables 35 and 36.
"""

import math

import casadi as ca

#: IAPWS-IF97 region 4 coefficients n1..n10
_N = (0.11670521452767e4, -0.72421316703206e6, -0.17073846940092e2, 0.12020824702470e5,
      -0.32325550322333e7, 0.14915108613530e2, -0.48232657361591e4, 0.40511340542057e6,
      -0.23855557567849, 0.65017534844798e3)
#: Pa, K: the line's ends (triple and critical point)
P_TRIPLE, T_TRIPLE = 611.213, 273.16
P_CRITICAL, T_CRITICAL = 22.064e6, 647.096


def _sqrt(v):
    return ca.sqrt(v) if isinstance(v, (ca.SX, ca.MX)) else math.sqrt(v)


def water_saturation_temperature(p):
    """Water's boiling temperature (K) at pressure ``p`` (Pa), IAPWS-IF97 eq. 31.

    ``p`` is clipped to the triple and critical pressures (below the triple point water
    boils at 273.16 K, beyond the critical point there is no boiling to speak of).
    Numbers or CasADi expressions.

    >>> round(water_saturation_temperature(0.1e6), 6)  # IAPWS-IF97 table 36
    372.755919
    """
    n1, n2, n3, n4, n5, n6, n7, n8, n9, n10 = _N
    if isinstance(p, (ca.SX, ca.MX)):
        p = ca.fmin(ca.fmax(p, P_TRIPLE), P_CRITICAL)
    else:
        p = min(max(float(p), P_TRIPLE), P_CRITICAL)
    beta = (p / 1e6) ** 0.25
    e = beta * beta + n3 * beta + n6
    f = n1 * beta * beta + n4 * beta + n7
    g = n2 * beta * beta + n5 * beta + n8
    d = 2.0 * g / (-f - _sqrt(f * f - 4.0 * e * g))
    return (n10 + d - _sqrt((n10 + d) ** 2 - 4.0 * (n9 + n10 * d))) / 2.0


def water_saturation_pressure(T):
    """Water's vapour pressure (Pa) at temperature ``T`` (K), IAPWS-IF97 eq. 30, for
    273.15 K <= T <= 647.096 K, ``T`` clipped to that range (numbers or CasADi
    expressions).

    >>> round(water_saturation_pressure(500.0) / 1e6, 8)  # IAPWS-IF97 table 35
    2.63889776
    """
    n1, n2, n3, n4, n5, n6, n7, n8, n9, n10 = _N
    # clipped to the line (a cold start below 0 degC reads the triple point's pressure)
    if isinstance(T, (ca.SX, ca.MX)):
        T = ca.fmin(ca.fmax(T, 273.15), T_CRITICAL)
    else:
        T = min(max(float(T), 273.15), T_CRITICAL)
    theta = T + n9 / (T - n10)
    a = theta * theta + n1 * theta + n2
    b = n3 * theta * theta + n4 * theta + n5
    c = n6 * theta * theta + n7 * theta + n8
    return (2.0 * c / (-b + _sqrt(b * b - 4.0 * a * c))) ** 4 * 1e6


#: water's mole fraction in 50/50 (by volume) ethylene glycol and water: 500 g of water
#: (27.75 mol) and 556.5 g of glycol (8.97 mol; 1.113 kg/L, 62.07 g/mol) per litre
WATER_MOLE_FRACTION_50_50 = 0.756
