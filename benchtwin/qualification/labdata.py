"""Laboratory wear-test tables: reading (pandas, CSV) and checking.

One row per test on a ball-on-plane rig (four-ball or HFRR-like).  Columns,
SI except the fuel-chemistry units of the qualification standards:

=======================  ====================  ==========================================
column                   unit                  meaning
=======================  ====================  ==========================================
``load_N``               N (> 0)               normal load on the worn ball
``speed_m_s``            m/s (> 0)             mean sliding speed
``duration_s``           s (> 0)               duration of the test
``temperature_K``        K (> 0)               fuel temperature
``acidity_mgKOH_100ml``  mg KOH/100 cm^3       fuel acidity A (GOST 5985)
``sulfur_pct``           mass % (0..100)       fuel sulfur content S
``ball_diameter_m``      m (> 0)               diameter of the ball
``d_max_m``              m (> 0)               largest scar diameter as measured
``d_min_m``              m (> 0, <= d_max)     smallest scar diameter as measured
``tilt_deg``             deg (0, 90], optional  ball axis to contact plane (90 if absent)
``viscosity_Pa_s``       Pa.s (> 0), optional  fuel viscosity at the test temperature
=======================  ====================  ==========================================

Without ``viscosity_Pa_s`` the viscosity comes from the fuel's viscosity law
(a :class:`~benchtwin.library.tribology.ModifiedAndrade`) at ``temperature_K``.
Errors name the quantity and the row, or the file and line for a CSV file.
"""

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import DataFileError, InputError
from ..library.tribology import Materials, Scar, scar_from_diameters
from ..library.tribology._checks import Where, check

#: column -> (quantity, unit, lower bound, lower bound open, upper bound)
COLUMNS = {
    "load_N": ("load", "N", 0.0, True, None),
    "speed_m_s": ("sliding speed", "m/s", 0.0, True, None),
    "duration_s": ("duration", "s", 0.0, True, None),
    "temperature_K": ("temperature", "K", 0.0, True, None),
    "acidity_mgKOH_100ml": ("acidity", "mg KOH/100 cm^3", 0.0, False, None),
    "sulfur_pct": ("sulfur content", "mass %", 0.0, False, 100.0),
    "ball_diameter_m": ("ball diameter", "m", 0.0, True, None),
    "d_max_m": ("largest scar diameter", "m", 0.0, True, None),
    "d_min_m": ("smallest scar diameter", "m", 0.0, True, None),
}
OPTIONAL = {
    "tilt_deg": ("tilt of the ball axis", "deg", 0.0, True, 90.0),
    "viscosity_Pa_s": ("viscosity", "Pa.s", 0.0, True, None),
}


def read_lab_table(path):
    """Read a lab table from a CSV file; the index holds each row's line number.

    Blank lines and lines starting with ``#`` are skipped.  ``df.attrs["source"]``
    keeps the path, so later checks name file and line.

    Raises
    ------
    DataFileError
        Missing file, malformed CSV, missing column, or a cell that is not a
        number (with file and line).
    """
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except OSError as exc:
        raise DataFileError(f"cannot read the lab table: {exc.strerror}", path=str(path),
                            hint="check the path of the CSV file") from exc
    numbered = [i + 1 for i, s in enumerate(lines) if s.strip() and not s.lstrip().startswith("#")]
    if not numbered:
        raise DataFileError("the lab table is empty", path=str(path),
                            hint=f"first line: the column names {', '.join(COLUMNS)}")
    try:
        df = pd.read_csv(path, comment="#", skip_blank_lines=True)
    except pd.errors.ParserError as exc:
        m = re.search(r"line (\d+)", str(exc))
        raise DataFileError(f"malformed CSV: {exc}", path=str(path),
                            line=int(m.group(1)) if m else None,
                            hint="every row needs as many comma-separated fields as the header") from exc
    header_line, data_lines = numbered[0], numbered[1:]
    if len(data_lines) == len(df):
        df.index = pd.Index(data_lines, name="line")
    missing = [c for c in COLUMNS if c not in df.columns]
    if missing:
        raise DataFileError(f"missing column(s) {', '.join(missing)}", path=str(path),
                            line=header_line, hint="the header must name the columns "
                            + ", ".join(COLUMNS) + " (optional: " + ", ".join(OPTIONAL) + ")")
    for col in [c for c in df.columns if c in COLUMNS or c in OPTIONAL]:
        num = pd.to_numeric(df[col], errors="coerce")
        bad = num.isna() & df[col].notna()
        if bad.any():
            row = bad.idxmax()
            raise DataFileError(f"column {col}: {df[col][row]!r} is not a number", path=str(path),
                                line=row if df.index.name == "line" else None,
                                hint="write plain numbers in SI units (e.g. 4.1e-4 for 410 um)")
        df[col] = num
    df.attrs["source"] = str(path)
    return df


