"""Self-ignition of the end gas: Livengood-Wu integral, Douaud-Eyzat delay.

Livengood and Wu (1955): the unburned mixture self-ignites when
``I = integral dt / tau(p, T_u)`` from inlet valve closure reaches 1.
Douaud and Eyzat (1978) correlate the induction time of gasoline-air
mixtures with the octane number ``ON``::

    tau = 17.68 ms (ON / 100)^3.402 (p / 1 atm)^-1.7 exp(3800 K / T_u)

(SAE 780080; Heywood 1988, sec. 9.6.2).
"""

import casadi as ca


def douaud_eyzat_delay(p, T_u, octane):
    """Induction time, s, at pressure ``p`` (Pa) and end-gas temperature ``T_u`` (K)."""
    p, T_u = ca.fmax(p, 1.0), ca.fmax(T_u, 1.0)  # finite on an integrator's trial step
    return 17.68e-3 * (octane / 100.0) ** 3.402 * (p / 101325.0) ** -1.7 * ca.exp(3800.0 / T_u)


def livengood_wu_rate(p, T_u, octane):
    """Growth rate of the Livengood-Wu integral, 1/s."""
    return 1.0 / douaud_eyzat_delay(p, T_u, octane)


def knock_onset(phi, integral, level=1.0):
    """First crank angle at which ``integral`` reaches ``level`` (numpy arrays); None if never."""
    import numpy as np
    hit = np.nonzero(np.asarray(integral) >= level)[0]
    return float(np.asarray(phi)[hit[0]]) if len(hit) else None
