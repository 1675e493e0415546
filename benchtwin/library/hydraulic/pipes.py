"""Pipes: friction by Hazen-Williams, Darcy-Weisbach or Chezy-Manning, plus a minor loss."""

import math

from ...errors import ModelDefinitionError
from . import losses
from .interfaces import CLOSED, OPEN, WATER, PartialLink, law_template, switch_law

LOSS_MODELS = ("hazen-williams", "darcy-weisbach", "chezy-manning")


class Pipe(PartialLink):
    """A pipe from ``port_a`` to ``port_b``: ``H_a - H_b = h_f(Q) + h_m(Q)``.

    Parameters
    ----------
    length : m (> 0)
    diameter : m, inner diameter (> 0)
    roughness : Hazen-Williams C (-), Darcy-Weisbach absolute roughness (m)
        or Manning n (s/m^(1/3)), after ``loss``
    loss : 'hazen-williams', 'darcy-weisbach' or 'chezy-manning'
    minor_loss : -, loss coefficient K of fittings (``K v^2 / 2g``)
    check_valve : bool, the pipe closes against reverse flow
    status : OPEN or CLOSED, initial status
    height_ab : m, rise from port_a to port_b
    """

    def __init__(self, name, *, length, diameter, roughness, loss="hazen-williams",
                 minor_loss=0.0, check_valve=False, status=OPEN, height_ab=0.0,
                 fluid=WATER):
        if loss not in LOSS_MODELS:
            raise ModelDefinitionError(f"{name}: unknown loss model {loss!r}",
                                       hint="use one of " + ", ".join(LOSS_MODELS))
        Q0 = 0.3048 * math.pi * diameter ** 2 / 4.0  # 1 ft/s, EPANET's first guess
        super().__init__(name, height_ab=height_ab, fluid=fluid, Q_start=Q0, status=status)
        self.loss = loss
        self.check_valve = bool(check_valve)
        self.length = self.parameter("length", length, unit="m", min=1e-9)
        self.diameter = self.parameter("diameter", diameter, unit="m", min=1e-9)
        self.roughness = self.parameter("roughness", roughness, unit="1", min=0.0,
                                        description="C, roughness (m) or Manning n")
        self.minor_loss = self.parameter("minor_loss", minor_loss, unit="1", min=0.0)

    def law(self, p_a, p_b, m_flow, height_ab, L, d, e, K, status):
        """Residual of the pipe law in its symbols (traced once per loss model and fluid)."""
        f = self.fluid
        Q = m_flow / f.rho
        dH = (p_a - p_b) / f.rho_g - height_ab
        if self.loss == "hazen-williams":
            hf = losses.hazen_williams(Q, L, d, e)
        elif self.loss == "darcy-weisbach":
            hf = losses.darcy_weisbach(Q, L, d, e, f.nu, f.g)
        else:
            hf = losses.chezy_manning(Q, L, d, e)
        # momentum balance: friction and fittings take the head difference; closed: no flow
        return switch_law(status, Q, dH, dH - hf - losses.minor_loss(Q, d, K, f.g))

    def equations(self):
        args = (self.port_a.p, self.port_b.p, self.m_flow, self.height_ab, self.length,
                self.diameter, self.roughness, self.minor_loss, self.status)
        law = law_template(("pipe", self.loss, self.fluid), self.law, len(args))
        return self.port_equations() + [law(*args)]

    def next_status(self, s):
        """Check valves close on reverse head or flow and reopen on forward head."""
        if not self.check_valve:
            return s.status
        dh = s.H_a - s.H_b
        if abs(dh) > s.htol:
            return CLOSED if (dh < -s.htol or s.Q < -s.qtol) else OPEN
        return CLOSED if s.Q < -s.qtol else s.status
