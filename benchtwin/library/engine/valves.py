"""Valve lift profiles and compressible orifice flow (laws as functions).

Orifice flow is the isentropic nozzle law of a restriction of effective area
``CdA`` (Heywood 1988, appendix C)::

    m = CdA p0 / sqrt(R T0) psi(pr),   pr = p / p0 (downstream over upstream)
    psi = sqrt(2 gamma / (gamma - 1) (pr^(2/gamma) - pr^((gamma+1)/gamma)))   unchoked
    psi = sqrt(gamma) (2 / (gamma + 1))^((gamma+1) / (2 (gamma-1)))            choked,

choked below the critical ratio ``(2 / (gamma + 1))^(gamma / (gamma - 1))``.
Near ``pr = 1`` psi behaves like ``sqrt(2 (1 - pr))``, whose slope is
infinite: the integrator would stall and a closed valve (``CdA = 0``) would
give ``0 * inf``. So ``psi^2 = F`` is regularized as ``F / (F^2 + delta^2)^(1/4)``:
linear in the pressure difference for ``F << delta`` and equal to ``sqrt(F)``
to a relative ``delta^2 / (4 F^2)`` elsewhere (below 1e-6 once ``1 - pr > 0.01``).
"""

import math

import casadi as ca

#: regularization of psi^2 near equal pressures (about 1 - pr = 1e-4)
PSI_DELTA = 2.0e-4


def critical_pressure_ratio(gamma):
    """Downstream/upstream pressure ratio below which the flow chokes."""
    return (2.0 / (gamma + 1.0)) ** (gamma / (gamma - 1.0))


def flow_function(pr, gamma):
    """Regularized isentropic flow function psi(pr) (choked below the critical ratio).

    Parameters
    ----------
    pr : float or SX
        Downstream over upstream pressure, 0 < pr <= 1.
    gamma : float or SX
        Ratio of specific heats of the upstream gas.
    """
    pr = ca.fmax(pr, critical_pressure_ratio(gamma))
    F = 2.0 * gamma / (gamma - 1.0) * (pr ** (2.0 / gamma) - pr ** ((gamma + 1.0) / gamma))
    return F / (F * F + PSI_DELTA ** 2) ** 0.25


def orifice_mass_flow(CdA, side_a, side_b):
    """Mass flow from side a to side b (kg/s, negative when b feeds a).

    Parameters
    ----------
    CdA : float or SX, m2
        Effective flow area (discharge coefficient times geometric area), >= 0.
    side_a, side_b : tuple (p, T, R, gamma)
        Pressure (Pa), temperature (K), gas constant (J/(kg K)) and ratio of
        specific heats on each side; the upstream side feeds the nozzle law.
    """
    p_a, T_a, R_a, g_a = side_a
    p_b, T_b, R_b, g_b = side_b
    forward = p_a >= p_b
    p_up = ca.if_else(forward, p_a, p_b)
    p_dn = ca.if_else(forward, p_b, p_a)
    rho_term = ca.if_else(forward, R_a * T_a, R_b * T_b)
    g_up = ca.if_else(forward, g_a, g_b)
    # floors keep a trial step with non-physical states finite (no NaN into the integrator)
    p_up = ca.fmax(p_up, 1e-3)
    m = CdA * p_up / ca.sqrt(ca.fmax(rho_term, 1e-3)) * flow_function(ca.fmax(p_dn, 0.0) / p_up, g_up)
    return ca.if_else(forward, m, -m)


def choked_mass_flow(CdA, p0, T0, R, gamma):
    """Textbook choked mass flow ``CdA p0 sqrt(gamma/(R T0)) (2/(gamma+1))^((gamma+1)/(2(gamma-1)))``."""
    return CdA * p0 * math.sqrt(gamma / (R * T0)) * (2.0 / (gamma + 1.0)) ** (
        (gamma + 1.0) / (2.0 * (gamma - 1.0)))


def wrap_angle(angle, period=4.0 * math.pi):
    """``angle`` reduced to [0, period) (works for negative angles too)."""
    return ca.fmod(ca.fmod(angle, period) + period, period)


def valve_lift(phi, opening, duration, lift_max):
    """Lift of a valve open from crank angle ``opening`` for ``duration`` (rad).

    A ``sin^2`` bell: zero with zero slope at both ends, ``lift_max`` (m) at
    mid-opening. ``phi`` is the crank angle in the cycle; the window may wrap
    through 720 deg.

    Returns
    -------
    SX, m
    """
    s = wrap_angle(phi - opening) / duration
    return ca.if_else(s < 1.0, lift_max * ca.sin(math.pi * s) ** 2, 0.0)


def curtain_area(lift, diameter):
    """Valve flow area: curtain ``pi d L``, limited by the port area ``pi d^2 / 4``."""
    return ca.fmin(math.pi * diameter * lift, math.pi * diameter * diameter / 4.0)
