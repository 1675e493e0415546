"""Dynamic viscosity of a lubricating fuel against temperature: modified Andrade law.

Andrade's law is ``mu = exp(a + b / T)`` (Andrade 1930).  The modified law
adopted here adds a temperature shift ``c`` (the Vogel form, also written
``log10 mu = A + B / (T - C)``):

    ln mu(T) = a + b / (T - c),        T > c,

with ``mu`` in Pa.s, ``T`` and ``c`` in K, ``b`` in K.  ``c = 0`` gives back
Andrade's law.  The method paper names the law without giving its form; this
three-constant form is the one fitted to fuels and oils in the chemmotology
literature, and three viscosities at three temperatures fix it in closed form
(:meth:`ModifiedAndrade.from_points`).

References
----------
E. N. da C. Andrade, "The viscosity of liquids", Nature 125 (1930) 309-310,
https://doi.org/10.1038/125309b0
H. Vogel, "Das Temperaturabhaengigkeitsgesetz der Viskositaet von
Fluessigkeiten", Physikalische Zeitschrift 22 (1921) 645-646.
"""

from dataclasses import dataclass

import numpy as np

from ._checks import check
from ...errors import InputError


@dataclass(frozen=True)
class ModifiedAndrade:
    """Viscosity law ``mu(T) = exp(a + b / (T - c))``.

    Parameters
    ----------
    a : float
        Log-viscosity at infinite temperature, ln(Pa.s).
    b : float
        Activation temperature, K (> 0: viscosity falls with temperature).
    c : float
        Temperature shift, K (0 for Andrade's law); the law holds for T > c.

    Examples
    --------
    Water, Vogel constants 2.414e-5 Pa.s, 247.8 K (base 10) and 140 K:

    >>> law = ModifiedAndrade.from_vogel10(A=2.414e-5, B=247.8, C=140.0)
    >>> round(float(law.viscosity(293.15)) * 1e3, 3)  # mPa.s at 20 C
    1.002
    """

    a: float
    b: float
    c: float = 0.0

    def __post_init__(self):
        check("Andrade constant a", self.a, unit="ln(Pa.s)")
        check("Andrade constant b", self.b, unit="K", lo=0.0, lo_open=True,
              hint="b must be positive so that viscosity falls as temperature rises")
        check("Andrade shift c", self.c, unit="K", lo=0.0)

    @classmethod
    def from_vogel10(cls, *, A, B, C):
        """The law from base-10 Vogel constants ``mu = A 10^(B / (T - C))`` (Pa.s, K, K)."""
        check("Vogel factor A", A, unit="Pa.s", lo=0.0, lo_open=True)
        return cls(a=float(np.log(A)), b=float(B * np.log(10.0)), c=float(C))

    @classmethod
    def from_points(cls, T, mu):
        """Fit through two (Andrade, ``c = 0``) or three (modified law) points exactly.

        Parameters
        ----------
        T : sequence of float
            Temperatures, K, strictly increasing.
        mu : sequence of float
            Dynamic viscosities at ``T``, Pa.s, strictly decreasing.

        Notes
        -----
        With ``y_i = ln mu_i``, ``r = (y1 - y2) / (y2 - y3)`` and
        ``q = r (T3 - T2) / (T2 - T1) = (T3 - c) / (T1 - c)``, the shift is
        ``c = (q T1 - T3) / (q - 1)``; then ``b = (y1 - y2) (T1 - c)(T2 - c) / (T2 - T1)``
        and ``a = y1 - b / (T1 - c)``.
        """
        T = check("temperature", T, unit="K", lo=0.0, lo_open=True).ravel()
        mu = check("viscosity", mu, unit="Pa.s", lo=0.0, lo_open=True).ravel()
        if T.size not in (2, 3) or mu.size != T.size:
            raise InputError(f"from_points needs 2 or 3 (T, mu) pairs, got {T.size} and {mu.size}",
                             hint="give two points for Andrade's law, three for the modified law")
        if np.any(np.diff(T) <= 0) or np.any(np.diff(mu) >= 0):
            raise InputError("temperatures must increase and viscosities decrease point to point",
                             hint="sort the points by temperature; check the viscosity units")
        y = np.log(mu)
        if T.size == 2:
            b = (y[0] - y[1]) / (1.0 / T[0] - 1.0 / T[1])
            return cls(a=float(y[0] - b / T[0]), b=float(b), c=0.0)
        r = (y[0] - y[1]) / (y[1] - y[2])
        q = r * (T[2] - T[1]) / (T[1] - T[0])
        if abs(q - 1.0) < 1e-12:
            raise InputError("the three points lie on a straight line in T, no finite shift c")
        c = (q * T[0] - T[2]) / (q - 1.0)
        if not 0.0 <= c < T[0]:
            raise InputError(f"the three points give a shift c = {c:g} K outside [0, {T[0]:g}) K",
                             hint="the points are not convex in 1/T as the law needs; "
                                  "use two points (Andrade's law) or check the data")
        b = (y[0] - y[1]) * (T[0] - c) * (T[1] - c) / (T[1] - T[0])
        return cls(a=float(y[0] - b / (T[0] - c)), b=float(b), c=float(c))

    def viscosity(self, T):
        """Dynamic viscosity at temperature ``T`` (K, > c), Pa.s."""
        T = check("temperature", T, unit="K", lo=self.c, lo_open=True,
                  hint=f"the modified Andrade law holds above its shift c = {self.c:g} K")
        return np.exp(self.a + self.b / (T - self.c))

    __call__ = viscosity
