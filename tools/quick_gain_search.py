"""Quick search for starting PD gains of the normal walk (scipy differential evolution).

    python tools/quick_gain_search.py --evaluations 600 --workers 2 --out src/amputee_gait/data/default_gains.json

Left and right share their gains here (11 free parameters: hip/knee/ankle
stiffness and damping, the HAT's, and the three swing-clearance bumps); the cost
is the mean stride-normalised RMS joint-angle error over cycles 2-6, plus a
penalty for a fall graded by how early it came. This is the "quick search" the
shipped starting gains come from; ``amputee-gait optimise normal`` supersedes it.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np
from scipy.optimize import differential_evolution

from amputee_gait import __version__
from amputee_gait.controllers.pd_tracking import PDGains, PDTrackingParameters
from amputee_gait.io import save_gains
from amputee_gait.metrics import compute_metrics
from amputee_gait.model import load_model
from amputee_gait.reference import load_reference
from amputee_gait.simulation import SimulationOptions
from amputee_gait.walk import simulate_walk

CYCLES = 6
# (name, low, high): stiffness N*m/rad, damping N*m*s/rad, bumps deg.
BOUNDS = (
    ("k_hip", 500.0, 5000.0), ("k_knee", 500.0, 5000.0), ("k_ankle", 300.0, 4000.0),
    ("c_hip", 10.0, 200.0), ("c_knee", 5.0, 150.0), ("c_ankle", 2.0, 60.0),
    ("k_hat", 1000.0, 10000.0), ("c_hat", 100.0, 1500.0),
    ("bump_hip_deg", -5.0, 15.0), ("bump_knee_deg", 0.0, 30.0), ("bump_ankle_deg", 0.0, 20.0),
)
FALL_PENALTY_DEG = 100.0

_context = {}


def parameters_from(x) -> PDTrackingParameters:
    v = dict(zip((b[0] for b in BOUNDS), x))
    legs_k = (v["k_hip"], v["k_knee"], v["k_ankle"])
    legs_c = (v["c_hip"], v["c_knee"], v["c_ankle"])
    return PDTrackingParameters(
        gains=PDGains(legs_k + legs_k + (v["k_hat"],), legs_c + legs_c + (v["c_hat"],)),
        swing_extra_rad=tuple(math.radians(v[k]) for k in ("bump_hip_deg", "bump_knee_deg", "bump_ankle_deg")),
        phase_reset=False,
    )


def cost(x) -> float:
    if not _context:
        _context["model"] = load_model()
        _context["reference"] = load_reference()
    gm, ref = _context["model"], _context["reference"]
    options = SimulationOptions(duration_s=(CYCLES + 1) * ref.cycle_s * 1.5, stop_after_strides=CYCLES)
    result = simulate_walk(gm, ref, parameters_from(x), options)
    metrics = compute_metrics(result, ref, gm.total_mass_kg)
    errors = [e for e in metrics.rms_error_deg.values() if math.isfinite(e)]
    tracking = float(np.mean(errors)) if len(errors) == 6 else FALL_PENALTY_DEG
    if result.fell or metrics.cycles_completed < CYCLES:
        tracking += FALL_PENALTY_DEG * (1.0 - result.duration_s / options.duration_s)
    return tracking


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--evaluations", type=int, default=600)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    popsize = 2  # x 11 parameters = 22 candidates per generation
    maxiter = max(1, args.evaluations // (popsize * len(BOUNDS)) - 1)
    start = time.time()
    history = []
    with Pool(args.workers) as pool:
        result = differential_evolution(
            cost, [(lo, hi) for _, lo, hi in BOUNDS], maxiter=maxiter, popsize=popsize, seed=args.seed,
            workers=pool.map, updating="deferred", polish=False, tol=0.0,
            callback=lambda intermediate_result: (history.append(float(intermediate_result.fun)),
                                                  print(f"generation {len(history)}: best {history[-1]:.3f}",
                                                        flush=True)) and False,
        )
    provenance = {
        "method": "tools/quick_gain_search.py: scipy differential_evolution, left/right gains shared",
        "cost": f"mean stride-normalised RMS joint error over cycles 2-{CYCLES} (deg) + fall penalty",
        "best_cost": float(result.fun),
        "evaluations": int(result.nfev),
        "seed": args.seed,
        "wall_time_s": round(time.time() - start, 1),
        "parameters": dict(zip((b[0] for b in BOUNDS), map(float, result.x))),
        "history": history,
        "amputee_gait_version": __version__,
    }
    save_gains(args.out, parameters_from(result.x), provenance)
    print(json.dumps(provenance, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
