"""Incompressible coolant media: constant or temperature-dependent properties.

A :class:`Medium` is a plain Python object, fixed when a system is built (it
is not a run-time parameter). Specific enthalpy is linear in temperature,

    h = cp (T - T_ref)          [J/kg]

so a volume's energy balance in ``h`` is its balance in ``T`` scaled by cp.
Density and viscosity may depend on temperature; the mass balance of every
volume stays incompressible (thermal expansion is taken up by the expansion
tank, which the circuits here do not resolve), so a temperature-dependent
density enters only the volumetric flow, friction and the heat capacity of
volumes.
"""

import math

import casadi as ca

from ...errors import ModelDefinitionError


class Medium:
    """Liquid coolant properties.

    Parameters
    ----------
    name : str
        For reports and errors.
    rho : float, kg/m3, (0, 1e5)
        Density at ``T_rho`` (constant unless ``beta`` is given).
    cp : float, J/(kg K), (0, 1e5)
        Specific heat capacity (constant).
    mu : float, Pa s, (0, 10)
        Dynamic viscosity at ``T_mu``.
    T_ref : float, K
        Temperature of zero specific enthalpy.
    beta : float, 1/K, [0, 1e-2), optional
        Volumetric expansion coefficient: ``rho(T) = rho (1 - beta (T - T_rho))``.
        0 (default) keeps the density constant.
    T_rho : float, K
        Reference temperature of ``rho``.
    B_mu : float, K, [0, 1e4], optional
        Andrade coefficient: ``mu(T) = mu exp(B_mu (1/T - 1/T_mu))``. 0 (default)
        keeps the viscosity constant.
    T_mu : float, K
        Reference temperature of ``mu``.

    Examples
    --------
    >>> m = Medium("glycol", rho=1050.0, cp=3500.0)
    >>> m.h(298.15) - m.h(288.15)
    35000.0
    >>> round(m.T(m.h(350.0)), 9)
    350.0
    """

    def __init__(self, name="coolant", *, rho, cp, mu=1.0e-3, T_ref=273.15, beta=0.0,
                 T_rho=293.15, B_mu=0.0, T_mu=293.15):
        self.name = name
        for key, value, lo, hi in (("rho", rho, 0.0, 1e5), ("cp", cp, 0.0, 1e5),
                                   ("mu", mu, 0.0, 10.0)):
            if not (lo < float(value) < hi):
                raise ModelDefinitionError(
                    f"medium {name}: {key} must be in ({lo}, {hi}), got {value}",
                    hint=f"give {key} in SI units")
        if not (0.0 <= beta < 1e-2):
            raise ModelDefinitionError(f"medium {name}: beta must be in [0, 0.01) 1/K, got {beta}",
                                       hint="a liquid expands by about 5e-4 per K")
        if not (0.0 <= B_mu <= 1e4):
            raise ModelDefinitionError(f"medium {name}: B_mu must be in [0, 1e4] K, got {B_mu}")
        self.rho0, self.cp, self.mu0 = float(rho), float(cp), float(mu)
        self.T_ref, self.beta, self.T_rho = float(T_ref), float(beta), float(T_rho)
        self.B_mu, self.T_mu = float(B_mu), float(T_mu)

    @property
    def constant_density(self):
        """True if the density does not depend on temperature."""
        return self.beta == 0.0

    @property
    def constant(self):
        """True if neither density nor viscosity depends on temperature."""
        return self.beta == 0.0 and self.B_mu == 0.0

    def unit_constants(self):
        """The properties that enter equations as plain numbers, with their units
        (what the unit check of :func:`benchtwin.check_units` cannot see in them). Not
        the viscosity: its 1e-3 Pa s could not be told from a 1e-3 written elsewhere."""
        return {"rho": (self.rho0, "kg/m3"), "cp": (self.cp, "J/(kg.K)")}

    def h(self, T):
        """Specific enthalpy (J/kg) at temperature ``T`` (K)."""
        return self.cp * (T - self.T_ref)

    def T(self, h):
        """Temperature (K) at specific enthalpy ``h`` (J/kg)."""
        return self.T_ref + h / self.cp

    def rho(self, T=None):
        """Density (kg/m3) at ``T`` (K); the constant value if ``beta`` is 0."""
        if self.constant_density or T is None:
            return self.rho0
        return self.rho0 * (1.0 - self.beta * (T - self.T_rho))

    def mu(self, T=None):
        """Dynamic viscosity (Pa s) at ``T`` (K); the constant value if ``B_mu`` is 0."""
        if self.B_mu == 0.0 or T is None:
            return self.mu0
        exp = ca.exp if isinstance(T, (ca.SX, ca.MX)) else math.exp
        return self.mu0 * exp(self.B_mu * (1.0 / T - 1.0 / self.T_mu))

    def __repr__(self):
        return f"<Medium {self.name}: rho={self.rho0} kg/m3, cp={self.cp} J/(kg K)>"


#: 50/50 water-glycol with the constant properties of the cooling benchmark
WATER_GLYCOL = Medium("water-glycol 50/50", rho=1050.0, cp=3500.0, mu=1.5e-3)

#: the same mixture with temperature-dependent density and viscosity
#: (about 3.5e-3 Pa s at 20 degC, 0.9e-3 Pa s at 90 degC)
WATER_GLYCOL_VARIABLE = Medium("water-glycol 50/50 (variable)", rho=1070.0, cp=3500.0,
                               mu=3.5e-3, beta=6e-4, T_rho=293.15, B_mu=2060.0, T_mu=293.15)

#: Modelica.Thermal.FluidHeatFlow's default medium (every property 1): for
#: comparing the examples with the Modelica Standard Library's documented values
UNIT_MEDIUM = Medium("unit medium (MSL FluidHeatFlow default)", rho=1.0, cp=1.0, mu=1.0,
                     T_ref=273.15)
