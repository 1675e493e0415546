"""A permanent-magnet DC motor, built from the library's own parts."""

from ...components import Component, connect
from ..mechanical import Damper, Fixed, Inertia
from .basic import EMF, Inductor, Resistor


class DCMotor(Component):
    """Permanent-magnet DC machine: armature ``Ra``, ``La`` and EMF ``k``, rotor ``J``.

    ``v = Ra i + La di/dt + k w`` and ``J dw/dt = k i - d w - tau_load``: a
    composition of :class:`Resistor`, :class:`Inductor`, :class:`EMF`, a rotor
    :class:`~benchtwin.library.mechanical.Inertia` and a bearing
    :class:`~benchtwin.library.mechanical.Damper` to the housing, as
    ``Modelica.Electrical.Machines.BasicMachines.DCMachines.DC_PermanentMagnet``
    without its brush and core losses.

    Connectors: pins ``p``, ``n``; ``flange`` (the shaft end); with
    ``heat_port=True`` the armature's THERMAL ``heat_port`` (its Joule heat
    warms whatever it is connected to, and its temperature sets ``Ra`` through
    ``alpha``).

    Parameters
    ----------
    Ra : float, Ohm, >= 0
        Armature resistance (at ``T_ref``).
    La : float, H, > 0
        Armature inductance.
    k : float, N.m/A (= V.s/rad), > 0
        Torque constant; the no-load speed at voltage ``V`` is ``V / k``.
    J : float, kg.m2, > 0
        Rotor inertia.
    d : float, N.m.s/rad, >= 0
        Viscous bearing friction (default 0).
    w_start : float, rad/s; i_start : float, A
    heat_port, alpha, T_ref : see :class:`Resistor`

    Children: ``armature`` (Resistor), ``inductance``, ``emf``, ``rotor``,
    ``bearing``, ``housing``. Mechanical power at the shaft is
    ``emf.tau * rotor.w`` minus the bearing's ``d w^2``.
    """

    def __init__(self, name, *, Ra, La, k, J, d=0.0, w_start=0.0, i_start=0.0,
                 heat_port=False, alpha=0.0, T_ref=300.15):
        super().__init__(name)
        self.armature = Resistor("armature", R=Ra, alpha=alpha, T_ref=T_ref,
                                 heat_port=heat_port, i_start=i_start)
        self.inductance = Inductor("inductance", L=La, i_start=i_start)
        self.emf = EMF("emf", k=k)
        self.rotor = Inertia("rotor", J=J, w_start=w_start)
        self.bearing = Damper("bearing", d=d)
        self.housing = Fixed("housing")
        connect(self.armature.n, self.inductance.p)
        connect(self.inductance.n, self.emf.p)
        connect(self.emf.flange, self.rotor.flange_a, self.bearing.flange_b)
        connect(self.bearing.flange_a, self.housing.flange)
        self.p = self.armature.p
        self.n = self.emf.n
        self.flange = self.rotor.flange_b
        if heat_port:
            self.heat_port = self.armature.heat_port
