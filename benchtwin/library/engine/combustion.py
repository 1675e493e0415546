"""Wiebe heat release, written as a burn rate of the fuel still unburned.

The Wiebe function gives the burned fraction against crank angle,
``x_b = 1 - exp(-a ((phi - phi_s) / dphi)^(m + 1))`` (Heywood 1988, sec. 9.2).
Its hazard rate ``x_b' / (1 - x_b) = a (m + 1) / dphi ((phi - phi_s) / dphi)^m``
does not depend on how much fuel there is, so the cylinder can burn
``dm_fuel/dphi = -hazard * m_fuel_unburned``: with the valves closed that
reproduces the Wiebe curve exactly, without remembering the fuel mass at
spark (no event, no discrete state), and a rich or diluted charge is handled
by burning ``min(fuel, air / AFR_st)`` instead.
"""

import casadi as ca

#: the burn window ends at this multiple of the burn duration: the Wiebe
#: curve with a = 6.9 is then complete to 1 - exp(-a 1.5^(m+1)) (1e-10 for m = 2)
WINDOW = 1.5


def wiebe_fraction(phi, phi_start, duration, a, m):
    """Burned mass fraction of the Wiebe function at crank angle ``phi`` (rad)."""
    s = ca.fmax(phi - phi_start, 0.0) / duration
    return 1.0 - ca.exp(-a * s ** (m + 1.0))


def wiebe_hazard(phi, phi_start, duration, a, m):
    """Burn rate per unburned fuel mass, 1/rad, inside the burn window, else 0.

    Parameters
    ----------
    phi : SX, rad
        Crank angle within the cycle (0..4 pi).
    phi_start : rad
        Start of combustion (spark).
    duration : rad, > 0
        Burn duration ``dphi`` of the Wiebe function.
    a, m : float
        Wiebe efficiency (6.908 for 99.9 % burned at ``dphi``) and form factors.
    """
    s = (phi - phi_start) / duration
    inside = (s > 0.0) * (s < WINDOW)
    return ca.if_else(inside, a * (m + 1.0) / duration * ca.fmax(s, 0.0) ** m, 0.0)
