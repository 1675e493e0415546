"""Woschni's correlation for the gas-to-wall heat transfer in a cylinder.

``h = 3.26 B^-0.2 p^0.8 T^-0.55 w^0.8`` W/(m2 K), with bore ``B`` in m, ``p``
in kPa, ``T`` in K and the characteristic gas speed (m/s)
``w = C1 Sp + C2 Vd T_r / (p_r V_r) (p - p_mot)``; ``C1 = 6.18`` during gas
exchange and 2.28 otherwise, ``C2 = 3.24e-3`` m/(s K) during combustion and
expansion (Woschni 1967; Heywood 1988, sec. 12.4).

The reference state at inlet valve closure enters only as ``T_r / (p_r V_r)
= 1 / (m R)`` (ideal gas, trapped mass ``m``), so no state is remembered.
"""

import casadi as ca

#: Woschni's constants
C1_GAS_EXCHANGE = 6.18
C1_CLOSED = 2.28
C2_COMBUSTION = 3.24e-3  # m/(s K)


def woschni_speed(Sp, C1, Vd, m, R, p, p_motored):
    """Characteristic gas speed, m/s (combustion term only where ``p > p_motored``)."""
    return C1 * Sp + C2_COMBUSTION * Vd / (m * R) * ca.fmax(p - p_motored, 0.0)


def woschni_h(bore, p, T, w):
    """Heat transfer coefficient, W/(m2 K); ``p`` in Pa (converted to kPa here).

    The speed enters as ``(w^2 + 0.01)^0.4`` so a stopped engine (w = 0) has a
    finite derivative.
    """
    # the floors only keep an integrator's trial step (p or T below zero) finite
    p_kPa, T = ca.fmax(p, 1.0) / 1e3, ca.fmax(T, 1.0)
    return 3.26 * bore ** -0.2 * p_kPa ** 0.8 * T ** -0.55 * (w * w + 0.01) ** 0.4


def wall_area(bore, V):
    """Area of head, piston crown and exposed liner, m2: ``pi B^2 / 2 + 4 V / B``."""
    return 3.141592653589793 * bore * bore / 2.0 + 4.0 * V / bore
