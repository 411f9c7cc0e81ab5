"""Fixtures shared by the tests: the shipped normal model and the default reference (loaded once)."""

from __future__ import annotations

import re
from pathlib import Path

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


@pytest.fixture(scope="session")
def short_walk_dir(tmp_path_factory):
    """A 3-cycle normal walk written by ``simulate`` (for the exporters' tests)."""
    from amputee_gait.cli import main

    out = tmp_path_factory.mktemp("short_walk")
    assert main(["simulate", "--out", str(out), "--cycles", "3", "--quiet"]) == 0
    return out


@pytest.fixture(scope="session")
def readme_summary_fields() -> list[str]:
    """The fields the README promises in every walk's summary (its "**Summaries** give ..." sentence)."""
    text = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    sentence = re.search(r"\*\*Summaries\*\* give (.*?)\.\n", text, re.DOTALL).group(1)
    fields = re.findall(r"`(\w+)`", sentence)
    assert len(fields) >= 8, sentence
    return fields
