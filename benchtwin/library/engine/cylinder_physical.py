"""Crank-angle-resolved single-zone cylinder (the multi-function engine model).

First law of an open, well-mixed, ideal-gas control volume of volume ``V(theta)``::

    dU/dt = H_intake + H_exhaust - p dV/dt + Q_comb - Q_wall

with ``U = m u(T, xb)`` of the fresh/burned mixture (:mod:`.gas`), Wiebe heat
release ``Q_comb = LHV r`` (:mod:`.combustion`), Woschni wall heat
(:mod:`.heat_transfer`), valve flows by the compressible orifice law
(:mod:`.valves`) and self-ignition by the Livengood-Wu integral
(:mod:`.knock`). The temperature is the state; its derivative follows from
the first law solved for ``dT/dt``, so the model is an explicit ODE and the
integrator never iterates on algebraic equations.

Composition: total mass ``m``, unburned fuel ``m_fuel``, burned gas
``m_burned`` and fuel-derived mass ``m_Z`` (the stream ``X`` of a GAS port is
the fuel-derived mass fraction, conserved through combustion). Gas entering
through the intake is fresh (its fuel unburned); gas entering through the
exhaust valve (backflow) is burned. Residual gas is what the exhaust stroke
leaves in the clearance volume.

End gas: its temperature ``T_unburned`` and the motored pressure
``p_motored`` (Woschni) follow the mixture outside the combustion window
(relaxation at ``RELAX`` per radian) and compress isentropically inside it.
The Livengood-Wu integral runs from inlet valve closure until the Wiebe
curve reaches 90 % burned (later the end gas is too small to matter), is
held until exhaust valve opening and
decays to zero during gas exchange. When it passes 1 while fuel is left,
the rest burns at ``knock_rate`` per radian: the self-ignition (knock) cycle.
"""

import math

import casadi as ca

from ...components import der
from .combustion import wiebe_hazard
from .cylinder import CYCLE, PartialCylinder, cylinder_volume
from .gas import ENGINE_GAS
from .heat_transfer import C1_CLOSED, C1_GAS_EXCHANGE, wall_area, woschni_h, woschni_speed
from .knock import livengood_wu_rate
from .valves import curtain_area, orifice_mass_flow, valve_lift, wrap_angle

#: end-gas relaxation and knock-integral reset rates, per radian of crank angle
RELAX = 20.0
RESET = 5.0
#: width of the knock ramp in the Livengood-Wu integral
KNOCK_RAMP = 0.02


def _in_window(phi, start, end):
    """1 where ``phi`` lies in the crank-angle window [start, end) (wrapping), else 0."""
    return wrap_angle(phi - start, CYCLE) < wrap_angle(end - start, CYCLE)


