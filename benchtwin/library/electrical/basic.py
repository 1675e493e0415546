"""Ground, resistor (optionally heating a thermal port), variable conductor, capacitor,
inductor and the electromotive force that couples a circuit to a rotating shaft."""

from ...components import ELECTRICAL, ROTATIONAL, THERMAL, Component, der
from .interfaces import OnePort


class Ground(Component):
    """Reference potential: ``p.v = 0`` (V). Every circuit needs one."""

    def __init__(self, name):
        super().__init__(name)
        self.p = self.port("p", ELECTRICAL, reference=True, description="ground pin")

    def equations(self):
        return [self.p.v == 0]


class Resistor(OnePort):
    """Ohm's law ``v = R_actual i`` with ``R_actual = R (1 + alpha (T - T_ref))``.

    Parameters
    ----------
    R : float, Ohm, >= 0
        Resistance at ``T_ref``.
    T_ref : float, K, > 0
        Reference temperature of ``R`` (default 300.15 K).
    alpha : float, 1/K
        Temperature coefficient (copper: 3.9e-3 1/K; default 0).
    heat_port : bool
        False (default): the resistor sits at ``T_ref`` and its heat leaves the
        model. True: a THERMAL ``heat_port`` gives the resistor its temperature
        and receives its Joule heat ``v i`` (W), so a winding can warm up.

    Variables: ``v`` (V), ``i`` (A), ``R_actual`` (Ohm), ``LossPower`` (W, ``v i``).
    """

    def __init__(self, name, *, R, T_ref=300.15, alpha=0.0, heat_port=False, i_start=0.0):
        super().__init__(name, i_start=i_start)
        self.R = self.parameter("R", R, unit="Ohm", min=0.0, description="resistance at T_ref")
        self.T_ref = self.parameter("T_ref", T_ref, unit="K", min=1e-6,
                                    description="reference temperature of R")
        self.alpha = self.parameter("alpha", alpha, unit="1/K", min=-0.1, max=0.1,
                                    description="temperature coefficient of R")
        self.R_actual = self.variable("R_actual", start=R, unit="Ohm", nominal=max(R, 1e-3),
                                      description="resistance at the resistor's temperature")
        self.LossPower = self.variable("LossPower", unit="W", nominal=10.0,
                                       description="Joule heat v i")
        self.has_heat_port = bool(heat_port)
        if heat_port:
            self.heat_port = self.port("heat_port", THERMAL,
                                       description="temperature in, Joule heat out")

    def equations(self):
        T = self.heat_port.T if self.has_heat_port else self.T_ref
        eqs = OnePort.equations(self) + [
            self.R_actual == self.R * (1 + self.alpha * (T - self.T_ref)),
            self.v == self.R_actual * self.i,
            self.LossPower == self.v * self.i,
        ]
        if self.has_heat_port:
            # the heat leaves the resistor into the thermal network
            eqs.append(self.heat_port.Q_flow == -self.LossPower)
        return eqs


class Capacitor(OnePort):
    """Ideal capacitor ``C der(v) = i``; ``C`` in F (> 0), ``v_start`` in V."""

    def __init__(self, name, *, C, v_start=0.0):
        super().__init__(name, v_start=v_start)
        self.C = self.parameter("C", C, unit="F", min=1e-15, description="capacitance")

    def equations(self):
        return OnePort.equations(self) + [self.C * der(self.v) == self.i]


class Inductor(OnePort):
    """Ideal inductor ``L der(i) = v``; ``L`` in H (> 0), ``i_start`` in A."""

    def __init__(self, name, *, L, i_start=0.0):
        super().__init__(name, i_start=i_start)
        self.L = self.parameter("L", L, unit="H", min=1e-15, description="inductance")

    def equations(self):
        return OnePort.equations(self) + [self.L * der(self.i) == self.v]


class EMF(OnePort):
    """Lossless electromotive force between the pins and a shaft ``flange``.

    ``v = k w`` and the torque ``k i`` drives the shaft (``flange.tau = -k i``,
    torque into the part being positive): electrical power in, ``v i``,
    equals mechanical power out, ``-flange.tau w``. A current from p to n
    motors the shaft; a shaft driven the other way generates.

    Parameters: ``k`` transformation coefficient (N.m/A = V.s/rad, > 0).
    Variables: ``v`` (V), ``i`` (A), ``w`` (rad/s), ``tau`` (N.m, torque on the shaft).
    """

    def __init__(self, name, *, k):
        super().__init__(name)
        self.flange = self.port("flange", ROTATIONAL, description="shaft")
        self.k = self.parameter("k", k, unit="N.m/A", min=1e-12,
                                description="torque per current = voltage per speed")
        self.w = self.variable("w", unit="rad/s", nominal=100.0, description="shaft speed")
        self.tau = self.variable("tau", unit="N.m", description="torque driving the shaft")

    def equations(self):
        return OnePort.equations(self) + [
            self.w == self.flange.w,
            self.v == self.k * self.w,
            self.tau == self.k * self.i,
            self.flange.tau == -self.tau,
        ]


class VariableConductor(OnePort):
    """Conductance from the input signal ``G`` (S, >= 0): ``i = G v``.

    A load bank switched in steps. ``G = 0`` is an open circuit, which is fine
    across a voltage source but not in series with an inductance (a machine's
    armature): its current is then held at zero by an equation that no longer
    names the voltage, and the DAE is singular; keep a small conductance there.
    Variables: ``v`` (V), ``i`` (A), ``LossPower`` (W, ``v i``, the heat the load
    takes).
    """

    def __init__(self, name):
        super().__init__(name)
        self.G = self.input("G", unit="S", nominal=0.1, description="conductance")
        self.LossPower = self.variable("LossPower", unit="W", nominal=1e3,
                                       description="power taken, v i")

    def equations(self):
        return OnePort.equations(self) + [
            self.i == self.G * self.v,
            self.LossPower == self.v * self.i,
        ]


class Switch(OnePort):
    """Switch closed while the input ``control`` is 1, open while 0: ``i = G v`` with
    ``G = control G_on + (1 - control) G_off``.

    A relay or a transistor as a conductance between two levels (``G_on`` the
    closed contact's, ``G_off`` the open one's leakage), so a switch opening an
    inductive load (a motor) stays solvable: the current it can no longer carry
    raises its voltage until some other path takes it; give that path (a
    freewheeling :class:`~.semiconductors.Diode` across the load), or the
    voltage spikes to ``i / G_off``.

    Parameters: ``G_on`` (S, default 1e5, 10 uOhm), ``G_off`` (S, default 1e-5).
    Input ``control`` (1, 0 open ... 1 closed; values between are a partial
    conductance). Variables: ``v`` (V), ``i`` (A), ``LossPower`` (W).
    """

    def __init__(self, name, *, G_on=1e5, G_off=1e-5):
        super().__init__(name)
        self.G_on = self.parameter("G_on", G_on, unit="S", min=1e-12,
                                   description="conductance when closed")
        self.G_off = self.parameter("G_off", G_off, unit="S", min=0.0,
                                    description="conductance when open")
        self.control = self.input("control", unit="1", description="1 closed, 0 open")
        self.LossPower = self.variable("LossPower", unit="W", nominal=1.0,
                                       description="heat in the contact, v i")

    def equations(self):
        G = self.control * self.G_on + (1 - self.control) * self.G_off
        return OnePort.equations(self) + [
            self.i == G * self.v,
            self.LossPower == self.v * self.i,
        ]
