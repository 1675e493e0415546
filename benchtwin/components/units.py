"""Unit strings of declarations, read as physical dimensions.

A unit is written as in Modelica: factors joined by ``.`` (``N.m``), a ``/``
dividing the factor or parenthesized group after it (``J/(kg.K)``,
``m3/s/m2``), exponents as trailing integers (``m3``, ``s-1``) or after ``^``
(``m^3``). Only the dimension is read, never the scale: ``rpm`` is 1/s like
``rad/s``, ``kPa`` is ``Pa``, and angles (``rad``, ``deg``) are dimensionless.

:func:`dimension` returns a :class:`Dimension`, or None for a string it cannot
read (``m3/s/m^gamma``, a unit that depends on a parameter): such a
declaration is left unchecked.
"""

import functools
import re
from fractions import Fraction

#: the SI base dimensions, in the order of a Dimension's exponents
BASE = ("kg", "m", "s", "K", "A", "mol", "cd")


class Dimension(tuple):
    """Exponents of the SI base dimensions (:data:`BASE`). Exponents are floats rounded
    to 1e-9, so that sums of halves and thirds compare exactly (Fractions cost 10x)."""

    def __new__(cls, exponents=()):
        exps = tuple(round(float(e), 9) + 0.0 for e in exponents)  # + 0.0: no -0.0
        return tuple.__new__(cls, exps + (0.0,) * (len(BASE) - len(exps)))

    # sums and differences of rounded exponents stay exact; only powers round again
    def __mul__(self, other):
        return tuple.__new__(Dimension, [a + b for a, b in zip(self, other)])

    def __truediv__(self, other):
        return tuple.__new__(Dimension, [a - b + 0.0 for a, b in zip(self, other)])

    def __pow__(self, k):
        return Dimension([a * k for a in self])

    @property
    def dimensionless(self):
        return not any(self)

    def __repr__(self):
        return f"Dimension({self.text()!r})"

    def text(self):
        """SI base units (``kg.m2/s3``), followed by the named unit it is, if one
        (``kg.m2/s3 (W)``); ``1`` when dimensionless."""
        up = [_power(b, e) for b, e in zip(BASE, self) if e > 0]
        down = [_power(b, -e) for b, e in zip(BASE, self) if e < 0]
        below = ".".join(down) if len(down) < 2 else "(" + ".".join(down) + ")"
        base = (".".join(up) or "1") + ("/" + below if down else "")
        named = _NAMED_BY_DIMENSION.get(self)
        return f"{base} ({named})" if named and named != base else base


def _power(base, e):
    if e == 1:
        return base
    if e == int(e):
        return f"{base}{int(e)}"
    return f"{base}^({Fraction(e).limit_denominator(1000)})"


def _dim(**exps):
    return Dimension(exps.get(b, 0) for b in BASE)


DIMENSIONLESS = Dimension()
_N = _dim(kg=1, m=1, s=-2)
_J = _N * _dim(m=1)
_W = _J / _dim(s=1)
_PA = _N / _dim(m=2)
_V = _W / _dim(A=1)
#: unit symbols by the dimension they stand for (scale not read)
ATOMS = {
    "1": DIMENSIONLESS, "rad": DIMENSIONLESS, "deg": DIMENSIONLESS, "sr": DIMENSIONLESS,
    "rev": DIMENSIONLESS, "%": DIMENSIONLESS,
    "kg": _dim(kg=1), "g": _dim(kg=1), "t": _dim(kg=1),
    "m": _dim(m=1), "s": _dim(s=1), "min": _dim(s=1), "h": _dim(s=1),
    "K": _dim(K=1), "degC": _dim(K=1), "A": _dim(A=1), "mol": _dim(mol=1),
    "cd": _dim(cd=1),
    "N": _N, "J": _J, "Wh": _J, "W": _W, "Pa": _PA, "bar": _PA, "V": _V,
    "Ohm": _V / _dim(A=1), "ohm": _V / _dim(A=1), "C": _dim(A=1, s=1),
    "S": _dim(A=1) / _V, "F": _dim(A=1, s=1) / _V, "H": _V * _dim(s=1) / _dim(A=1),
    "Wb": _V * _dim(s=1),
    "Hz": _dim(s=-1), "rpm": _dim(s=-1), "L": _dim(m=3), "l": _dim(m=3),
}
#: SI prefixes accepted before an atom (kPa, mm, kW, um)
PREFIXES = ("k", "M", "G", "m", "u", "µ", "c", "d", "n", "h")
_NAMED_BY_DIMENSION = {_N: "N", _J: "J", _W: "W", _PA: "Pa", _V: "V"}

_TOKEN = re.compile(r"\s*(?:(?P<group>[()])|(?P<op>[./*])|"
                    r"(?P<atom>[A-Za-zµ%]+|1)(?:\^?(?P<exp>[-+]?\d+))?)")


@functools.lru_cache(maxsize=4096)
def dimension(unit):
    """The :class:`Dimension` of the unit string ``unit``, or None if it cannot be read.

    ``""`` and ``"1"`` are dimensionless.
    """
    if unit is None:
        return None
    text = str(unit).strip()
    if not text:
        return DIMENSIONLESS
    try:
        dim, rest = _expression(text, 0)
    except ValueError:
        return None
    return dim if rest == len(text) else None


def _expression(text, pos):
    """Read factors from ``pos`` to the end or a ``)``; returns (dimension, position)."""
    dim, divide, expect, after_op = DIMENSIONLESS, False, True, False
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m:
            raise ValueError(text)
        if m.group("group") == ")":
            break
        pos = m.end()
        if m.group("op"):
            if expect:
                raise ValueError(text)
            divide, expect, after_op = m.group("op") == "/", True, True
            continue
        if not expect:
            raise ValueError(text)
        if m.group("group") == "(":
            factor, pos = _expression(text, pos)
            if pos >= len(text) or text[pos] != ")":
                raise ValueError(text)
            pos += 1
        else:
            factor = _atom(m.group("atom")) ** int(m.group("exp") or 1)
        dim = dim / factor if divide else dim * factor
        divide, expect, after_op = False, False, False
    if after_op:
        raise ValueError(text)
    return dim, pos


def _atom(name):
    if name in ATOMS:
        return ATOMS[name]
    for prefix in PREFIXES:
        if name.startswith(prefix) and name[len(prefix):] in ATOMS and name[len(prefix):] != "1":
            return ATOMS[name[len(prefix):]]
    raise ValueError(name)
