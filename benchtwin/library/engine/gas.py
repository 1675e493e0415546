"""Ideal-gas properties of engine working media.

Two layers:

* :class:`IdealGas` -- one working medium with ``cp(T) = a + b T`` (J/(kg K))
  and gas constant ``R``. Enthalpy is sensible enthalpy counted from 0 K,
  ``h = a T + b T^2 / 2``, so ``u = h - R T`` holds at every temperature and
  both invert in closed form (no Newton iteration inside the model: the
  cylinder stays an explicit ODE). Combustion heat enters the models as an
  explicit source (lower heating value), never through formation enthalpies.
* :class:`GasMixture` -- fresh charge and burned gas mixed by the burned mass
  fraction ``xb``; every property is mass-weighted, so ``u(T, xb)`` is still
  quadratic in ``T`` and inverts in closed form.

The default media :data:`AIR` and :data:`BURNED` are least-squares fits of
the NASA 7-coefficient polynomials of GRI-Mech 3.0 (:data:`NASA7`), each over
the temperatures it meets in an engine, for dry air and for the stoichiometric products of
iso-octane; ``tests/test_engine_gas.py`` checks the fit against the
polynomials. Every function takes floats or CasADi ``SX`` alike.

References
----------
G. P. Smith et al., GRI-Mech 3.0 thermodynamic data (NASA 7-coefficient form).
J. B. Heywood, Internal Combustion Engine Fundamentals, McGraw-Hill 1988, ch. 4.
"""

import math

import casadi as ca

from ...errors import ModelDefinitionError

#: universal gas constant, J/(mol K)
R_UNIVERSAL = 8.314462618
#: standard-state pressure of the NASA polynomials, Pa
P_STANDARD = 1.0e5

#: GRI-Mech 3.0 NASA-7 coefficients: molar mass kg/mol, switch temperature K,
#: low-range (a1..a7) and high-range (a1..a7); cp/R = a1 + a2 T + ... + a5 T^4.
NASA7 = {
    "N2": (28.0134e-3, 1000.0,
           (3.298677, 1.4082404e-3, -3.963222e-6, 5.641515e-9, -2.444854e-12, -1020.8999, 3.950372),
           (2.92664, 1.4879768e-3, -5.68476e-7, 1.0097038e-10, -6.753351e-15, -922.7977, 5.980528)),
    "O2": (31.9988e-3, 1000.0,
           (3.78245636, -2.99673416e-3, 9.84730201e-6, -9.68129509e-9, 3.24372837e-12, -1063.94356, 3.65767573),
           (3.28253784, 1.48308754e-3, -7.57966669e-7, 2.09470555e-10, -2.16717794e-14, -1088.45772, 5.45323129)),
    "CO2": (44.0095e-3, 1000.0,
            (2.35677352, 8.98459677e-3, -7.12356269e-6, 2.45919022e-9, -1.43699548e-13, -48371.9697, 9.90105222),
            (3.85746029, 4.41437026e-3, -2.21481404e-6, 5.23490188e-10, -4.72084164e-14, -48759.166, 2.27163806)),
    "H2O": (18.01528e-3, 1000.0,
            (4.19864056, -2.0364341e-3, 6.52040211e-6, -5.48797062e-9, 1.77197817e-12, -30293.7267, -0.849032208),
            (3.03399249, 2.17691804e-3, -1.64072518e-7, -9.7041987e-11, 1.68200992e-14, -30004.2971, 4.9667701)),
    "CO": (28.0101e-3, 1000.0,
           (3.57953347, -6.1035368e-4, 1.01681433e-6, 9.07005884e-10, -9.04424499e-13, -14344.086, 3.50840928),
           (2.71518561, 2.06252743e-3, -9.98825771e-7, 2.30053008e-10, -2.03647716e-14, -14151.8724, 7.81868772)),
    "H2": (2.01588e-3, 1000.0,
           (2.34433112, 7.98052075e-3, -1.9478151e-5, 2.01572094e-8, -7.37611761e-12, -917.935173, 0.683010238),
           (3.3372792, -4.94024731e-5, 4.99456778e-7, -1.79566394e-10, 2.00255376e-14, -950.158922, -3.20502331)),
    "O": (15.9994e-3, 1000.0,
          (3.1682671, -3.27931884e-3, 6.64306396e-6, -6.12806624e-9, 2.11265971e-12, 29122.2592, 2.05193346),
          (2.56942078, -8.59741137e-5, 4.19484589e-8, -1.00177799e-11, 1.22833691e-15, 29217.5791, 4.78433864)),
    "H": (1.00794e-3, 1000.0,
          (2.5, 0.0, 0.0, 0.0, 0.0, 25473.6599, -0.446682853),
          (2.50000001, -2.30842973e-11, 1.61561948e-14, -4.73515235e-18, 4.98197357e-22, 25473.6599, -0.446682914)),
    "OH": (17.00734e-3, 1000.0,
           (3.99201543, -2.40131752e-3, 4.61793841e-6, -3.88113333e-9, 1.3641147e-12, 3615.08056, -0.103925458),
           (3.09288767, 5.48429716e-4, 1.26505228e-7, -8.79461556e-11, 1.17412376e-14, 3858.657, 4.4766961)),
    "N": (14.0067e-3, 1000.0,
          (2.5, 0.0, 0.0, 0.0, 0.0, 56104.637, 4.1939087),
          (2.4159429, 1.7489065e-4, -1.1902369e-7, 3.0226245e-11, -2.0360982e-15, 56133.773, 4.6496096)),
    "NO": (30.0061e-3, 1000.0,
           (4.2184763, -4.638976e-3, 1.1041022e-5, -9.3361354e-9, 2.803577e-12, 9844.623, 2.2808464),
           (3.2606056, 1.1911043e-3, -4.2917048e-7, 6.9457669e-11, -4.0336099e-15, 9920.9746, 6.3693027)),
}