def _where(table):
    labels = tuple(table.index.tolist())
    path = table.attrs.get("source") if table.index.name == "line" else None
    return Where(labels=labels, path=path)


@dataclass(frozen=True)
class LabData:
    """A checked lab table with the quantities the criterion needs, one array entry per row.

    Build with :meth:`from_table`.  ``log_base = ln(rho V v / (f_dry N t))`` and
    ``sommerfeld0 = mu v / (H h)`` do not depend on the fitted factors, so the
    criterion for factors ``x`` is ``log_base + ln(1 + k_So sommerfeld0 exp(k_A A + k_S S))``.
    """

    load: np.ndarray
    speed: np.ndarray
    duration: np.ndarray
    temperature: np.ndarray
    acidity: np.ndarray
    sulfur: np.ndarray
    viscosity: np.ndarray
    ball_diameter: np.ndarray
    scar: Scar
    materials: Materials
    where: Where
    log_base: np.ndarray
    sommerfeld0: np.ndarray

    @classmethod
    def from_table(cls, table, materials, viscosity=None):
        """Check a table (see module docstring) and derive scar depth and volume per row.

        Parameters
        ----------
        table : pandas.DataFrame
            One row per test; from :func:`read_lab_table` errors name file and line.
        materials : Materials
        viscosity : callable, optional
            ``viscosity(T_K) -> Pa.s``, used when the table has no ``viscosity_Pa_s``.
        """
        if not isinstance(table, pd.DataFrame):
            raise InputError(f"the lab table must be a pandas DataFrame, got {type(table).__name__}",
                             hint="read CSV files with read_lab_table(path)")
        if len(table) == 0:
            raise InputError("the lab table has no rows")
        missing = [c for c in COLUMNS if c not in table.columns]
        if missing:
            raise InputError(f"the lab table lacks column(s) {', '.join(missing)}",
                             hint="columns: " + ", ".join(COLUMNS))
        where = _where(table)
        col = {}
        for name, (q, unit, lo, lo_open, hi) in {**COLUMNS, **OPTIONAL}.items():
            if name in table.columns:
                col[name] = check(f"{name} ({q})", pd.to_numeric(table[name], errors="coerce"),
                                  unit=unit, lo=lo, lo_open=lo_open, hi=hi, where=where)
        tilt = np.radians(col.get("tilt_deg", np.full(len(table), 90.0)))
        if "viscosity_Pa_s" in col:
            mu = col["viscosity_Pa_s"]
        elif viscosity is None:
            raise InputError("no viscosity: the table has no viscosity_Pa_s column and no "
                             "viscosity law was given", hint="pass viscosity=ModifiedAndrade(...)")
        else:
            mu = np.asarray(viscosity(col["temperature_K"]), dtype=float)
            check("viscosity from the viscosity law", mu, unit="Pa.s", lo=0.0, lo_open=True,
                  where=where)
        scar = scar_from_diameters(col["ball_diameter_m"], col["d_max_m"], col["d_min_m"], tilt,
                                   where=where)
        m = materials
        log_base = np.log(m.density * scar.volume * col["speed_m_s"]
                          / (m.f_dry * col["load_N"] * col["duration_s"]))
        So0 = mu * col["speed_m_s"] / (m.hardness * scar.depth)
        return cls(load=col["load_N"], speed=col["speed_m_s"], duration=col["duration_s"],
                   temperature=col["temperature_K"], acidity=col["acidity_mgKOH_100ml"],
                   sulfur=col["sulfur_pct"], viscosity=mu, ball_diameter=col["ball_diameter_m"],
                   scar=scar, materials=materials, where=where, log_base=log_base,
                   sommerfeld0=So0)

    def __len__(self):
        return len(self.load)

    def subset(self, rows):
        """The data of the rows at positions ``rows`` (repeats allowed, for the bootstrap)."""
        rows = np.asarray(rows, dtype=int)
        take = {k: getattr(self, k)[rows] for k in
                ("load", "speed", "duration", "temperature", "acidity", "sulfur", "viscosity",
                 "ball_diameter", "log_base", "sommerfeld0")}
        scar = Scar(**{k: getattr(self.scar, k)[rows] for k in Scar.__dataclass_fields__})
        labels = tuple(self.where.labels[i] for i in rows) if self.where.labels else ()
        return LabData(scar=scar, materials=self.materials,
                       where=Where(labels=labels, path=self.where.path), **take)

    def film_term(self, x):
        """``u = k_So So`` per row for factor vector ``x = (log10_k_So, k_A, k_S)``."""
        return np.exp(np.log(10.0) * x[0] + np.log(self.sommerfeld0) + x[1] * self.acidity
                      + x[2] * self.sulfur)

    def log_criterion(self, x):
        """``ln Vw`` per row for factor vector ``x``."""
        return self.log_base + np.log1p(self.film_term(x))
