"""Fixtures shared by the pytest modules that drive the FMU through fmpy's low-level API."""

import pytest

from fmi_helpers import Fmu, fmu_path


@pytest.fixture(scope="module")
def fmu():
    """The FMU, extracted once per module (test_sweep.py overrides it with the bare path)."""
    f = Fmu(fmu_path())
    yield f
    f.cleanup()
