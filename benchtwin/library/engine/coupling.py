"""Engine-to-cooling coupling: the engine as a heat source for the block.

The method treats the engine, seen from the cooling loop, as a heat
exchanger: the coolant takes a share of the fuel energy through the block.
The indicator-diagram cylinder has no wall heat of its own (its diagram
already holds the heat losses), so :class:`FuelHeatRejection` puts that
share into the block instead, from the feed and the shaft speed::

    P_fuel = n_cyl g (W_cycle / eta_i) w / (2 pi strokes / 2)     [W]
    Q_flow = x_coolant P_fuel

``W_cycle`` is one cylinder's indicated work per cycle at full feed (the
diagram's loop integral, :meth:`.IndicatorDiagram.work`), ``eta_i`` the
indicated efficiency that relates it to the fuel energy of the cycle, and
``w / (pi strokes)`` the cycles per second. With the instantaneous speed
the heat pulses with the crank speed, and its integral over one cycle is
exactly ``n_cyl g x_coolant W_cycle / eta_i``; on a cycle-averaged
crankshaft it is the same mean. Cylinders with their own wall heat
(:class:`.PhysicalCylinder`) connect their ``wall`` ports to the block
directly: a connection of THERMAL ports already sums their heat flows.

Towards the exhaust kinetics, :func:`burned_gas_temperature` splits a
single-zone cylinder state into its burned and unburned zones.
"""

import math

import casadi as ca

from ...components import ROTATIONAL, THERMAL, Component
from ...errors import ModelDefinitionError


class FuelHeatRejection(Component):
    """Heat to the block as a share ``x_coolant`` of the fuel power of diagram cylinders.

    Connectors: ``flange`` (ROTATIONAL, senses the crankshaft speed, takes no
    torque), ``heat_port`` (THERMAL, to the block: the heat leaves here,
    ``heat_port.Q_flow = -Q_flow``); input ``g`` (feed factor, the one the
    cylinders get). Variables: ``P_fuel`` (W), ``Q_flow`` (W, heat to the block).

    Parameters
    ----------
    n_cylinders : int, >= 1
    W_cycle : float, J, > 0
        Indicated work of one cylinder and cycle at full feed (``g = 1``).
    eta_i : float, 1, (0, 1]
        Indicated efficiency: fuel energy per cycle is ``g W_cycle / eta_i``.
    x_coolant : float, 1, [0, 1]
        Share of the fuel energy the coolant takes (typically 0.2 to 0.35).
    strokes : 2 or 4
    """

    def __init__(self, name, *, n_cylinders, W_cycle, eta_i, x_coolant, strokes=4):
        super().__init__(name)
        if strokes not in (2, 4):
            raise ModelDefinitionError(f"{name}: strokes must be 2 or 4, got {strokes}")
        if not (isinstance(n_cylinders, int) and n_cylinders >= 1):
            raise ModelDefinitionError(f"{name}: n_cylinders must be a positive integer, "
                                       f"got {n_cylinders!r}")
        self.strokes = strokes
        self.flange = self.port("flange", ROTATIONAL, description="crankshaft (speed only)")
        self.heat_port = self.port("heat_port", THERMAL, description="engine block")
        self.g = self.input("g", unit="1", start=1.0, description="feed factor")
        P = self.parameter
        self.n_cylinders = P("n_cylinders", n_cylinders, min=1, description="cylinders")
        self.W_cycle = P("W_cycle", W_cycle, unit="J", min=1e-9,
                         description="indicated work per cylinder and cycle at g = 1")
        self.eta_i = P("eta_i", eta_i, unit="1", min=1e-3, max=1.0,
                       description="indicated efficiency")
        self.x_coolant = P("x_coolant", x_coolant, unit="1", min=0.0, max=1.0,
                           description="share of the fuel energy to the coolant")
        self.P_fuel = self.variable("P_fuel", unit="W", nominal=1e4, description="fuel power")
        self.Q_flow = self.variable("Q_flow", unit="W", nominal=1e4,
                                    description="heat to the block")

    def equations(self):
        cycles_per_s = self.flange.w / (math.pi * self.strokes)
        return [
            self.flange.tau == 0,
            self.P_fuel == self.n_cylinders * self.g * self.W_cycle / self.eta_i * cycles_per_s,
            # energy: the coolant's share of the fuel power enters the block
            self.Q_flow == self.x_coolant * self.P_fuel,
            self.heat_port.Q_flow == -self.Q_flow,
        ]


def burned_gas_temperature(gas, T, xb, T_unburned, y_unburned, y_min=1e-3):
    """Burned-zone temperature (K) of a single-zone cylinder state, by an energy split.

    The single-zone cylinder (:class:`.PhysicalCylinder`) knows the mean
    temperature ``T`` of its mixture, the burned-gas mass fraction ``xb`` and
    the end-gas temperature ``T_unburned``. The unburned zone is the charge
    not yet reached by the flame, a mass fraction ``y_unburned`` (for a
    homogeneous charge ``m_fuel (1 + AFR) / m``); the burned zone is the rest:
    burned gas, and in a lean engine the excess air that burned with it.
    Splitting the internal energy between the zones::

        u(T, xb) = y_u u_fresh(T_u) + (1 - y_u) u(T_b, xb / (1 - y_u))

    gives ``T_b``. Before the spark (``y_u = 1 - xb``, ``T_u = T``) and after
    combustion (``y_u = 0``) it is ``T`` itself; during combustion it is the
    hot burned gas in which NO forms. ``y_u`` is clipped to ``[0, 1 - xb]``
    (the unburned zone is fresh gas; a charge richer than the ``AFR`` used
    for ``y_u`` would otherwise claim more) and ``1 - y_u`` floored at ``y_min``.

    Parameters
    ----------
    gas : GasMixture
    T, T_unburned : K
    xb, y_unburned : 1
        Burned-gas and unburned-charge mass fractions (floats or SX).

    Returns
    -------
    T_b : K
    """
    symbolic = any(isinstance(v, (ca.SX, ca.MX)) for v in (T, xb, T_unburned, y_unburned))
    lo, hi = (ca.fmax, ca.fmin) if symbolic else (max, min)
    y_u = lo(hi(y_unburned, 1.0 - xb), 0.0)
    y_b = lo(1.0 - y_u, y_min)
    u_b = (gas.u(T, xb) - y_u * gas.fresh.u(T_unburned)) / y_b
    return gas.T_from_u(u_b, xb / y_b)
