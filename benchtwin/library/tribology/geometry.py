"""Wear-scar geometry: a ball on a plane (four-ball, HFRR) and a plunger on its bushing.

Ball on a plane
---------------
The worn ball is taken as a sphere of radius ``R = D / 2`` cut by the plane of
the contact: the removed cap has depth ``h`` (the gap of the contact, which the
method paper sets equal to the wear depth), chord (scar width) ``d`` and volume

    h = R - sqrt(R^2 - d^2 / 4),      d = 2 sqrt(h (2 R - h)),
    V = pi h^2 (3 R - h) / 3          (-> pi d^4 / (64 R) for d << D).

Scar diameters and tilt.  The paper finds the volume and the scar width "from
the largest and smallest diameters of the scar and the tilt of the ball's axis
to the contact plane".  Adopted reading: the scar is measured along the axis of
the ball holder, which makes the angle ``alpha`` with the contact plane
(``alpha = 90 deg``: the scar is seen face on).  The direction in the tilt
plane is foreshortened by ``sin(alpha)``, so the true axes of the scar are

    d_1 = d_max,      d_2 = d_min / sin(alpha),

and the scar width is the diameter of the circle of the same area,
``d = sqrt(d_1 d_2)`` (an elongated scar is replaced by the cap of equal
area; for ``alpha = 90 deg`` and a round scar everything reduces to the cap).

Plunger on its bushing
----------------------
A plunger of diameter ``D`` pressed sideways on its bushing wears a flat strip
along a contact length ``L``: a cylinder cut by a plane, with strip width
``b = 2 sqrt(h (2 R - h))``, volume ``V = L (R^2 acos(1 - h / R) - (R - h) b / 2)``
(circular segment times length) and gap ``c_0 + h`` (radial clearance plus
wear).

Both geometries expose the same methods (``width``, ``depth``, ``volume``,
``contact_area``, ``gap``, ``max_depth``), which is all the criterion needs.

References
----------
ASTM D6079 (HFRR) and ASTM D4172 / GOST 9490 (four-ball) for the scar
measurement; the cap and segment volumes are elementary geometry (e.g.
Bronshtein & Semendyayev, Handbook of Mathematics, sec. 3.3).
"""

from dataclasses import dataclass

import numpy as np

from ._checks import check, fail


@dataclass(frozen=True)
class Scar:
    """Ball scar reconstructed from its measured diameters (SI units, arrays per row)."""

    d_1: np.ndarray       #: scar axis across the tilt plane, m
    d_2: np.ndarray       #: scar axis in the tilt plane, corrected for the tilt, m
    width: np.ndarray     #: equal-area scar width (diameter), m
    depth: np.ndarray     #: wear depth = gap, m
    volume: np.ndarray    #: worn volume, m^3
    area: np.ndarray      #: scar area, m^2


class BallOnPlane:
    """Ball of diameter ``D`` (m) worn flat against a plane.

    Examples
    --------
    >>> ball = BallOnPlane(6e-3)
    >>> h = ball.depth(400e-6)
    >>> round(float(h) * 1e6, 4), round(float(ball.width(h)) * 1e6, 6)
    (6.6741, 400.0)
    """

    def __init__(self, D):
        self.D = float(check("ball diameter", D, unit="m", lo=0.0, lo_open=True))
        self.R = self.D / 2.0
        self.max_depth = self.R

    def depth(self, width, where=None):
        """Wear depth (= gap) of a scar of width ``width`` (m, 0 <= width <= D), m."""
        d = check("scar width", width, unit="m", lo=0.0, hi=self.D, where=where,
                  hint=f"a scar cannot be wider than the ball (D = {self.D:g} m); "
                       "check the units of the scar diameters (m) and of the ball")
        return self.R - np.sqrt(self.R ** 2 - d ** 2 / 4.0)

    def width(self, depth):
        """Scar width of a cap of depth ``depth`` (0..R), m."""
        h = check("wear depth", depth, unit="m", lo=0.0, hi=self.R)
        return 2.0 * np.sqrt(h * (2.0 * self.R - h))

    def volume(self, depth):
        """Worn volume ``pi h^2 (3R - h) / 3`` of a cap of depth ``depth``, m^3."""
        h = check("wear depth", depth, unit="m", lo=0.0, hi=self.R)
        return np.pi * h ** 2 * (3.0 * self.R - h) / 3.0

    def contact_area(self, depth):
        """Scar area ``pi d^2 / 4``, m^2."""
        return np.pi * self.width(depth) ** 2 / 4.0

    def gap(self, depth):
        """Gap of the contact: the wear depth itself (method paper), m."""
        return np.asarray(depth, dtype=float)


