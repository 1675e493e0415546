"""A junction diode: Shockley's exponential law, continued linearly where it would overflow."""

import casadi as ca

from .interfaces import OnePort


class Diode(OnePort):
    """``i = Ids (exp(v / Vt) - 1) + v / R``, linear in ``v`` beyond ``v = Maxexp Vt``.

    As ``Modelica.Electrical.Analog.Semiconductors.Diode``: the exponential
    is continued by its tangent above ``Maxexp`` thermal voltages (so a
    forward-driven diode cannot overflow), and the parallel ``R`` is the
    leakage that keeps a reverse-biased diode's voltage determined.

    Parameters
    ----------
    Ids : float, A, > 0
        Saturation current (default 1e-6).
    Vt : float, V, > 0
        Thermal voltage times the emission coefficient (default 0.04).
    Maxexp : float, 1, > 1
        Where the exponential turns linear, in thermal voltages (default 15).
    R : float, Ohm, > 0
        Parallel (leakage) resistance (default 1e8).

    Variables: ``v`` (V), ``i`` (A, from p, the anode, to n, the cathode),
    ``LossPower`` (W, ``v i``).
    """

    def __init__(self, name, *, Ids=1e-6, Vt=0.04, Maxexp=15.0, R=1e8):
        super().__init__(name, v_nominal=1.0)
        self.Ids = self.parameter("Ids", Ids, unit="A", min=1e-30, description="saturation current")
        self.Vt = self.parameter("Vt", Vt, unit="V", min=1e-6, description="thermal voltage")
        self.Maxexp = self.parameter("Maxexp", Maxexp, unit="1", min=1.0, max=700.0,
                                     description="exponent where the law turns linear")
        self.R = self.parameter("R", R, unit="Ohm", min=1e-6, description="leakage resistance")
        self.LossPower = self.variable("LossPower", unit="W", nominal=1.0,
                                       description="heat, v i")

    def equations(self):
        x = self.v / self.Vt
        # the exponential up to Maxexp, its tangent beyond: exp(M) (1 + x - M) there
        e = ca.exp(ca.fmin(x, self.Maxexp)) * (1 + ca.fmax(x - self.Maxexp, 0))
        return OnePort.equations(self) + [
            self.i == self.Ids * (e - 1) + self.v / self.R,
            self.LossPower == self.v * self.i,
        ]
