"""Exhaust composition by quasi-stationary chain kinetics: thermal NO and CO.

Thermal NO, extended Zeldovich mechanism (Heywood 1988, sec. 11.2)::

    (1) O + N2  <=> NO + N     k1f = 7.6e13 exp(-38000/T)
    (2) N + O2  <=> NO + O     k2f = 6.4e9 T exp(-3150/T)
    (3) N + OH  <=> NO + H     k3f = 4.1e13                  (cm3/(mol s))

The N atom is in quasi-steady state (its net rate is zero at every
instant), which eliminates it::

    [N] = (k1f [O][N2] + [NO] (k2b [O] + k3b [H])) / (k1b [NO] + k2f [O2] + k3f [OH])
    d[NO]/dt = r1 + r2 + r3    (net rates of the three reactions)

so that ``d[NO]/dt = 2 k1f [O][N2]`` while no NO is present. Reverse rate
constants come from the equilibrium constants of the GRI-Mech 3.0 Gibbs
energies (:func:`.gas.species_g_RT`), ``kb = kf / Kc``: the kinetics then
relax exactly to the thermodynamic equilibrium ``[NO]e = sqrt(K [N2][O2])``.

CO oxidation, ``CO + OH <=> CO2 + H`` (k = 6.76e10 exp(T/1102)) and
``CO + O2 <=> CO2 + O`` (k = 2.5e12 exp(-24055/T)), linearized about
equilibrium (Heywood 1988, sec. 11.3)::

    d[CO]/dt = -(R1 + R2) ([CO] / [CO]e - 1),  R1 = k1 [CO]e [OH]e,  R2 = k2 [CO]e [O2]e.

Majors: complete combustion of a lean (``phi < 1``) C_nH_m mixture,
corrected for the O2 and N2 held in NO and CO; the radicals O, OH, H and
the equilibrium CO are in partial equilibrium with the majors. That closure is for lean and near-stoichiometric mixtures (it
needs free O2); ``tests/test_engine_gas.py`` checks it against a full Gibbs
equilibrium.
"""

import casadi as ca

from ...components import Component, der
from .gas import P_STANDARD, R_UNIVERSAL, species_g_RT

CM3 = 1e-6  # m3 per cm3


def reaction_K(T, reactants, products):
    """Equilibrium constant in partial pressures (bar-based), ``exp(-dG / RT)``.

    ``reactants`` and ``products`` map species to stoichiometric coefficients.
    """
    dg = sum(n * species_g_RT(s, T) for s, n in products.items()) \
        - sum(n * species_g_RT(s, T) for s, n in reactants.items())
    return ca.exp(-dg)


def lean_majors(phi, n_C, n_H):
    """Mole fractions of CO2, H2O, O2, N2 after complete combustion of C_nH_m in air."""
    a = (n_C + n_H / 4.0) / phi  # mol O2 supplied per mol fuel
    n = {"CO2": n_C, "H2O": n_H / 2.0, "O2": a - (n_C + n_H / 4.0), "N2": 3.76 * a}
    total = n_H / 4.0 + 4.76 * a
    return {k: v / total for k, v in n.items()}


def equilibrium_fractions(T, p, phi, n_C=8.0, n_H=18.0, x_NO=None, iterations=8):
    """Majors plus radicals, NO and CO in partial equilibrium with them (mole fractions).

    The majors are those of complete combustion, corrected for the O2 and N2
    that NO takes and the O2 that CO2 dissociation gives back
    (``O2 = O2_0 - NO/2 + CO/2``, ``N2 = N2_0 - NO/2``, ``CO2 = CO2_0 - CO``);
    that coupling is resolved by a few fixed-point passes (each shrinks the
    error by about ``NO / (4 O2)``).

    Parameters
    ----------
    T : K; p : Pa; phi : equivalence ratio (< 1); n_C, n_H : fuel C_nH_m.
    x_NO : float or SX, optional
        The NO actually present (kinetics); default: its equilibrium value.

    Returns
    -------
    dict species -> mole fraction (floats or SX, as the arguments); 'NO' is
    the equilibrium NO for the majors.
    """
    x0 = lean_majors(phi, n_C, n_H)
    P = p / P_STANDARD
    K_NO = reaction_K(T, {"N2": 0.5, "O2": 0.5}, {"NO": 1})
    K_CO = reaction_K(T, {"CO2": 1}, {"CO": 1, "O2": 0.5}) * P ** -0.5
    no, co = (0.0 if x_NO is None else x_NO), 0.0
    x = dict(x0)
    for _ in range(iterations):
        x["O2"] = x0["O2"] - no / 2.0 + co / 2.0
        x["N2"] = x0["N2"] - no / 2.0
        x["CO2"] = x0["CO2"] - co
        no_eq = K_NO * ca.sqrt(x["N2"] * x["O2"])
        co = K_CO * x["CO2"] / ca.sqrt(x["O2"])
        no = no_eq if x_NO is None else x_NO
    x["NO"], x["CO"] = no_eq, co
    x["O"] = reaction_K(T, {"O2": 0.5}, {"O": 1}) * ca.sqrt(x["O2"]) * P ** -0.5
    x["OH"] = reaction_K(T, {"H2O": 0.5, "O2": 0.25}, {"OH": 1}) * x["H2O"] ** 0.5 \
        * x["O2"] ** 0.25 * P ** -0.25
    x["H"] = reaction_K(T, {"H2O": 0.5}, {"H": 1, "O2": 0.25}) * x["H2O"] ** 0.5 \
        / x["O2"] ** 0.25 * P ** -0.75
    return x


