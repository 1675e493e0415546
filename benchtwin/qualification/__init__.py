"""Virtual qualification of a fuel's anti-wear properties (method paper, sec. 1.3).

Workflow: read a lab table (:mod:`.labdata`), choose the criterion factors that
make the criterion an invariant (:mod:`.parametrize`), predict wear against
time at lab or service conditions (:mod:`.predict`), and set the qualification
norm -- the duration to a wear-depth limit with its uncertainty (:mod:`.norms`).
"""

from .labdata import COLUMNS, OPTIONAL, LabData, read_lab_table  # noqa: F401
from .parametrize import (Fit, bootstrap, compare_fits, criterion_statistics,  # noqa: F401
                          fit_gradient, fit_random_search, noise_floor)
from .norms import DurationNorm, duration_to_depth, qualification_norm  # noqa: F401
from .predict import Conditions, depth_gradient, forecast, solve_depth  # noqa: F401

__all__ = ["COLUMNS", "OPTIONAL", "LabData", "read_lab_table", "Fit", "criterion_statistics",
           "fit_random_search", "fit_gradient", "compare_fits", "noise_floor", "bootstrap",
           "Conditions", "solve_depth", "depth_gradient", "forecast", "DurationNorm",
           "duration_to_depth", "qualification_norm"]
