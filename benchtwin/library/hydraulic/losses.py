"""Head-loss laws of water-distribution links, as functions of the flow.

Every law returns the head loss ``h`` (m of water) from ``port_a`` to
``port_b`` for a volumetric flow ``Q`` (m3/s, positive from a to b); each is
odd in ``Q``. They are the laws EPANET uses (Rossman et al. 2020, ch. 12),
written in SI with EPANET's own constants so that results agree with it:

* Hazen-Williams: ``h = 10.667 L C^-1.852 d^-4.871 Q^1.852`` (EPANET's
  ft-cfs coefficient 4.727 converted exactly gives 10.6668);
* Darcy-Weisbach: ``h = f L / (2 g d A^2) Q^2`` with Hagen-Poiseuille
  (``f = 64/Re``) below Re = 2000, Swamee-Jain above Re = 4000 and Dunlop's
  cubic interpolation between;
* Chezy-Manning: ``h = K n^2 d^-5.333 L Q^2`` with EPANET's US constant
  1.49 (``K = 10.2366`` in SI);
* minor loss: ``h = K_m v^2 / (2 g) = 8 K_m Q^2 / (g pi^2 d^4)``.

Near zero flow ``|Q|`` is replaced by ``sqrt(Q^2 + Q_small^2)``: the
gradient stays positive (Newton never meets a singular Jacobian on a loop
that carries no flow) and at ``|Q| = 100 Q_small`` the loss moves by less
than 1e-4 of itself. EPANET makes the same guard with a linear piece below
a gradient of 1e-7 ft/cfs.

References
----------
L. A. Rossman, H. Woo, M. Tryby, F. Shang, R. Janke, T. Haxton (2020).
EPANET 2.2 User Manual. EPA/600/R-20/133, ch. 12 "Analysis algorithms".
P. K. Swamee, A. K. Jain (1976). Explicit equations for pipe-flow problems.
J. Hydraul. Div. ASCE 102(5), 657-664.
"""

import math

import casadi as ca

#: m3/s, below it the power laws turn smoothly linear (far below real flows)
Q_SMALL = 1e-6

#: SI Hazen-Williams coefficient: EPANET's 4.727 (ft, cfs) converted exactly
HW_COEFFICIENT = 4.727 * 0.3048 ** 4.871 / (0.3048 ** 3) ** 1.852
HW_EXPONENT = 1.852

#: SI Chezy-Manning coefficient from EPANET's (4 n / (1.49 pi d^2))^2 (d/4)^-1.333 L (ft, cfs)
CM_COEFFICIENT = (0.3048 ** 5.333 / (0.3048 ** 3) ** 2) * (4.0 / (1.49 * math.pi)) ** 2 \
    * 4.0 ** 1.333
CM_EXPONENT = 5.333


def smooth_abs(Q, Q_small=Q_SMALL):
    """``|Q|`` rounded below ``Q_small``: ``sqrt(Q^2 + Q_small^2)``."""
    return ca.sqrt(Q * Q + Q_small * Q_small)


def hazen_williams(Q, L, d, C, Q_small=Q_SMALL):
    """Hazen-Williams friction loss (m) for flow ``Q`` (m3/s).

    Parameters
    ----------
    L : length (m); d : inner diameter (m); C : roughness coefficient (-)

    Examples
    --------
    1000 m of 300 mm pipe, C = 100, at 0.1 m3/s:

    >>> round(float(hazen_williams(0.1, 1000.0, 0.3, 100.0)), 2)
    10.45
    """
    r = HW_COEFFICIENT * L / (C ** HW_EXPONENT * d ** 4.871)
    return r * Q * smooth_abs(Q, Q_small) ** (HW_EXPONENT - 1.0)


def chezy_manning(Q, L, d, n, Q_small=Q_SMALL):
    """Chezy-Manning friction loss (m); ``n`` Manning roughness (s/m^(1/3))."""
    r = CM_COEFFICIENT * n * n * L / d ** CM_EXPONENT
    return r * Q * smooth_abs(Q, Q_small)


def minor_loss(Q, d, K, g, Q_small=Q_SMALL):
    """Minor loss ``K v^2 / (2 g)`` (m) of a fitting of diameter ``d`` (m)."""
    return 8.0 * K / (g * math.pi ** 2 * d ** 4) * Q * smooth_abs(Q, Q_small)


def darcy_friction_factor(Re, rel_roughness):
    """Darcy friction factor (-) as EPANET computes it, for ``Re >= 2000``.

    Swamee-Jain ``f = 0.25 / log10(e/3.7d + 5.74/Re^0.9)^2`` from Re = 4000;
    between 2000 and 4000 Dunlop's cubic in ``Re/2000``, which meets
    ``64/Re`` at 2000 and the value and slope of Swamee-Jain at 4000.
    """
    def swamee_jain(re):
        return 0.25 / ca.log10(rel_roughness / 3.7 + 5.74 / re ** 0.9) ** 2

    # Dunlop: f(R) = x1 + R (x2 + R (x3 + R x4)), R = Re / 2000
    y2 = rel_roughness / 3.7 + 5.74 / 4000.0 ** 0.9
    y3 = -2.0 / math.log(10.0) * ca.log(y2)
    fa = 1.0 / (y3 * y3)
    fb = (2.0 + (-2.0 * 0.9 * 2.0 / math.log(10.0)) * (5.74 / 4000.0 ** 0.9) / (y2 * y3)) * fa
    x1 = 7.0 * fa - fb
    x2 = 0.128 - 17.0 * fa + 2.5 * fb
    x3 = -0.128 + 13.0 * fa - 2.0 * fb
    x4 = 0.032 - 3.0 * fa + 0.5 * fb
    R = Re / 2000.0
    dunlop = x1 + R * (x2 + R * (x3 + R * x4))
    return ca.if_else(Re >= 4000.0, swamee_jain(ca.fmax(Re, 4000.0)), dunlop)


def darcy_weisbach(Q, L, d, roughness, nu, g, Q_small=Q_SMALL):
    """Darcy-Weisbach friction loss (m); ``roughness`` absolute (m), ``nu`` (m2/s)."""
    area = math.pi * d * d / 4.0
    aQ = smooth_abs(Q, Q_small)
    Re = aQ * d / (area * nu)
    r = L / (2.0 * g * d * area * area)
    laminar = 64.0 * nu * area / d * r * Q  # f = 64/Re written linear in Q
    f = darcy_friction_factor(ca.fmax(Re, 2000.0), roughness / d)
    return ca.if_else(Re <= 2000.0, laminar, f * r * Q * aQ)
