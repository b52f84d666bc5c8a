"""The package list, computed: every package under src/ (a new model package needs no entry) and generated/.

Everything else is in pyproject.toml.
"""

from setuptools import find_packages, setup

setup(packages=find_packages("src") + ["semifoot_gen.generated"])
