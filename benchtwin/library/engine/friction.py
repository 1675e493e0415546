"""Engine friction: viscous, Coulomb, Hersey-Stribeck and Chen-Flynn laws.

Every friction element has one flange and a torque ``tau`` that resists
rotation (``tau > 0`` while ``w > 0``; ``flange.tau = tau`` by the sign rule).

Laws with a finite torque at zero speed (Coulomb, Stribeck, Chen-Flynn)
need the crankshaft to come to rest properly: they carry a discrete
``locked`` flag. While sliding, ``tau`` follows the law with ``sign(w)``;
when ``|w|`` falls below ``W_STOP`` an event locks the flange and sets
its speed to exactly zero, and the friction
equation becomes ``der(w) = 0``, so the torque is then whatever holds the
shaft (static friction). When the holding torque exceeds the breakaway
torque (the law at ``w -> 0``) a second event unlocks it. While sliding,
``sign(w)`` is smoothed over ``W_EPS`` rad/s only so that the integrator can
step past the stop before the event loop has located it.

Limitation: the breakaway event fires on a rising crossing only, so a shaft
that locks while the holding torque already exceeds the breakaway torque
(a drive reversing through zero speed) stays locked; model that case with a
smooth law instead. The locked
equation differentiates the flange speed, so connect these elements to a
flange whose speed is a state (a crankshaft or inertia), not behind a gear.

The Hersey-Stribeck law follows the method (the coefficient of mixed
friction of the piston-cylinder pair as a function of a Sommerfeld-type
number, with wear and contamination entering that number); the oil
viscosity follows Andrade's law.
"""

import math

import casadi as ca
import numpy as np

from ...components import ROTATIONAL, Component, der
from ...errors import ModelDefinitionError

# Illustrative mineral engine oil (not a measured grade): 0.09 Pa s at 40 degC and
# 0.0135 Pa s at 100 degC, put through andrade_fit().
OIL_A = 6.77e-7     # Pa s
OIL_B = 3695.0      # K

#: speed (rad/s) over which sign(w) is smoothed in sliding laws (see PartialStickSlip)
W_EPS = 1e-6
#: speed (rad/s) below which a sliding flange locks (and is set to exactly zero)
W_STOP = 1e-4


def _exp(x):
    return ca.exp(x) if isinstance(x, (ca.SX, ca.MX)) else np.exp(x)


def andrade_viscosity(T, A=OIL_A, B=OIL_B, C=0.0):
    """Dynamic viscosity by Andrade's law, ``mu = A exp(B / (T - C))``.

    Parameters
    ----------
    T : float, array or SX, K
    A : Pa s
    B : K
    C : K
        Offset of the modified (Vogel) form; 0 gives Andrade's original law.

    Returns
    -------
    mu : Pa s

    Examples
    --------
    >>> round(float(andrade_viscosity(373.15)), 4)
    0.0135

    References
    ----------
    E. N. da C. Andrade, "The viscosity of liquids", Nature 125 (1930) 309,
    doi:10.1038/125309b0.
    """
    return A * _exp(B / (T - C))


def andrade_fit(T1, mu1, T2, mu2):
    """Andrade constants ``(A, B)`` through two measured points (K, Pa s)."""
    if T1 == T2:
        raise ModelDefinitionError("andrade_fit needs two different temperatures",
                                   hint="give viscosities at, e.g., 313.15 K and 373.15 K")
    B = math.log(mu1 / mu2) / (1.0 / T1 - 1.0 / T2)
    A = mu1 * math.exp(-B / T1)
    return A, B


