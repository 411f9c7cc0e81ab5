"""Gains files: the PD tracking parameters of a normal walk, with their provenance."""

from __future__ import annotations

from pathlib import Path

from ..errors import ConfigError
from ..io import DATA_DIR, read_json, write_json
from .pd_tracking import PDTrackingParameters

DEFAULT_GAINS = DATA_DIR / "default_gains.json"


def load_gains(path: Path | None = None) -> PDTrackingParameters:
    """Controller parameters from a gains file (default: the shipped gains).

    A gains file is JSON with a ``controller`` object as written by
    :meth:`PDTrackingParameters.to_dict` (other keys, e.g. provenance, are kept
    for the reader and ignored here).
    """
    path = Path(path) if path is not None else DEFAULT_GAINS
    document = read_json(path, "gains")
    if "controller" not in document:
        raise ConfigError(f"gains file {path} has no 'controller' object")
    return PDTrackingParameters.from_dict(document["controller"], source=f"gains file {path}")


def save_gains(path: Path, parameters: PDTrackingParameters, provenance: dict) -> None:
    """Write a gains file that :func:`load_gains` (and ``simulate --gains``) reads."""
    write_json(Path(path), {"controller": parameters.to_dict(), "provenance": provenance})
