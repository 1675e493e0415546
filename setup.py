"""Package discovery only (metadata lives in pyproject.toml).

The top-level ``examples/`` folder installs as ``benchtwin.examples`` so that
``benchtwin simulate cooling_loop`` finds the bundled examples after any install.
"""

from setuptools import find_packages, setup

setup(
    packages=find_packages(include=["benchtwin", "benchtwin.*"]) + ["benchtwin.examples"],
    package_dir={"benchtwin.examples": "examples"},
)
