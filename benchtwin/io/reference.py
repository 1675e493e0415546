"""Reference trajectories of the shared benchmarks (``../shared/benchmarks``)."""

import os
from pathlib import Path

from ..errors import DataFileError
from .csvfiles import csv_dialect


def shared_dir():
    """Folder of the reference CSVs: ``$BENCHTWIN_SHARED`` (the folder or its
    ``benchmarks/``), else ``shared/benchmarks`` beside this repository."""
    env = os.environ.get("BENCHTWIN_SHARED")
    if env:
        p = Path(env)
        return p / "benchmarks" if (p / "benchmarks").is_dir() else p
    return Path(__file__).resolve().parents[3] / "shared" / "benchmarks"


def read_reference(path, required):
    """A reference or measured run as a DataFrame; names the file when it is missing
    or lacks any of the ``required`` columns. Comma, semicolon or tab separated, with
    a decimal comma after a semicolon or tab (:func:`.csvfiles.csv_dialect`)."""
    import pandas as pd
    path = Path(path)
    if not path.is_file():
        raise DataFileError("reference CSV not found", path=str(path),
                            hint="set BENCHTWIN_SHARED to the folder holding benchmarks/")
    sep, decimal = csv_dialect(path)
    df = pd.read_csv(path, sep=sep, decimal=decimal)
    missing = [c for c in required if c not in df.columns]
    if missing:
        raise DataFileError(f"missing columns {missing}", path=str(path), line=1,
                            hint=f"the header must hold {', '.join(required)}")
    return df