class CylinderOnPlane:
    """Plunger of diameter ``D`` (m) wearing a strip along ``length`` (m) of its bushing.

    ``clearance`` (m, >= 0) is the radial clearance of the pair, added to the
    wear depth in the gap.

    Examples
    --------
    >>> p = CylinderOnPlane(8e-3, length=10e-3, clearance=2e-6)
    >>> h = 1e-6; b = float(p.width(h))
    >>> abs(float(p.volume(h)) / (2 / 3 * b * h * 10e-3) - 1) < 1e-3  # parabolic segment
    True
    """

    def __init__(self, D, *, length, clearance):
        self.D = float(check("plunger diameter", D, unit="m", lo=0.0, lo_open=True))
        self.L = float(check("contact length", length, unit="m", lo=0.0, lo_open=True))
        self.c0 = float(check("radial clearance", clearance, unit="m", lo=0.0))
        self.R = self.D / 2.0
        self.max_depth = self.R

    def depth(self, width, where=None):
        """Wear depth of a strip of width ``width`` (0..D), m."""
        b = check("strip width", width, unit="m", lo=0.0, hi=self.D, where=where)
        return self.R - np.sqrt(self.R ** 2 - b ** 2 / 4.0)

    def width(self, depth):
        """Strip width ``2 sqrt(h (2R - h))``, m."""
        h = check("wear depth", depth, unit="m", lo=0.0, hi=self.R)
        return 2.0 * np.sqrt(h * (2.0 * self.R - h))

    def volume(self, depth):
        """Worn volume: circular segment of depth ``depth`` times the contact length, m^3."""
        h = check("wear depth", depth, unit="m", lo=0.0, hi=self.R)
        # segment area R^2 (x - sin x) / 2 with x = 4 asin(sqrt(h / 2R)) the full angle;
        # x - sin x by its series for small x, where the difference would cancel
        x = 4.0 * np.arcsin(np.sqrt(h / (2.0 * self.R)))
        x2 = x * x
        series = x * x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0)))
        return self.L * self.R ** 2 / 2.0 * np.where(x < 0.1, series, x - np.sin(x))

    def contact_area(self, depth):
        """Strip area ``b L``, m^2."""
        return self.width(depth) * self.L

    def gap(self, depth):
        """Radial clearance plus wear depth, m."""
        return self.c0 + np.asarray(depth, dtype=float)


def scar_from_diameters(D, d_max, d_min, tilt=np.pi / 2, where=None):
    """Reconstruct a ball's scar from its largest and smallest diameters and the tilt.

    Parameters
    ----------
    D : float or array
        Ball diameter, m.
    d_max, d_min : float or array
        Largest and smallest scar diameters as measured, m (0 < d_min <= d_max).
    tilt : float or array
        Angle between the ball's axis (the viewing direction) and the contact
        plane, rad, in (0, pi/2]; pi/2 means the scar is seen face on.
    where : Where, optional
        Row labels for error messages.

    Returns
    -------
    Scar

    Raises
    ------
    InputError, DataFileError
        NaN or non-positive diameters, ``d_min > d_max``, a tilt outside
        (0, 90] deg, or a scar larger than the ball.

    Examples
    --------
    >>> s = scar_from_diameters(6e-3, 420e-6, 380e-6 * np.sin(np.radians(60)), np.radians(60))
    >>> round(float(s.width) * 1e6, 3)  # sqrt(420 * 380) um
    399.5
    """
    D = check("ball diameter", D, unit="m", lo=0.0, lo_open=True, where=where)
    d1 = check("largest scar diameter d_max", d_max, unit="m", lo=0.0, lo_open=True, where=where)
    dm = check("smallest scar diameter d_min", d_min, unit="m", lo=0.0, lo_open=True, where=where)
    a = check("tilt of the ball axis", tilt, unit="rad", lo=0.0, hi=np.pi / 2 * (1 + 1e-12),
              lo_open=True, where=where, hint="give the tilt in (0, 90] deg")
    D, d1, dm, a = np.broadcast_arrays(D, d1, dm, a)
    swapped = np.flatnonzero(np.ravel(dm > d1))
    if swapped.size:
        i = swapped[0]
        fail(f"smallest scar diameter d_min = {np.ravel(dm)[i]:g} m exceeds the largest "
             f"d_max = {np.ravel(d1)[i]:g} m", i, where=where, size=d1.size, quantity="d_min",
             hint="d_max is the largest scar diameter: swap the two values")
    d2 = dm / np.sin(a)
    for name, d in (("largest scar diameter d_max", d1),
                    ("scar diameter d_min / sin(tilt)", d2)):
        big = np.flatnonzero(np.ravel(d > D))
        if big.size:
            i = big[0]
            fail(f"{name} = {np.ravel(d)[i]:g} m is larger than the ball "
                 f"(diameter {np.ravel(D)[i]:g} m)", i, where=where, size=d.size,
                 quantity=name, hint="check the units (m) of the scar and ball diameters, "
                 "and the tilt (deg in tables, rad in scar_from_diameters)")
    width = np.sqrt(d1 * d2)
    R = D / 2.0
    h = R - np.sqrt(R ** 2 - width ** 2 / 4.0)
    return Scar(d_1=d1, d_2=d2, width=width, depth=h, volume=np.pi * h ** 2 * (3.0 * R - h) / 3.0,
                area=np.pi * width ** 2 / 4.0)


def four_ball_contact(load, speed_rpm, D=12.7e-3):
    """Normal force on each lower ball and sliding speed of a four-ball test.

    The three lower balls touch the upper one along lines at ``theta`` from the
    vertical with ``sin(theta) = 1 / sqrt(3)`` (tetrahedral packing), so each
    carries ``W / (3 cos(theta))`` and slides at ``omega R sin(theta)``.

    Parameters
    ----------
    load : float, axial load W, N (> 0)
    speed_rpm : float, spindle speed, 1/min (> 0)
    D : float, ball diameter, m (12.7 mm standard)

    Returns
    -------
    (force_N, speed_m_s) : tuple of float

    Examples
    --------
    >>> N, v = four_ball_contact(392.0, 1200.0)
    >>> round(N, 1), round(v, 3)  # ASTM D4172: 0.46 m/s at 1200 rpm
    (160.0, 0.461)
    """
    W = float(check("four-ball load", load, unit="N", lo=0.0, lo_open=True))
    n = float(check("spindle speed", speed_rpm, unit="1/min", lo=0.0, lo_open=True))
    R = float(check("ball diameter", D, unit="m", lo=0.0, lo_open=True)) / 2.0
    sin_t = 1.0 / np.sqrt(3.0)
    cos_t = np.sqrt(2.0 / 3.0)
    return float(W / (3.0 * cos_t)), float(2.0 * np.pi * n / 60.0 * R * sin_t)
