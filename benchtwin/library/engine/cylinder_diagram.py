"""Indicator-diagram cylinder: the cylinder of the simplified engine model.

The cylinder pressure is read from an indicator diagram, pressure against
piston position for each of the four strokes, interpolated linearly and
chosen by the crank angle in the cycle; the feed factor ``g`` (input, the
opening of a virtual throttle) scales it::

    p = g p_diagram(stroke(phi), x(theta) / S),   tau = (p - p_crankcase) dV/dtheta.

The diagram already contains the gas exchange, so no gas crosses the GAS
ports (their flows are zero) and no heat leaves through ``wall``.
"""

import math

import casadi as ca
import numpy as np

from ...errors import ModelDefinitionError
from .cylinder import CYCLE, PartialCylinder, cylinder_volume, piston_position

STROKES = ("intake", "compression", "expansion", "exhaust")


def piecewise_linear(s, xs, ys):
    """Linear interpolation of the table (xs, ys) at ``s`` as an SX expression.

    Written as a sum of clipped ramps, ``y0 + sum_i slope_i clip(s - x_i, 0, dx_i)``:
    about four operations a segment and continuous everywhere; held
    constant outside [xs[0], xs[-1]].
    """
    xs, ys = np.asarray(xs, float), np.asarray(ys, float)
    out = ca.SX(float(ys[0]))
    for i in range(len(xs) - 1):
        dx = xs[i + 1] - xs[i]
        out += (ys[i + 1] - ys[i]) / dx * ca.fmin(ca.fmax(s - xs[i], 0.0), dx)
    return out