class PhysicalCylinder(PartialCylinder):
    """Single-zone spark-ignition cylinder with gas exchange and knock.

    Parameters (angles in deg of the 720-deg cycle, see :mod:`.cylinder`)
    ----------
    bore, stroke, conrod, compression_ratio : see :class:`PartialCylinder`
    ivo, ivc, evo, evc : deg
        Inlet / exhaust valve opening and closing angles.
    lift_intake, lift_exhaust : m
        Maximum valve lifts (0 keeps a valve shut).
    d_intake, d_exhaust : m
        Valve (inner seat) diameters.
    Cd_valve : float
        Discharge coefficient of both valves.
    spark : deg
        Start of combustion (e.g. 345 = 15 deg before firing TDC).
    burn_duration : deg
        Wiebe duration ``dphi``.
    wiebe_a, wiebe_m : float
        Wiebe efficiency and form factors.
    LHV : J/kg
        Lower heating value of the fuel.
    AFR_st : float
        Stoichiometric air-fuel mass ratio.
    octane : float
        Octane number in the Douaud-Eyzat delay.
    knock_rate : 1/rad
        Burn rate of the remaining fuel once the end gas self-ignites.
    k_woschni : float
        Multiplier of Woschni's coefficient (0: adiabatic).
    gas : GasMixture
        Working medium (fresh charge and burned gas).
    p_start, T_start : Pa, K
        Initial cylinder state at ``theta_start``.
    xb_start : float
        Initial burned mass fraction (residual gas).
    Z_start : float
        Fuel mass fraction of the initial fresh part.
    """

    def __init__(self, name, *, bore, stroke, conrod, compression_ratio, theta_start=0.0,
                 p_crankcase=1.0e5, ivo=710.0, ivc=220.0, evo=500.0, evc=10.0,
                 lift_intake, lift_exhaust, d_intake, d_exhaust, Cd_valve=0.7,
                 spark=345.0, burn_duration=50.0, wiebe_a=6.908, wiebe_m=2.0,
                 LHV=43.4e6, AFR_st=14.7, octane=95.0, knock_rate=60.0, k_woschni=1.0,
                 gas=ENGINE_GAS, p_start=1.0e5, T_start=900.0, xb_start=1.0, Z_start=0.0):
        super().__init__(name, bore=bore, stroke=stroke, conrod=conrod,
                         compression_ratio=compression_ratio, theta_start=theta_start,
                         p_crankcase=p_crankcase)
        self.gas = gas
        P = self.parameter
        deg = dict(unit="deg", min=-720.0, max=1440.0)
        self.ivo, self.ivc = P("ivo", ivo, **deg), P("ivc", ivc, **deg)
        self.evo, self.evc = P("evo", evo, **deg), P("evc", evc, **deg)
        self.lift_intake = P("lift_intake", lift_intake, unit="m", min=0.0)
        self.lift_exhaust = P("lift_exhaust", lift_exhaust, unit="m", min=0.0)
        self.d_intake = P("d_intake", d_intake, unit="m", min=1e-4)
        self.d_exhaust = P("d_exhaust", d_exhaust, unit="m", min=1e-4)
        self.Cd_valve = P("Cd_valve", Cd_valve, min=0.0, max=1.0)
        self.spark = P("spark", spark, **deg)
        self.burn_duration = P("burn_duration", burn_duration, unit="deg", min=1e-3, max=360.0)
        self.wiebe_a = P("wiebe_a", wiebe_a, min=1e-3)
        self.wiebe_m = P("wiebe_m", wiebe_m, min=0.0)
        self.LHV = P("LHV", LHV, unit="J/kg", min=0.0)
        self.AFR_st = P("AFR_st", AFR_st, min=1.0)
        self.octane = P("octane", octane, min=1.0, max=150.0)
        self.knock_rate = P("knock_rate", knock_rate, unit="1/rad", min=0.0)
        self.k_woschni = P("k_woschni", k_woschni, min=0.0)

        # start state from p, T, V(theta_start): numbers, computed once here
        V0 = cylinder_volume(math.radians(theta_start), bore, stroke, conrod, compression_ratio)
        m0 = p_start * float(V0) / (float(gas.R(xb_start)) * T_start)
        V = self.variable
        self.m = V("m", start=m0, unit="kg", nominal=5e-4, description="gas mass")
        self.T = V("T", start=T_start, unit="K", nominal=1000.0, description="gas temperature")
        self.m_fuel = V("m_fuel", start=(1 - xb_start) * m0 * Z_start, unit="kg", nominal=3e-5,
                        description="unburned fuel mass")
        self.m_burned = V("m_burned", start=xb_start * m0, unit="kg", nominal=5e-4,
                          description="burned gas mass")
        self.m_Z = V("m_Z", start=(1 - xb_start) * m0 * Z_start + xb_start * m0 / (1 + AFR_st),
                     unit="kg", nominal=3e-5, description="fuel-derived mass, burned or not")
        self.T_unburned = V("T_unburned", start=T_start, unit="K", nominal=1000.0,
                            description="end-gas temperature")
        self.p_motored = V("p_motored", start=p_start, unit="Pa", nominal=1e6,
                           description="motored pressure (Woschni)")
        self.knock_integral = V("knock_integral", unit="1", description="Livengood-Wu integral")
        self.E_comb = V("E_comb", unit="J", nominal=1e3, description="heat released, integral")
        self.W_ind = V("W_ind", unit="J", nominal=1e3, description="work on the piston, integral")
        self.E_wall = V("E_wall", unit="J", nominal=1e3, description="heat to the wall, integral")
        self.H_net = V("H_net", unit="J", nominal=1e3, description="enthalpy in through valves, integral")
        self.p = V("p", start=p_start, unit="Pa", nominal=1e6, description="cylinder pressure")
        self.xb = V("xb", start=xb_start, unit="1", description="burned mass fraction")
        self.Q_comb = V("Q_comb", unit="W", nominal=1e5, description="heat release rate")
        self.Q_wall = V("Q_wall", unit="W", nominal=1e4, description="heat flow to the wall")
        self.knock = V("knock", unit="1", description="self-ignition indicator 0..1")

    def equations(self):
        g, rad = self.gas, math.pi / 180.0
        w = self.flange.w
        w_fwd = ca.fmax(w, 0.0)
        phi = self.cycle_angle()
        V, m, T, p, xb = self.V, self.m, self.T, self.p, self.xb
        R, cv, u, h = g.R(xb), g.cv(T, xb), g.u(T, xb), g.h(T, xb)
        gamma = (cv + R) / cv

        # valve flows: curtain area of the lift profile, compressible orifice law
        lift_i = valve_lift(phi, self.ivo * rad, wrap_angle((self.ivc - self.ivo) * rad),
                            self.lift_intake)
        lift_e = valve_lift(phi, self.evo * rad, wrap_angle((self.evc - self.evo) * rad),
                            self.lift_exhaust)
        h_i, Z_i = self.instream(self.intake.h_outflow), self.instream(self.intake.X_outflow)
        h_e, Z_e = self.instream(self.exhaust.h_outflow), self.instream(self.exhaust.X_outflow)
        T_i, T_e = g.fresh.T_from_h(h_i), g.burned.T_from_h(h_e)
        cyl = (p, T, R, gamma)
        m_i = orifice_mass_flow(self.Cd_valve * curtain_area(lift_i, self.d_intake),
                                (self.intake.p, T_i, g.fresh.R, g.fresh.gamma(T_i)), cyl)
        m_e = orifice_mass_flow(self.Cd_valve * curtain_area(lift_e, self.d_exhaust),
                                (self.exhaust.p, T_e, g.burned.R, g.burned.gamma(T_e)), cyl)
        m_in_i, m_in_e = ca.fmax(m_i, 0.0), ca.fmax(m_e, 0.0)
        m_out = ca.fmin(m_i, 0.0) + ca.fmin(m_e, 0.0)  # <= 0

        # combustion: Wiebe hazard on the unburned fuel, plus self-ignition
        burning = _in_window(phi, self.spark * rad, self.evo * rad)
        closed = _in_window(phi, self.ivc * rad, self.evo * rad)
        # the Livengood-Wu integral runs from IVC until 90 % of the charge is burned
        # (Wiebe: x_b = 0.9 at s90 = (ln 10 / a)^(1 / (m + 1)) of the burn duration)
        s90 = (math.log(10.0) / self.wiebe_a) ** (1.0 / (self.wiebe_m + 1.0))
        induction = _in_window(phi, self.ivc * rad, (self.spark + s90 * self.burn_duration) * rad)
        knock = ca.fmin(ca.fmax((self.knock_integral - 1.0) / KNOCK_RAMP, 0.0), 1.0) * burning
        hazard = wiebe_hazard(phi, self.spark * rad, self.burn_duration * rad, self.wiebe_a,
                              self.wiebe_m) + self.knock_rate * knock
        air = ca.fmax(m - self.m_fuel - self.m_burned, 0.0)
        r = w_fwd * hazard * ca.fmin(self.m_fuel, air / self.AFR_st)  # kg/s of fuel burned

        # wall heat (Woschni)
        Sp = self.stroke * w_fwd / math.pi
        C1 = ca.if_else(closed, C1_CLOSED, C1_GAS_EXCHANGE)
        speed = woschni_speed(Sp, C1, self.displacement, m, R, p, self.p_motored)
        Q_wall = self.k_woschni * woschni_h(self.bore, p, T, speed) * wall_area(self.bore, V) * (
            T - self.wall.T)

        # balances
        dV = self.dV_dtheta() * w
        H = m_in_i * h_i + m_in_e * h_e + m_out * h
        dm = m_i + m_e
        dm_burned = m_in_e + m_out * xb + (1.0 + self.AFR_st) * r
        dxb = (dm_burned - xb * dm) / m
        dU = H - p * dV + self.Q_comb - self.Q_wall
        dT = (dU - u * dm - m * g.du_dxb(T) * dxb) / (m * cv)
        dp = p * (dm / m + (g.burned.R - g.fresh.R) * dxb / R + dT / T - dV / V)
        outside = 1.0 - burning
        relax = RELAX * w_fwd * outside
        Tu = self.T_unburned
        return self.kinematic_equations(p) + [
            # ports
            self.intake.m_flow == m_i,
            self.exhaust.m_flow == m_e,
            self.intake.h_outflow == h,
            self.exhaust.h_outflow == h,
            self.intake.X_outflow == self.m_Z / m,
            self.exhaust.X_outflow == self.m_Z / m,
            self.wall.Q_flow == -self.Q_wall,
            # gas state
            p == m * R * T / V,
            xb == self.m_burned / m,
            self.Q_comb == self.LHV * r,
            self.Q_wall == Q_wall,
            self.knock == knock,
            # mass balances (total, unburned fuel, burned gas, fuel-derived)
            der(m) == dm,
            der(self.m_fuel) == m_in_i * Z_i + m_out * self.m_fuel / m - r,
            der(self.m_burned) == dm_burned,
            der(self.m_Z) == m_in_i * Z_i + m_in_e * Z_e + m_out * self.m_Z / m,
            # energy balance, solved for the temperature
            der(T) == dT,
            # end gas: isentropic in the combustion window, follows the mixture outside
            der(Tu) == g.fresh.R / g.fresh.cp(Tu) * Tu * dp / p + relax * (T - Tu),
            der(self.p_motored) == -g.fresh.gamma(Tu) * self.p_motored * dV / V
            + relax * (p - self.p_motored),
            der(self.knock_integral) == ca.if_else(
                induction, livengood_wu_rate(p, Tu, self.octane),
                ca.if_else(closed, 0.0, -RESET * w_fwd * self.knock_integral)),
            # energy bookkeeping for the first-law check
            der(self.E_comb) == self.Q_comb,
            der(self.W_ind) == p * dV,
            der(self.E_wall) == self.Q_wall,
            der(self.H_net) == H,
        ]
