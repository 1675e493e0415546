"""The benchmark ladder (``benchmarks/ladder.py``) for the tests that build it."""

import os
import sys

_BENCHMARKS = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "benchmarks")

sys.path.insert(0, _BENCHMARKS)
try:
    import ladder  # noqa: E402, F401 - re-exported
finally:
    sys.path.remove(_BENCHMARKS)
