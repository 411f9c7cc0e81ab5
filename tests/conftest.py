"""Fixtures shared by the tests: the shipped normal model and the default reference (loaded once)."""

from __future__ import annotations

import pytest

from amputee_gait.model import load_model
from amputee_gait.reference import load_reference


@pytest.fixture(scope="session")
def gm():
    """The shipped normal biped (75 kg, 1.80 m)."""
    return load_model("normal")


@pytest.fixture(scope="session")
def ref():
    """Winter (1991) natural cadence, the default reference."""
    return load_reference()


@pytest.fixture(scope="session")
def short_walk_dir(tmp_path_factory):
    """A 3-cycle normal walk written by ``simulate`` (for the exporters' tests)."""
    from amputee_gait.cli import main

    out = tmp_path_factory.mktemp("short_walk")
    assert main(["simulate", "--out", str(out), "--cycles", "3", "--quiet"]) == 0
    return out
