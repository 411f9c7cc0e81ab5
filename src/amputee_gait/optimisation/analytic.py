"""``kind = "quadratic"``: a cheap cost with a known minimum, for testing the optimisation machinery.

It checks that a search converges, that resuming and every map give the same
result, and that a Dask cluster works, in seconds rather than hours::

    kind = "quadratic"
    seed = 1
    [parameters.free]
    a = { low = -5.0, high = 5.0 }
    b = { low = -5.0, high = 5.0 }
    [cost]
    optimum = { a = 1.5, b = -2.0 }   # the minimum, cost 0
    delay_s = 0.0                     # sleep per evaluation, to stand in for a simulation
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np

from .problem import Evaluation, FreeParameter, free_to_dict, parse_free_parameters
from .toml_tables import Table


@dataclass(frozen=True)
class QuadraticProblem:
    """cost(x) = sum_i (x_i - optimum_i)^2.

    Attributes:
        free: the variables and their bounds.
        optimum: the minimiser, one value per free variable.
        delay_s: seconds each evaluation sleeps (emulates an expensive cost), s.
    """

    kind: ClassVar[str] = "quadratic"
    free: tuple[FreeParameter, ...]
    optimum: tuple[float, ...]
    delay_s: float = 0.0

    def evaluate(self, x: np.ndarray) -> Evaluation:
        if self.delay_s:
            time.sleep(self.delay_s)
        distance = np.asarray(x, dtype=float) - np.asarray(self.optimum)
        return Evaluation(cost=float(distance @ distance), metrics={"max_abs_distance": float(np.abs(distance).max())})

    def to_dict(self) -> dict:
        names = [p.name for p in self.free]
        return {
            "parameters": {"free": free_to_dict(self.free)},
            "cost": {"optimum": dict(zip(names, self.optimum)), "delay_s": self.delay_s},
        }

    def input_files(self) -> dict[str, Path]:
        return {}  # the cost is a formula

    def write_outputs(self, out_dir: Path, x: np.ndarray, provenance: dict) -> list[str]:
        return []  # result.json's best_params is all there is


def parse_problem(root: Table, base_dir: Path) -> QuadraticProblem:
    """The ``quadratic`` kind's sections of a job file (see the module docstring)."""
    parameters = root.table("parameters", required=True)
    free = parse_free_parameters(parameters.table("free", required=True))  # any names
    parameters.finish()
    cost = root.table("cost", required=True)
    optimum_table = cost.table("optimum", required=True)
    optimum = tuple(optimum_table.number(p.name) for p in free)
    optimum_table.finish()
    delay_s = cost.number("delay_s", 0.0, minimum=0.0)
    cost.finish()
    return QuadraticProblem(free=free, optimum=optimum, delay_s=delay_s)
