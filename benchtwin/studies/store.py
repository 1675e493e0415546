"""Case-by-case, atomic storage of study results in a directory of Parquet files.

Each finished case is one file ``case_000012.parquet`` (its parameters,
metrics, status and error), plus ``signals_000012.parquet`` when signals
are kept. A file is written under a temporary name and renamed into place,
so an interrupted study leaves only whole files, and a rerun skips every
case already on disk.
"""

import os
from pathlib import Path

import pandas as pd


class CaseStore:
    """A directory of per-case result files."""

    def __init__(self, directory):
        self.dir = Path(directory)
        self.dir.mkdir(parents=True, exist_ok=True)

    def _path(self, kind, case):
        return self.dir / f"{kind}_{int(case):06d}.parquet"

    def done(self):
        """Case ids with a result file."""
        return {int(p.stem.split("_")[1]) for p in self.dir.glob("case_*.parquet")}

    def write(self, record, values):
        """Write one case's record atomically (signals first, then the case file)."""
        case = record["case"]
        signals = record.pop("signals", None)
        if signals is not None:
            self._atomic(pd.DataFrame(signals), self._path("signals", case))
        row = {"case": case, **values, **record}
        self._atomic(pd.DataFrame([row]).set_index("case"), self._path("case", case))

    @staticmethod
    def _atomic(df, path):
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        df.to_parquet(tmp)
        os.replace(tmp, path)

    def table(self):
        """All finished cases as one DataFrame indexed by case id."""
        files = sorted(self.dir.glob("case_*.parquet"))
        if not files:
            return pd.DataFrame()
        return pd.concat([pd.read_parquet(f) for f in files]).sort_index()

    def signals(self, case):
        """The kept signals of one case (time_s and one column per signal)."""
        return pd.read_parquet(self._path("signals", case))
