"""Transient studies at scale: sweeps, designs of experiments, Monte Carlo."""

from .cases import grid, latin_hypercube, random_draws, table  # noqa: F401
from .plots import scatter, sensitivity_ranking, sweep  # noqa: F401
from .store import CaseStore  # noqa: F401
from .study import ScaledInputs, Study, StudySpec  # noqa: F401