def hersey_number(mu, U, p_contact, h0, wear=0.0, contamination=0.0, k_c=1.0):
    """Sommerfeld-type (Hersey) number of the piston-cylinder pair.

    ``H = mu U / (p_contact (h0 + wear)) / (1 + k_c contamination)``: the
    ratio of the viscous shear stress in the gap, ``mu U / h``, to the contact
    pressure. Wear widens the gap (the method takes the clearance equal to
    the wear depth) and contamination degrades the film; both lower ``H``
    and push the pair towards mixed and boundary friction.

    Parameters
    ----------
    mu : Pa s
    U : m/s, sliding speed (>= 0)
    p_contact : Pa
    h0 : m, clearance of the new pair
    wear : m, wear depth
    contamination : 1, contamination level
    k_c : 1, weight of contamination
    """
    return mu * U / (p_contact * (h0 + wear)) / (1.0 + k_c * contamination)


def stribeck_coefficient(H, f_b=0.12, H_t=1e-3, n=1.0, k_h=1.0):
    """Friction coefficient along the Hersey-Stribeck curve.

    ``f = f_b exp(-(H / H_t)^n) + k_h H``: boundary friction ``f_b`` as
    ``H -> 0``, mixed friction around ``H_t``, hydrodynamic friction
    ``k_h H`` at large ``H`` (``k_h = 1`` is Couette shear of a plane gap,
    Petroff's law: the friction stress is ``mu U / h``).

    Examples
    --------
    >>> float(stribeck_coefficient(0.0))
    0.12
    """
    return f_b * _exp(-(H / H_t) ** n) + k_h * H


def chen_flynn_fmep(p_max, U, A, B, C, D):
    """Friction mean effective pressure (Pa), Chen & Flynn (SAE 650733, 1965).

    ``fmep = A + B p_max + C U + D U^2`` with peak cylinder pressure ``p_max``
    (Pa) and mean piston speed ``U`` (m/s); A in Pa, B in 1, C in Pa s/m,
    D in Pa s2/m2.
    """
    return A + B * p_max + C * U + D * U * U


def mep_to_torque(p, V_d, strokes=4):
    """Mean torque (N.m) of a mean effective pressure ``p`` (Pa) over displacement V_d (m3).

    One cycle does work ``p V_d`` over ``strokes / 2`` revolutions, so
    ``tau = p V_d / (pi strokes)`` (``p V_d / (4 pi)`` for a four-stroke).
    """
    return p * V_d / (math.pi * strokes)


class ViscousFriction(Component):
    """Hydrodynamic (viscous) friction ``tau = b w``; b in N.m.s/rad (>= 0)."""

    def __init__(self, name, *, b):
        super().__init__(name)
        self.flange = self.port("flange", ROTATIONAL, description="crankshaft side")
        self.b = self.parameter("b", b, unit="N.m.s/rad", min=0.0,
                                description="viscous friction coefficient")
        self.tau = self.variable("tau", unit="N.m", nominal=10.0, description="friction torque")

    def equations(self):
        return [self.tau == self.b * self.flange.w, self.flange.tau == self.tau]


class PartialStickSlip(Component):
    """Friction with a sliding law and static friction at rest (see module notes).

    A leaf declares its parameters, defines ``sliding(w_abs)`` (the torque at
    speed ``w_abs >= 0``; made odd in ``w`` here) and calls
    :meth:`declare_stick_events` at the end of its ``__init__``. The
    breakaway torque is the sliding law at zero speed.
    """

    partial = True

    def __init__(self, name, locked_start=False):
        super().__init__(name)
        self.flange = self.port("flange", ROTATIONAL, description="crankshaft side")
        self.tau = self.variable("tau", unit="N.m", nominal=10.0, description="friction torque")
        self.locked = self.discrete("locked", 1.0 if locked_start else 0.0,
                                    description="1 while the flange sticks")

    def sliding(self, w_abs):
        """Sliding torque (N.m) at speed ``w_abs`` >= 0."""
        raise NotImplementedError

    def declare_stick_events(self):
        """Lock when the speed crosses zero; unlock when holding needs more than breakaway."""
        w = self.flange.w
        # the smoothed sign makes w decay to zero rather than cross it: lock below W_STOP
        self.event((1 - self.locked) * (ca.fabs(w) - W_STOP), direction=-1,
                   update={self.locked: 1.0}, reinit={w: 0.0}, label="stop: stick")
        breakaway = self.sliding(ca.SX(0.0))
        self.event(self.locked * (ca.fabs(self.tau) - breakaway), direction=+1,
                   update={self.locked: 0.0}, label="breakaway: slip")

    def equations(self):
        w = self.flange.w
        # sign(w) smoothed over W_EPS: the integrator may run past the stop before the
        # event loop locates it, and must not chatter there
        slide = w / ca.sqrt(w * w + W_EPS ** 2) * self.sliding(ca.fabs(w))
        return [
            # sliding: the law; stuck: the shaft does not accelerate
            (1 - self.locked) * (self.tau - slide) + self.locked * der(w) == 0,
            self.flange.tau == self.tau,
        ]


