"""Fixtures shared by the tests: the shipped normal model and the default reference (loaded once)."""

from __future__ import annotations

import pytest

from amputee_gait.gait.reference import load_reference
from amputee_gait.model.gait_model import load_model


@pytest.fixture(scope="session")
def gm():
    """The shipped normal biped (75 kg, 1.80 m)."""
    return load_model("normal")


@pytest.fixture(scope="session")
def ref():
    """Winter (1991) natural cadence, the default reference."""
    return load_reference()
