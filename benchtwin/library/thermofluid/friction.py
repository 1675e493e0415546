"""Pipe friction: the Darcy friction factor over laminar, transition and turbulent flow.

One smooth formula covers every regime (Churchill 1977):

    f = 8 [ (8/Re)^12 + (A + B)^(-3/2) ]^(1/12)
    A = [ 2.457 ln( 1 / ((7/Re)^0.9 + 0.27 eps/D) ) ]^16,   B = (37530/Re)^16

Its laminar limit is exactly ``64/Re``; its turbulent limit is
``1.325 / ln(0.27 eps/D + (7/Re)^0.9)^2``, the Swamee-Jain explicit form of
the Colebrook equation (within about 1 % of Colebrook for
5e3 < Re < 1e8, 1e-6 < eps/D < 1e-2); the ``B`` term bridges the
transition smoothly. Pressure drops are written with ``f Re`` so they are
smooth and linear through zero flow:

    dp = f (L/D) rho v |v| / 2 = (f Re) (L/D) mu v / (2 D)

References
----------
S. W. Churchill, "Friction-factor equation spans all fluid-flow regimes",
Chemical Engineering 84(24), 91-92, 1977.
P. K. Swamee, A. K. Jain, "Explicit equations for pipe-flow problems",
J. Hydraulics Div. ASCE 102(5), 657-664, 1976.
"""

import math

import casadi as ca

#: Reynolds number below which the formula is evaluated at a floor (it is
#: laminar there to machine precision; the floor avoids 7/0)
RE_FLOOR = 1e-3


def _np(x):
    return isinstance(x, (ca.SX, ca.MX, ca.DM))


def friction_factor_times_re(Re, rel_roughness):
    """``f Re`` (dimensionless) at Reynolds number ``Re >= 0``; 64 in laminar flow.

    Parameters
    ----------
    Re : float or SX, Reynolds number ``|v| D / nu`` (>= 0)
    rel_roughness : float or SX, ``eps / D`` (>= 0)
    """
    sym = _np(Re) or _np(rel_roughness)
    log, sqrt = (ca.log, ca.sqrt) if sym else (math.log, math.sqrt)
    R = sqrt(Re * Re + RE_FLOOR * RE_FLOOR)
    A = (2.457 * log(1.0 / ((7.0 / R) ** 0.9 + 0.27 * rel_roughness))) ** 16
    B = (37530.0 / R) ** 16
    # f Re = 8 [(8/R)^12 + (A+B)^-1.5]^(1/12) R, with R taken inside the
    # bracket; at R = RE_FLOOR, B is about 1e121, far from overflow
    turb = (R ** 12) * (A + B) ** (-1.5)
    return 8.0 * (8.0 ** 12 + turb) ** (1.0 / 12.0)


def friction_factor(Re, rel_roughness):
    """Darcy friction factor ``f`` (dimensionless) at ``Re > 0`` (Churchill 1977).

    Examples
    --------
    >>> round(friction_factor(1000.0, 0.0) * 1000.0, 6)   # laminar: 64 / Re
    64.0
    >>> 0.017 < friction_factor(1e5, 1e-4) < 0.019        # Moody chart
    True
    """
    return friction_factor_times_re(Re, rel_roughness) / Re


def darcy_weisbach_dp(V_flow, D, L, roughness, rho, mu):
    """Friction pressure drop (Pa) of a round pipe carrying ``V_flow`` (m3/s).

    ``dp = (f Re)(Re) (L/D) mu v / (2 D)`` with ``v = V_flow / A``; odd in
    ``V_flow`` and smooth through zero (``32 mu L v / D^2`` when laminar).
    """
    sym = _np(V_flow)
    fabs = ca.fabs if sym else abs
    area = math.pi * D * D / 4.0
    v = V_flow / area
    Re = fabs(v) * D * rho / mu
    return friction_factor_times_re(Re, roughness / D) * (L / D) * mu * v / (2.0 * D)


def colebrook(Re, rel_roughness, tol=1e-14):
    """Darcy friction factor from the implicit Colebrook-White equation (turbulent only).

    ``1/sqrt(f) = -2 log10(eps/(3.7 D) + 2.51 / (Re sqrt(f)))``, solved by
    fixed-point iteration on ``x = 1/sqrt(f)``. For checking explicit forms.
    """
    x = 8.0
    for _ in range(200):
        x_new = -2.0 * math.log10(rel_roughness / 3.7 + 2.51 * x / Re)
        if abs(x_new - x) < tol:
            break
        x = x_new
    return 1.0 / (x_new * x_new)