def zeldovich_constants(T):
    """Forward and (equilibrium-consistent) reverse rate constants, m3/(mol s)."""
    k1f = 7.6e13 * CM3 * ca.exp(-38000.0 / T)
    k2f = 6.4e9 * CM3 * T * ca.exp(-3150.0 / T)
    k3f = 4.1e13 * CM3
    K1 = reaction_K(T, {"O": 1, "N2": 1}, {"NO": 1, "N": 1})
    K2 = reaction_K(T, {"N": 1, "O2": 1}, {"NO": 1, "O": 1})
    K3 = reaction_K(T, {"N": 1, "OH": 1}, {"NO": 1, "H": 1})
    return {"k1f": k1f, "k2f": k2f, "k3f": k3f, "k1b": k1f / K1, "k2b": k2f / K2, "k3b": k3f / K3}


def no_rate(NO, T, c):
    """Net NO formation rate, mol/(m3 s), with N in quasi-steady state.

    Parameters
    ----------
    NO : mol/m3; T : K; c : dict of concentrations (mol/m3) of O, N2, O2, OH, H.
    """
    k = zeldovich_constants(T)
    N = (k["k1f"] * c["O"] * c["N2"] + NO * (k["k2b"] * c["O"] + k["k3b"] * c["H"])) / (
        k["k1b"] * NO + k["k2f"] * c["O2"] + k["k3f"] * c["OH"])
    r1 = k["k1f"] * c["O"] * c["N2"] - k["k1b"] * NO * N
    r2 = k["k2f"] * N * c["O2"] - k["k2b"] * NO * c["O"]
    r3 = k["k3f"] * N * c["OH"] - k["k3b"] * NO * c["H"]
    return r1 + r2 + r3


def co_rate(CO, T, c):
    """Net CO change, mol/(m3 s), linearized about the equilibrium ``c['CO']``."""
    k1 = 6.76e10 * CM3 * ca.exp(T / 1102.0)
    k2 = 2.5e12 * CM3 * ca.exp(-24055.0 / T)
    R = (k1 * c["OH"] + k2 * c["O2"]) * c["CO"]
    return -R * (CO / c["CO"] - 1.0)


class ExhaustKinetics(Component):
    """NO and CO mole fractions of burned gas at temperature ``T`` and pressure ``p``.

    Inputs ``T`` (K) and ``p`` (Pa) are the burned-gas state (from a
    cylinder trace or a bench reading); states ``x_NO`` and ``x_CO`` are mole
    fractions; ``x_NO_eq`` and ``x_CO_eq`` their equilibrium values. The gas is
    treated as a closed parcel: mole fractions change only by reaction.

    Parameters
    ----------
    phi : float, 0 < phi < 1
        Fuel-air equivalence ratio (1 / lambda).
    n_C, n_H : float
        Fuel formula C_nH_m (iso-octane: 8, 18).
    x_NO_start, x_CO_start : float
        Initial mole fractions.
    """

    def __init__(self, name, *, phi, n_C=8.0, n_H=18.0, x_NO_start=0.0, x_CO_start=0.0):
        super().__init__(name)
        self.phi = self.parameter("phi", phi, min=1e-3, max=0.999,
                                  description="equivalence ratio (lean closure)")
        self.n_C = self.parameter("n_C", n_C, min=0.0)
        self.n_H = self.parameter("n_H", n_H, min=0.0)
        self.T = self.input("T", unit="K", start=2000.0, description="burned-gas temperature")
        self.p = self.input("p", unit="Pa", start=1e6, description="pressure")
        self.x_NO = self.variable("x_NO", start=x_NO_start, unit="1", nominal=1e-3)
        self.x_CO = self.variable("x_CO", start=x_CO_start, unit="1", nominal=1e-3)
        self.x_NO_eq = self.variable("x_NO_eq", unit="1", nominal=1e-3)
        self.x_CO_eq = self.variable("x_CO_eq", unit="1", nominal=1e-3)

    def equations(self):
        T, p = self.T, self.p
        eq_state = equilibrium_fractions(T, p, self.phi, self.n_C, self.n_H)
        # radicals in equilibrium with the majors as they are, with the NO formed so far
        x = equilibrium_fractions(T, p, self.phi, self.n_C, self.n_H, x_NO=self.x_NO)
        c_tot = p / (R_UNIVERSAL * T)  # mol/m3
        c = {k: v * c_tot for k, v in x.items()}
        return [
            self.x_NO_eq == eq_state["NO"],
            self.x_CO_eq == eq_state["CO"],
            # species balances of a closed parcel, in mole fractions
            der(self.x_NO) == no_rate(self.x_NO * c_tot, T, c) / c_tot,
            der(self.x_CO) == co_rate(self.x_CO * c_tot, T, c) / c_tot,
        ]
