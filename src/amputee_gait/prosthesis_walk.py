"""The amputee walk: a transfemoral model, the normal walk's driving torques, a passive prosthesis.

The paper's metric (section 3) is the mean absolute difference between the
prosthetic knee flexion (and ankle angle) and the normal pattern over the gait
cycle. Here the normal pattern is the reference (Winter's ensemble mean), the
prosthetic joint is stride-normalised from the prosthetic foot's heel strikes,
and the first stride is left out, as in :mod:`~amputee_gait.metrics`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from .controllers.amputee import AmputeeController, TorqueProfile
from .controllers.pd_tracking import PDTrackingParameters
from .controllers.prosthesis import ProsthesisParameters
from .errors import ConfigError
from .io import DATA_DIR, load_gains, read_json
from .linearly_implicit import LINEARLY_IMPLICIT, RK4
from .metrics import GaitMetrics, compute_metrics
from .model import GaitModel, load_model
from .reference import GaitReference
from .simulation import SimulationResult
from .walk import simulate_walk, simulate_with_controller, walk_options

SHIPPED_PROSTHESES = {kind: DATA_DIR / f"prosthesis_{kind}.json" for kind in ("hydraulic", "elastic", "friction")}
PAPER_KNEE_MEAN_ABS_DIFF_DEG = {"hydraulic": 5.9, "elastic": 11.6, "friction": 13.2}
PAPER_ANKLE_MEAN_ABS_DIFF_DEG = 11.0
# The replayed torques come from this many cycles of the normal walk.
PROFILE_CYCLES = 6
# The amputee walk's integrator unless one is asked for: the linearly implicit step meets
# its accuracy criterion (0.25 deg from converged RK4) on the normal walk but at no tested
# step on the prosthesis walks (tests/test_integrator_accuracy.py: 1-19 deg at 5e-4..2e-3 s).
DEFAULT_INTEGRATOR = RK4


@dataclass
class ProsthesisWalk:
    """An amputee walk and how close its prosthetic joints come to normal.

    Attributes:
        result: the simulated walk.
        metrics: gait metrics of every joint (see :class:`~amputee_gait.metrics.GaitMetrics`).
        side: the prosthetic leg.
        knee_mean_abs_diff_deg: prosthetic knee flexion vs normal, mean |difference|, deg.
        ankle_mean_abs_diff_deg: prosthetic ankle vs normal, mean |difference|, deg.
    """

    result: SimulationResult
    metrics: GaitMetrics
    side: str

    @property
    def knee_mean_abs_diff_deg(self) -> float:
        return self.metrics.mean_abs_error_deg[f"{self.side}_knee"]

    @property
    def ankle_mean_abs_diff_deg(self) -> float:
        return self.metrics.mean_abs_error_deg[f"{self.side}_ankle"]


@lru_cache(maxsize=4)
def normal_torque_profile(
    normal_gains_path: str, reference: GaitReference, integrator: str = LINEARLY_IMPLICIT
) -> TorqueProfile:
    """Torques of the normal walk under the given gains, averaged over its strides (cached)."""
    gait_model = load_model("normal")
    params = load_gains(Path(normal_gains_path))
    options = walk_options(PROFILE_CYCLES, params.cycle_s or reference.cycle_s, integrator=integrator)
    result = simulate_walk(gait_model, reference, params, options)
    if result.fell:
        raise ConfigError(f"the normal walk under {normal_gains_path} fails ({result.reason}); no torques to replay")
    return TorqueProfile.from_walk(result, reference, gait_model.total_mass_kg)


def simulate_prosthesis(
    gait_model: GaitModel,
    side: str,
    reference: GaitReference,
    prosthesis: ProsthesisParameters,
    cycles: int,
    normal_gains: Path | None = None,
    intact: str = "pd",
    dt_s: float | None = None,
    progress=None,
    integrator: str = DEFAULT_INTEGRATOR,
) -> ProsthesisWalk:
    """Simulate ``cycles`` gait cycles of the amputee walk and measure it."""
    gains_path = Path(normal_gains) if normal_gains is not None else DATA_DIR / "default_gains.json"
    normal: PDTrackingParameters = load_gains(gains_path)
    profile = normal_torque_profile(str(gains_path), reference, integrator) if intact == "replay" else None
    controller = AmputeeController(gait_model, reference, normal, prosthesis, side=side, intact=intact,
                                   torque_profile=profile)
    options = walk_options(cycles, normal.cycle_s or reference.cycle_s, dt_s, integrator)
    result = simulate_with_controller(gait_model, reference, controller, normal.hat_pitch_target_rad, options,
                                      progress=progress)
    return ProsthesisWalk(result, compute_metrics(result, reference, gait_model.total_mass_kg), side)


def load_prosthesis_parameters(path: Path) -> tuple[ProsthesisParameters, dict]:
    """Prosthesis parameters from a file with a ``prosthesis`` object; also returns the whole document."""
    document = read_json(Path(path), "prosthesis parameters")
    if "prosthesis" not in document:
        raise ConfigError(f"prosthesis parameters file {path} has no 'prosthesis' object")
    return ProsthesisParameters.from_dict(document["prosthesis"], source=str(path)), document


def shipped_prosthesis(kind: str) -> tuple[ProsthesisParameters, dict]:
    """The shipped optimised prosthesis of knee type ``kind``."""
    if kind not in SHIPPED_PROSTHESES:
        raise ConfigError(f"knee type {kind!r}: expected one of {', '.join(SHIPPED_PROSTHESES)}")
    return load_prosthesis_parameters(SHIPPED_PROSTHESES[kind])