class IndicatorDiagram:
    """Pressure against relative piston position (0 at TDC, 1 at BDC), per stroke.

    Parameters
    ----------
    tables : dict stroke -> (s, p)
        For each of 'intake', 'compression', 'expansion', 'exhaust': positions
        ``s`` (strictly increasing in 0..1) and pressures ``p`` (Pa).
    """

    def __init__(self, tables):
        self.tables = {}
        for k in STROKES:
            if k not in tables:
                raise ModelDefinitionError(f"IndicatorDiagram: no table for the {k} stroke",
                                           hint=f"give (s, p) tables for all of {STROKES}")
            s, p = (np.asarray(a, float) for a in tables[k])
            if s.ndim != 1 or s.shape != p.shape or len(s) < 2:
                raise ModelDefinitionError(
                    f"IndicatorDiagram {k}: s and p must be 1-D of equal length >= 2",
                    hint="pass positions and pressures as two arrays of the same length")
            if np.any(np.diff(s) <= 0):
                i = int(np.argmax(np.diff(s) <= 0))
                raise ModelDefinitionError(f"IndicatorDiagram {k}: s must increase strictly; "
                                           f"row {i + 1} has {s[i + 1]} after {s[i]}",
                                           hint="sort the table by piston position")
            self.tables[k] = (s, p)

    @classmethod
    def from_trace(cls, phi_deg, p, stroke, conrod, n=60):
        """Diagram from a crank-angle-resolved pressure trace of one cycle.

        ``phi_deg`` covers 0..720 deg of the cycle convention of
        :mod:`.cylinder`; each stroke is sampled at ``n`` crank angles
        (denser in position near the dead centres, where pressure changes fastest).
        """
        phi_deg, p = np.asarray(phi_deg, float), np.asarray(p, float)
        order = np.argsort(phi_deg)
        phi_deg, p = phi_deg[order], p[order]
        tables = {}
        for k, name in enumerate(STROKES):
            ang = np.linspace(180.0 * k, 180.0 * (k + 1), n)
            pk = np.interp(ang, phi_deg, p)
            s = piston_position(np.radians(ang), stroke / 2.0, conrod) / stroke
            if k % 2:  # compression and exhaust run from BDC to TDC
                s, pk = s[::-1], pk[::-1]
            s[0], s[-1] = 0.0, 1.0
            keep = np.concatenate([[True], np.diff(s) > 1e-12])
            tables[name] = (s[keep], pk[keep])
        return cls(tables)

    @classmethod
    def ideal_otto(cls, compression_ratio, p1, p3_over_p2, gamma=1.35, p_exhaust=None, n=80):
        """Air-standard Otto diagram: isentropes, heat added at TDC, blow-down at BDC.

        ``p1`` is the pressure of intake and (unless ``p_exhaust``) exhaust strokes.
        """
        s = (1.0 - np.cos(np.linspace(0.0, np.pi, n))) / 2.0
        s[0], s[-1] = 0.0, 1.0
        v = 1.0 + (compression_ratio - 1.0) * s  # V / Vc
        comp = p1 * (compression_ratio / v) ** gamma
        expa = p3_over_p2 * comp
        pe = p1 if p_exhaust is None else p_exhaust
        return cls({"intake": (s, np.full(n, p1)), "compression": (s, comp),
                    "expansion": (s, expa), "exhaust": (s, np.full(n, pe))})

    def pressure(self, stroke_index, s):
        """Diagram pressure (SX) of stroke 0..3 at relative position ``s``."""
        xs, ys = self.tables[STROKES[stroke_index]]
        return piecewise_linear(s, xs, ys)

    def work(self, bore, stroke, conrod, compression_ratio, n=20001):
        """Indicated work of one cycle, J: the loop integral of p dV (trapezoids)."""
        theta = np.linspace(0.0, CYCLE, n)
        V = cylinder_volume(theta, bore, stroke, conrod, compression_ratio)
        s = piston_position(theta, stroke / 2.0, conrod) / stroke
        k = np.minimum((theta // math.pi).astype(int), 3)
        p = np.array([np.interp(si, *self.tables[STROKES[ki]]) for si, ki in zip(s, k)])
        return float(np.trapezoid(p, V) if hasattr(np, "trapezoid") else np.trapz(p, V))


class DiagramCylinder(PartialCylinder):
    """Cylinder whose pressure is an indicator diagram scaled by the feed factor ``g``.

    Parameters
    ----------
    bore, stroke, conrod, compression_ratio, theta_start, p_crankcase :
        see :class:`.cylinder.PartialCylinder`.
    diagram : IndicatorDiagram
        The diagram, usually at rated power.

    Input ``g`` (1): feed factor; output variable ``p`` (Pa): cylinder pressure.
    """

    def __init__(self, name, *, bore, stroke, conrod, compression_ratio, diagram,
                 theta_start=0.0, p_crankcase=1.0e5):
        super().__init__(name, bore=bore, stroke=stroke, conrod=conrod,
                         compression_ratio=compression_ratio, theta_start=theta_start,
                         p_crankcase=p_crankcase)
        if not isinstance(diagram, IndicatorDiagram):
            raise ModelDefinitionError(f"{name}: diagram must be an IndicatorDiagram, got "
                                       f"{type(diagram).__name__}",
                                       hint="build one with IndicatorDiagram(tables) or "
                                            "IndicatorDiagram.from_trace(...)")
        self.diagram = diagram
        self.g = self.input("g", unit="1", start=1.0, description="feed factor")
        self.p = self.variable("p", start=1e5, unit="Pa", nominal=1e6,
                               description="cylinder pressure")

    def equations(self):
        phi = self.cycle_angle()
        s = piston_position(self.theta, self.stroke / 2.0, self.conrod) / self.stroke
        k = ca.floor(phi / math.pi)  # stroke index 0..3
        d = self.diagram
        p_diag = ca.if_else(k < 1, d.pressure(0, s), ca.if_else(
            k < 2, d.pressure(1, s), ca.if_else(k < 3, d.pressure(2, s), d.pressure(3, s))))
        return self.kinematic_equations(self.p) + [
            self.p == self.g * p_diag,
            # no gas exchange and no wall heat: the diagram holds them
            self.intake.m_flow == 0,
            self.exhaust.m_flow == 0,
            self.intake.h_outflow == self.instream(self.exhaust.h_outflow),
            self.exhaust.h_outflow == self.instream(self.intake.h_outflow),
            self.intake.X_outflow == self.instream(self.exhaust.X_outflow),
            self.exhaust.X_outflow == self.instream(self.intake.X_outflow),
            self.wall.Q_flow == 0,
        ]