class CoulombFriction(PartialStickSlip):
    """Coulomb plus viscous friction ``tau = tau_c sign(w) + b w``, sticking at rest.

    Parameters
    ----------
    tau_c : N.m (>= 0), dry friction torque (also the breakaway torque)
    b : N.m.s/rad (>= 0), viscous part
    locked_start : bool, start stuck (for a run-up from rest)
    """

    def __init__(self, name, *, tau_c, b=0.0, locked_start=False):
        super().__init__(name, locked_start)
        self.tau_c = self.parameter("tau_c", tau_c, unit="N.m", min=0.0,
                                    description="Coulomb friction torque")
        self.b = self.parameter("b", b, unit="N.m.s/rad", min=0.0,
                                description="viscous friction coefficient")
        self.declare_stick_events()

    def sliding(self, w_abs):
        return self.tau_c + self.b * w_abs


class StribeckFriction(PartialStickSlip):
    """Piston-cylinder friction along the Hersey-Stribeck curve, summed over cylinders.

    Per cylinder the normal force is ``F_n = p_contact area``, the sliding
    speed the mean piston speed ``U = stroke |w| / pi``, the coefficient
    :func:`stribeck_coefficient` of :func:`hersey_number` (viscosity by
    :func:`andrade_viscosity` at ``T_oil``). The friction power
    ``f F_n U`` gives the mean torque ``tau = n_cylinders f F_n stroke / pi``.
    At large ``H`` this tends to viscous friction with
    ``b = n_cylinders k_h mu area stroke^2 / (pi^2 (h0 + wear) (1 + k_c c))``
    (see :meth:`viscous_limit`).

    Parameters
    ----------
    n_cylinders : int
    stroke : m
    area : m2, sliding contact area per cylinder (rings and skirt)
    p_contact : Pa, mean contact pressure
    h0 : m, clearance of the new pair
    wear : m, wear depth (widens the gap)
    contamination : 1, contamination level of the oil
    k_c : 1, weight of contamination in the Hersey number
    f_b, H_t, n, k_h : curve shape (boundary coefficient, transition number,
        exponent, hydrodynamic slope)
    T_oil : K; A_oil (Pa s), B_oil (K), C_oil (K): Andrade constants
    """

    def __init__(self, name, *, n_cylinders, stroke, area, p_contact, h0, wear=0.0,
                 contamination=0.0, k_c=1.0, f_b=0.12, H_t=1e-3, n=1.0, k_h=1.0,
                 T_oil=363.15, A_oil=OIL_A, B_oil=OIL_B, C_oil=0.0, locked_start=False):
        super().__init__(name, locked_start)
        P = self.parameter
        self.n_cylinders = P("n_cylinders", n_cylinders, min=1, description="cylinders")
        self.stroke = P("stroke", stroke, unit="m", min=1e-6, description="piston stroke")
        self.area = P("area", area, unit="m2", min=0.0, description="contact area per cylinder")
        self.p_contact = P("p_contact", p_contact, unit="Pa", min=1e-9,
                           description="mean contact pressure")
        self.h0 = P("h0", h0, unit="m", min=1e-12, description="clearance of the new pair")
        self.wear = P("wear", wear, unit="m", min=0.0, description="wear depth")
        self.contamination = P("contamination", contamination, min=0.0,
                               description="oil contamination level")
        self.k_c = P("k_c", k_c, min=0.0, description="weight of contamination")
        self.f_b = P("f_b", f_b, min=0.0, description="boundary friction coefficient")
        self.H_t = P("H_t", H_t, min=1e-15, description="Hersey number of the transition")
        self.n = P("n", n, min=1e-3, description="exponent of the transition")
        self.k_h = P("k_h", k_h, min=0.0, description="hydrodynamic slope")
        self.T_oil = P("T_oil", T_oil, unit="K", min=1.0, description="oil temperature")
        self.A_oil = P("A_oil", A_oil, unit="Pa.s", min=0.0, description="Andrade factor")
        self.B_oil = P("B_oil", B_oil, unit="K", description="Andrade temperature")
        self.C_oil = P("C_oil", C_oil, unit="K", description="Vogel offset")
        self.declare_stick_events()

    def viscosity(self):
        return andrade_viscosity(self.T_oil, self.A_oil, self.B_oil, self.C_oil)

    def hersey(self, w_abs):
        U = self.stroke * w_abs / math.pi  # mean piston speed
        return hersey_number(self.viscosity(), U, self.p_contact, self.h0, self.wear,
                             self.contamination, self.k_c)

    def sliding(self, w_abs):
        f = stribeck_coefficient(self.hersey(w_abs), self.f_b, self.H_t, self.n, self.k_h)
        return self.n_cylinders * f * self.p_contact * self.area * self.stroke / math.pi

    def viscous_limit(self):
        """Equivalent viscous coefficient b (N.m.s/rad, an expression) at large H."""
        return (self.n_cylinders * self.k_h * self.viscosity() * self.area * self.stroke ** 2
                / (math.pi ** 2 * (self.h0 + self.wear) * (1 + self.k_c * self.contamination)))


