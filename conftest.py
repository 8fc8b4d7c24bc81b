"""pytest configuration: headless plotting and the doctest namespace."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def _doctest_namespace(doctest_namespace):
    import windctl
    doctest_namespace.update(windctl=windctl, np=np)
