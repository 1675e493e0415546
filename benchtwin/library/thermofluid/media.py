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
from .saturation import water_saturation_pressure, water_saturation_temperature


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
    water_mole_fraction : float, (0, 1], optional
        Water's mole fraction in the liquid: gives the medium a boiling point,
        :meth:`T_sat`, by Raoult's law on water's IAPWS-IF97 saturation line (see
        :mod:`.saturation`; 0.756 for 50/50 water-glycol, 1 for water). Every coolant
        volume of such a medium then has a ``boiling_margin`` (K), ``T_sat(p) - T`` at
        its lowest pressure (a pipe's, radiator's or jacket's lower port pressure, a
        MixingVolume's one pressure; a HeatExchanger has ``boiling_margin_1`` and
        ``_2``), bounded below by 0: a run where the coolant boils warns
        (``BoundWarning``) naming the volume and the time; every pump has an
        ``NPSH_margin`` (m) against cavitation, with its ``NPSH_r``. None (default): no
        saturation line, and no margins.

    Examples
    --------
    >>> m = Medium("glycol", rho=1050.0, cp=3500.0)
    >>> m.h(298.15) - m.h(288.15)
    35000.0
    >>> round(m.T(m.h(350.0)), 9)
    350.0
    >>> boiling = m.replace(water_mole_fraction=0.756)
    >>> round(boiling.T_sat(101325.0) - 273.15, 1)  # degC at 1 atm
    108.0
    """

    def __init__(self, name="coolant", *, rho, cp, mu=1.0e-3, T_ref=273.15, beta=0.0,
                 T_rho=293.15, B_mu=0.0, T_mu=293.15, water_mole_fraction=None):
        self.name = name
        self._given = dict(rho=rho, cp=cp, mu=mu, T_ref=T_ref, beta=beta, T_rho=T_rho,
                           B_mu=B_mu, T_mu=T_mu, water_mole_fraction=water_mole_fraction)
        if water_mole_fraction is not None and not 0.0 < float(water_mole_fraction) <= 1.0:
            raise ModelDefinitionError(
                f"medium {name}: water_mole_fraction must be in (0, 1], got "
                f"{water_mole_fraction}",
                hint="0.756 for 50/50 water-glycol by volume, 1 for water; None for no "
                     "saturation line")
        self.water_mole_fraction = (None if water_mole_fraction is None
                                    else float(water_mole_fraction))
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

    @property
    def boils(self):
        """True if the medium has a saturation line (``water_mole_fraction`` given)."""
        return self.water_mole_fraction is not None

    def T_sat(self, p):
        """Boiling temperature (K) at pressure ``p`` (Pa): where the water's partial
        vapour pressure ``x_w p_sat,water(T)`` reaches ``p`` (Raoult's law)."""
        return water_saturation_temperature(p / self._water_fraction())

    def p_sat(self, T):
        """Vapour pressure (Pa) of the medium's water at ``T`` (K): ``x_w p_sat,water(T)``."""
        return self._water_fraction() * water_saturation_pressure(T)

    def _water_fraction(self):
        """``water_mole_fraction``, refused where the medium has no saturation line."""
        if not self.boils:
            raise ModelDefinitionError(
                f"medium {self.name} has no saturation line",
                hint="give Medium(..., water_mole_fraction=...) (0.756 for 50/50 "
                     "water-glycol)")
        return self.water_mole_fraction

    def replace(self, name=None, **changes):
        """A copy with some properties changed (``WATER_GLYCOL.replace(
        water_mole_fraction=0.756)``); ``name`` defaults to this one's."""
        unknown = sorted(set(changes) - set(self._given))
        if unknown:
            raise ModelDefinitionError(
                f"medium {self.name}: no property {unknown[0]!r}",
                hint=f"the properties are {', '.join(self._given)}")
        return Medium(self.name if name is None else name, **{**self._given, **changes})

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