class ChenFlynnFriction(PartialStickSlip):
    """Friction from the Chen-Flynn friction mean effective pressure.

    ``tau = fmep V_d / (pi strokes)`` with ``fmep = A + B p_max + C U + D U^2``
    (:func:`chen_flynn_fmep`), ``U = stroke |w| / pi``.

    Parameters
    ----------
    V_d : m3, total displacement
    stroke : m
    A : Pa; B : 1; C : Pa s/m; D : Pa s2/m2
    p_max : Pa, peak cylinder pressure
    strokes : 2 or 4
    """

    def __init__(self, name, *, V_d, stroke, A, B=0.0, C=0.0, D=0.0, p_max=0.0, strokes=4,
                 locked_start=False):
        super().__init__(name, locked_start)
        P = self.parameter
        self.V_d = P("V_d", V_d, unit="m3", min=1e-9, description="displacement")
        self.stroke = P("stroke", stroke, unit="m", min=1e-6, description="piston stroke")
        self.A = P("A", A, unit="Pa", description="constant fmep")
        self.B = P("B", B, description="fmep per peak pressure")
        self.C = P("C", C, unit="Pa.s/m", description="fmep per piston speed")
        self.D = P("D", D, unit="Pa.s2/m2", description="fmep per piston speed squared")
        self.p_max = P("p_max", p_max, unit="Pa", min=0.0, description="peak cylinder pressure")
        if strokes not in (2, 4):
            raise ModelDefinitionError(f"{name}: strokes must be 2 or 4, got {strokes}")
        self.strokes = strokes
        self.declare_stick_events()

    def sliding(self, w_abs):
        U = self.stroke * w_abs / math.pi
        fmep = chen_flynn_fmep(self.p_max, U, self.A, self.B, self.C, self.D)
        return mep_to_torque(fmep, self.V_d, self.strokes)
