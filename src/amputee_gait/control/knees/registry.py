"""The knee mechanisms: every module of this package that declares a ``MECHANISM``.

:func:`knee_names` reads the package's file names only (no numba import), for
the command line; :func:`mechanisms` imports them. A new mechanism is a new
module here, nothing else.
"""

from __future__ import annotations

import importlib
import pkgutil
from functools import cache
from pathlib import Path

from .mechanism import KneeMechanism

# Modules of this package that hold the shared machinery, not a mechanism.
_NOT_MECHANISMS = {"geometry", "leg_kernel", "mechanism", "registry"}


def _module_names() -> list[str]:
    return [m.name for m in pkgutil.iter_modules([str(Path(__file__).parent)])
            if m.name not in _NOT_MECHANISMS and not m.name.startswith("_")]


@cache
def mechanisms() -> dict[str, KneeMechanism]:
    """Every mechanism by name, in table order (:attr:`KneeMechanism.order`)."""
    found = []
    for name in _module_names():
        mechanism = importlib.import_module(f"{__package__}.{name}").MECHANISM
        if mechanism.name != name:  # knee_names() reads file names: they must be the mechanisms' names
            raise RuntimeError(f"{__package__}.{name} declares MECHANISM.name = {mechanism.name!r}; rename one")
        found.append(mechanism)
    return {m.name: m for m in sorted(found, key=lambda m: (m.order, m.name))}


def knee_names() -> tuple[str, ...]:
    """The mechanisms' names, cheaply (file names: each module is named after its mechanism)."""
    return tuple(sorted(_module_names()))


def mechanism(name: str) -> KneeMechanism:
    """The mechanism called ``name``; KeyError if there is none (callers name the file and field)."""
    return mechanisms()[name]