def _coeffs(species, T):
    """The NASA-7 coefficient set valid at ``T`` (a float): low or high range."""
    _, t_mid, low, high = NASA7[species]
    return low if T < t_mid else high


def species_cp(species, T):
    """Molar heat capacity ``cp`` of ``species`` at ``T`` (float, K), J/(mol K)."""
    a = _coeffs(species, T)
    return R_UNIVERSAL * (a[0] + a[1] * T + a[2] * T**2 + a[3] * T**3 + a[4] * T**4)


def species_h(species, T):
    """Molar enthalpy (formation included) at ``T`` (float, K), J/mol."""
    a = _coeffs(species, T)
    return R_UNIVERSAL * T * (a[0] + a[1] * T / 2 + a[2] * T**2 / 3 + a[3] * T**3 / 4
                              + a[4] * T**4 / 5 + a[5] / T)


def species_s(species, T):
    """Standard molar entropy at ``T`` (float, K) and 1 bar, J/(mol K)."""
    a = _coeffs(species, T)
    return R_UNIVERSAL * (a[0] * math.log(T) + a[1] * T + a[2] * T**2 / 2 + a[3] * T**3 / 3
                          + a[4] * T**4 / 4 + a[6])


def species_g_RT(species, T):
    """Dimensionless standard Gibbs energy ``g / (R T)`` at ``T`` (float, K).

    Accepts a CasADi ``SX`` temperature too, then using the high range
    (valid 1000-3500 K), which is where the exhaust kinetics live.
    """
    if isinstance(T, (int, float)):
        a = _coeffs(species, T)
        log_t = math.log(T)
    else:
        a = NASA7[species][3]
        log_t = ca.log(T)
    h_RT = a[0] + a[1] * T / 2 + a[2] * T**2 / 3 + a[3] * T**3 / 4 + a[4] * T**4 / 5 + a[5] / T
    s_R = a[0] * log_t + a[1] * T + a[2] * T**2 / 2 + a[3] * T**3 / 3 + a[4] * T**4 / 4 + a[6]
    return h_RT - s_R


