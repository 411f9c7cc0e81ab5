"""What an optimisation problem is to the search: named bounded parameters and a picklable cost.

A problem kind (``normal``, ``prosthesis``, or the test problem ``quadratic``) supplies an object that
satisfies :class:`Problem`. It travels to worker processes and Dask workers by
pickle, once per evaluation, so it holds only small configuration (names,
numbers, file paths); anything expensive, such as a loaded model, it caches per
process at module level.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Protocol

import numpy as np

from .toml_tables import Table


@dataclass(frozen=True)
class FreeParameter:
    """One optimisation variable.

    Attributes:
        name: as written in the job file's ``[parameters.free]``.
        low, high: bounds, in the parameter's own unit (its name or the kind's
            documentation says which).
    """

    name: str
    low: float
    high: float


@dataclass(frozen=True)
class Evaluation:
    """The outcome of one cost evaluation.

    Attributes:
        cost: the value minimised (finite; a failure is penalised, not NaN).
        metrics: JSON-ready details for the log (cost terms, simulation status...).
        wall_time_s: wall-clock time of the evaluation in its worker, s.
    """

    cost: float
    metrics: dict = field(default_factory=dict)
    wall_time_s: float = 0.0


class Problem(Protocol):
    """The plug-in interface a problem kind implements."""

    kind: str
    free: tuple[FreeParameter, ...]

    def evaluate(self, x: np.ndarray) -> Evaluation:
        """Cost of the parameter vector ``x`` (ordered as ``free``); must be deterministic.

        A problem whose evaluation is several independent walks may also offer
        ``parts(x)`` (their names), ``evaluate_part(x, name)`` and ``combine(x, results)``,
        which must give exactly ``evaluate(x)``: the evaluator then runs the parts of a
        batch smaller than its map's workers side by side (:class:`~.evaluator.CachedEvaluator`).

        A problem whose cost spares its checks above a cost may offer ``skipped_checks(metrics)``,
        true for an evaluation whose checks were spared: the job then warns if its best point's were.
        """

    def to_dict(self) -> dict:
        """The kind's job sections as parsed, defaults filled in (recorded and hashed)."""

    def input_files(self) -> dict[str, Path]:
        """Every file the cost reads, by what it is (``model``, ``reference``...): their contents are hashed."""

    def write_outputs(self, out_dir: Path, x: np.ndarray, provenance: dict) -> list[str]:
        """Write the kind's own result files for the best ``x``; return their names."""


def parse_free_parameters(table: Table, known: tuple[str, ...] | None = None) -> tuple[FreeParameter, ...]:
    """``[parameters.free]``: ``name = { low = ..., high = ... }`` for each free parameter.

    Args:
        table: the ``parameters.free`` table.
        known: the names the kind accepts (the error lists them); None accepts any.
    """
    free = []
    for name in table.names():
        if known is not None and name not in known:
            raise table.error(name, f"unknown parameter (known: {', '.join(known)})")
        bounds = table.table(name)
        low = bounds.number("low")
        high = bounds.number("high")
        bounds.finish()
        if not low < high:
            raise table.error(name, f"empty bound range: low = {low} must be < high = {high}")
        free.append(FreeParameter(name, low, high))
    if not free:
        raise table.error("", "no free parameters: add at least one `name = { low = ..., high = ... }`")
    return tuple(free)


def free_to_dict(free: tuple[FreeParameter, ...]) -> dict:
    return {p.name: {"low": p.low, "high": p.high} for p in free}


def evaluate_part_timed(problem: Problem, item: tuple[np.ndarray, str]) -> tuple[object, float]:
    """``problem.evaluate_part(x, name)`` and its wall time, s, for ``item = (x, name)`` (a worker's task)."""
    start = time.perf_counter()
    result = problem.evaluate_part(*item)
    return result, time.perf_counter() - start


def evaluate_timed(problem: Problem, x: np.ndarray) -> Evaluation:
    """``problem.evaluate(x)`` with its wall time: the task a worker runs (top level, so it pickles)."""
    start = time.perf_counter()
    evaluation = problem.evaluate(x)
    return replace(evaluation, wall_time_s=time.perf_counter() - start)
