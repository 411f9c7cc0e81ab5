"""The integrator and step of a job's ``[simulation]`` section, shared by every job kind.

    [simulation]
    integrator = "linearly_implicit"   # or "rk4" (default: the job kind's)
    dt_s = 2e-3                        # default: the job kind's step of that integrator

A step larger than the chosen integrator's largest tested step is refused,
naming that step, before any walk is run.
"""

from __future__ import annotations

from collections.abc import Callable

from ..dynamics.integrators import INTEGRATORS, LARGEST_TESTED_STEP_S
from .toml_tables import Table


def parse_integration(
    simulation: Table, default_integrator: str, default_step_s: Callable[[str], float] = LARGEST_TESTED_STEP_S.get
) -> tuple[str, float]:
    """(integrator, dt_s in s) from a ``[simulation]`` table; ``default_step_s(integrator)`` if it has no step."""
    integrator = simulation.string("integrator", default_integrator, choices=INTEGRATORS)
    largest = LARGEST_TESTED_STEP_S[integrator]
    dt_s = simulation.number("dt_s", default_step_s(integrator), positive=True)
    if dt_s > largest:
        raise simulation.error(
            "dt_s", f"{dt_s} s is larger than the largest tested step of the {integrator} integrator;"
            f" use dt_s <= {largest} s"
        )
    return integrator, dt_s