class IdealGas:
    """A working medium with ``cp(T) = a + b T``.

    Parameters
    ----------
    name : str
    R : float, J/(kg K), > 0
        Specific gas constant.
    cp_a : float, J/(kg K)
        ``cp`` extrapolated to 0 K.
    cp_b : float, J/(kg K2), >= 0
        Slope of ``cp`` with temperature (0: constant properties).
    """

    def __init__(self, name, R, cp_a, cp_b=0.0):
        if not R > 0 or not cp_a > R or cp_b < 0:
            raise ModelDefinitionError(f"IdealGas {name}: need R > 0, cp_a > R and cp_b >= 0, "
                                       f"got R={R}, cp_a={cp_a}, cp_b={cp_b}",
                                       hint="give R and cp in J/(kg K), cp_b in J/(kg K2)")
        self.name, self.R, self.cp_a, self.cp_b = name, float(R), float(cp_a), float(cp_b)

    @classmethod
    def constant(cls, name, R, gamma):
        """Constant-property gas of given ``R`` (J/(kg K)) and ``gamma``."""
        return cls(name, R, gamma * R / (gamma - 1.0), 0.0)

    def cp(self, T):
        """Specific heat at constant pressure, J/(kg K)."""
        return self.cp_a + self.cp_b * T

    def cv(self, T):
        return self.cp(T) - self.R

    def gamma(self, T):
        return self.cp(T) / self.cv(T)

    def h(self, T):
        """Sensible specific enthalpy from 0 K, J/kg."""
        return self.cp_a * T + 0.5 * self.cp_b * T * T

    def u(self, T):
        """Specific internal energy ``h - R T``, J/kg."""
        return self.h(T) - self.R * T

    def T_from_h(self, h):
        return _invert_quadratic(self.cp_a, self.cp_b, h)

    def T_from_u(self, u):
        return _invert_quadratic(self.cp_a - self.R, self.cp_b, u)

    def __repr__(self):
        return f"<IdealGas {self.name} R={self.R:.2f} cp={self.cp_a:.1f}+{self.cp_b:.4f}T>"


def _invert_quadratic(A, B, y):
    """Positive root T of ``A T + B T^2 / 2 = y``, written so B = 0 is exact."""
    return 2.0 * y / (A + (A * A + 2.0 * B * y) ** 0.5)


class GasMixture:
    """Fresh charge and burned gas, mixed by burned mass fraction ``xb`` (0..1)."""

    def __init__(self, fresh, burned):
        self.fresh, self.burned = fresh, burned

    def R(self, xb):
        return self.fresh.R + xb * (self.burned.R - self.fresh.R)

    def _a(self, xb):
        return self.fresh.cp_a + xb * (self.burned.cp_a - self.fresh.cp_a)

    def _b(self, xb):
        return self.fresh.cp_b + xb * (self.burned.cp_b - self.fresh.cp_b)

    def cp(self, T, xb):
        return self._a(xb) + self._b(xb) * T

    def cv(self, T, xb):
        return self.cp(T, xb) - self.R(xb)

    def h(self, T, xb):
        return self._a(xb) * T + 0.5 * self._b(xb) * T * T

    def u(self, T, xb):
        return self.h(T, xb) - self.R(xb) * T

    def du_dxb(self, T):
        """Partial derivative of ``u`` with respect to ``xb`` at fixed ``T``."""
        return self.burned.u(T) - self.fresh.u(T)

    def T_from_u(self, u, xb):
        return _invert_quadratic(self._a(xb) - self.R(xb), self._b(xb), u)

    def T_from_h(self, h, xb):
        return _invert_quadratic(self._a(xb), self._b(xb), h)


def mixture_fit(moles, T_lo, T_hi, n=200):
    """Linear ``cp(T)`` fit of an ideal-gas mixture given as {species: moles}.

    Returns
    -------
    (R, cp_a, cp_b) in J/(kg K), J/(kg K), J/(kg K2)
    """
    import numpy as np
    n_tot = sum(moles.values())
    M = sum(k * NASA7[s][0] for s, k in moles.items()) / n_tot
    Ts = np.linspace(T_lo, T_hi, n)
    cp = np.array([sum(k * species_cp(s, T) for s, k in moles.items()) / n_tot / M for T in Ts])
    b, a = np.polyfit(Ts, cp, 1)
    return R_UNIVERSAL / M, float(a), float(b)


#: molar composition of dry air used by the fits
AIR_MOLES = {"N2": 0.79, "O2": 0.21}
#: stoichiometric products of iso-octane C8H18 + 12.5 (O2 + 3.76 N2)
BURNED_MOLES = {"CO2": 8.0, "H2O": 9.0, "N2": 47.0}

#: fit ranges, K: fresh charge lives below 1200 K, burned gas above 600 K
AIR_FIT_RANGE = (250.0, 1200.0)
BURNED_FIT_RANGE = (600.0, 3000.0)
#: fresh charge (dry air): ``mixture_fit(AIR_MOLES, *AIR_FIT_RANGE)``, within 1.3 %
AIR = IdealGas("air", 288.193, 940.399, 0.205811)
#: stoichiometric burned gas of iso-octane: ``mixture_fit(BURNED_MOLES, *BURNED_FIT_RANGE)``,
#: within 6.5 % at 600 K and 3.3 % over 1000-3000 K
BURNED = IdealGas("burned", 290.645, 1152.547, 0.132487)
#: the default cylinder medium
ENGINE_GAS = GasMixture(AIR, BURNED)
