"""Dynamic brake of the test bench: an asynchronous machine in generator mode.

The machine's torque follows from its slip against the synchronous speed
``w_sync`` (rad/s, set by the frequency of its supply). With the speed
ratio ``s = w / w_sync`` the method's load law (its balance equation (1))
is the power ``P = N0 n0 (s - 1) max(1, s)``: above synchronous speed the
machine generates and brakes the engine, with a torque linear in the slip
``P / w = N0 n0 (w - w_sync) / w_sync^2``; below it the machine motors.
``n0`` is the normalized nominal load (the machine's excitation level, an
input, 0 = unloaded) and ``N0`` the nominal power that normalizes it.

A Kloss characteristic with breakdown slip ``sigma_k`` and the same slope
at synchronous speed is offered as ``law='kloss'``.

:class:`DynamicBrake` adds the regulator of the synchronous frequency: a
PI that sets ``w_sync`` to hold the shaft at a speed setpoint, as a
dynamometer in speed mode does.
"""

import casadi as ca

from ...components import ROTATIONAL, Component, connect
from ...errors import ModelDefinitionError
from ..control import PI
from ..mechanical import SpeedSensor


class AsynchronousMachine(Component):
    """Asynchronous machine as a brake: torque from slip against ``w_sync``.

    Connectors: ``flange``; inputs ``w_sync`` (rad/s, > 0) and ``load``
    (normalized nominal load n0, >= 0); output ``n`` (normalized load
    ``P / N0``, the bench's load meter). Variables: ``tau`` (N.m, braking
    torque, > 0 when generating), ``P`` (W, absorbed power ``tau w``).

    Parameters
    ----------
    N0 : W, nominal power normalizing the load
    law : 'method' (power law of the method's equation (1)) or 'kloss'
    s_min : 1, speed ratio below which the method law's ``P / w`` is capped
        (its motoring torque grows as ``1 / s`` towards standstill)
    sigma_k : 1, breakdown slip of the Kloss law
    connected : bool, False disconnects the machine (no torque); a parameter,
        so ``params={"<path>.connected": 0}`` switches it between runs
    """

    def __init__(self, name, *, N0, law="method", s_min=0.05, sigma_k=0.2, connected=True):
        super().__init__(name)
        if law not in ("method", "kloss"):
            raise ModelDefinitionError(f"{name}: law must be 'method' or 'kloss', got {law!r}")
        self.law = law
        self.flange = self.port("flange", ROTATIONAL, description="shaft of the machine")
        self.w_sync = self.input("w_sync", unit="rad/s", start=314.159, nominal=100.0,
                                 description="synchronous speed")
        self.load = self.input("load", unit="1", description="normalized nominal load n0")
        self.N0 = self.parameter("N0", N0, unit="W", min=1e-9, description="nominal power")
        self.s_min = self.parameter("s_min", s_min, min=1e-6, max=1.0,
                                    description="speed ratio capping the motoring torque")
        self.sigma_k = self.parameter("sigma_k", sigma_k, min=1e-6, description="breakdown slip")
        self.connected = self.parameter("connected", 1.0 if connected else 0.0, min=0.0,
                                        max=1.0, description="1 connected, 0 disconnected")
        self.tau = self.variable("tau", unit="N.m", nominal=100.0, description="braking torque")
        self.P = self.variable("P", unit="W", nominal=1e4, description="absorbed power")
        self.n = self.output("n", unit="1", description="normalized load P / N0 (load meter)")

    def torque(self):
        """Braking torque (N.m) as an expression of the flange speed and the inputs."""
        w, ws = self.flange.w, self.w_sync
        s = w / ws
        k = self.connected * self.N0 * self.load / ws
        if self.law == "method":
            # P = N0 n0 (s - 1) max(1, s), torque P / w = P / (ws s)
            return k * (s - 1) * ca.fmax(1, s) / ca.fmax(s, self.s_min)
        sigma = 1 - s  # motor slip, negative when generating
        return -k * sigma * self.sigma_k ** 2 / (sigma ** 2 + self.sigma_k ** 2)

    def equations(self):
        return [
            self.tau == self.torque(),
            self.flange.tau == self.tau,
            self.P == self.tau * self.flange.w,
            self.n == self.P / self.N0,
        ]


class DynamicBrake(Component):
    """Asynchronous machine with the regulator of its synchronous frequency.

    Connectors: ``flange``; inputs ``w_set`` (rad/s) and ``load`` (n0);
    output ``n`` (normalized load ``P / N0``).
    With ``regulated=True`` a :class:`~benchtwin.library.control.PI` (gain
    ``k`` in (rad/s) per (rad/s), integral time ``Ti``) sets ``w_sync`` in
    ``[w_sync_min, w_sync_max]`` so that the shaft runs at ``w_set``: a
    faster shaft lowers ``w_sync``, which raises the slip and the braking
    torque. With ``regulated=False`` the machine runs at ``w_sync = w_set``.

    Children: ``machine`` (:class:`AsynchronousMachine`), ``sensor``,
    ``regulator``.
    """

    def __init__(self, name, *, N0, law="method", regulated=True, k=0.5, Ti=0.1,
                 w_sync_min=10.0, w_sync_max=1000.0, w_sync_start=314.159, connected=True):
        super().__init__(name)
        self.machine = AsynchronousMachine("machine", N0=N0, law=law, connected=connected)
        self.flange = self.machine.flange
        self.n = self.machine.ports["n"]
        self.w_set = self.input("w_set", unit="rad/s", start=w_sync_start, nominal=100.0,
                                description="speed setpoint (or w_sync when unregulated)")
        self.load = self.input("load", unit="1", description="normalized nominal load n0")
        connect(self.load, self.machine.load)
        if regulated:
            self.sensor = SpeedSensor("sensor")
            self.regulator = PI("regulator", k=k, Ti=Ti, y_min=w_sync_min, y_max=w_sync_max,
                                y_start=w_sync_start, unit="rad/s", u_unit="rad/s")
            connect(self.sensor.flange, self.machine.flange)
            connect(self.w_set, self.regulator.u_s)
            connect(self.sensor.w, self.regulator.u_m)
            connect(self.regulator.y, self.machine.w_sync)
        else:
            connect(self.w_set, self.machine.w_sync)
