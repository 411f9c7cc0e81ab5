"""Speed figures of the simulation, measured in one run so their ratios are meaningful.

A benchmark, not a test: the machines are shared and noisy, so the figures are
printed (best of several repeats) and never asserted.
"""

from __future__ import annotations

import time
import timeit

import numpy as np
import pinocchio as pin

from .control.gains_file import load_gains
from .control.pd_tracking import PDTrackingController
from .dynamics.simulation import SimulationOptions, Simulator
from .gait.reference import load_reference
from .model.gait_model import load_model
from .model.prosthetic_model import load_prosthetic_model
from .walking.prosthesis_walk import SHIPPED_PROSTHESES, shipped_prosthesis, simulate_prosthesis
from .walking.walk import initial_state, simulate_walk


def _best_us(func, number: int, repeat: int = 5) -> float:
    return min(timeit.repeat(func, number=number, repeat=repeat)) / number * 1e6


def run_benchmark(model="normal", walk_s: float = 5.0) -> dict:
    """Time a bare ``pin.aba``, the RHS, an RK4 step and a whole walk at the default step."""
    gait_model = load_model(model)
    reference = load_reference()
    parameters = load_gains()
    controller = PDTrackingController(gait_model, reference, parameters)
    controller.reset(0.0)
    simulator = Simulator(gait_model, controller)
    q, v = initial_state(gait_model, reference, parameters.hat_pitch_target_rad)
    dt = SimulationOptions().dt_s
    simulator.reset_anchors(q, v)
    simulator.step(0.0, q, v, dt)  # compile (or load) the numba kernels first
    pmodel, pdata = gait_model.model, gait_model.model.createData()
    tau = np.zeros(pmodel.nv)
    n = 20000
    aba_us = _best_us(lambda: pin.aba(pmodel, pdata, q, v, tau), n)
    rhs_us = _best_us(lambda: simulator.rhs(0.1, q, v), n)
    step_us = _best_us(lambda: simulator.step(0.1, q, v, dt), n // 4)
    options = SimulationOptions(dt_s=dt, duration_s=walk_s)
    simulate_walk(gait_model, reference, parameters, SimulationOptions(dt_s=dt, duration_s=0.05))
    start = time.perf_counter()
    result = simulate_walk(gait_model, reference, parameters, options)
    wall = time.perf_counter() - start
    amputee = _amputee_walk_speeds(walk_s)
    return {
        "aba_us": round(aba_us, 3),
        "rhs_us": round(rhs_us, 3),
        "rk4_step_us": round(step_us, 3),
        "sim_s_per_wall_s": round(result.duration_s / wall, 3),
        "rhs_over_aba": round(rhs_us / aba_us, 3),
        "walk_status": result.status,
        "walk_simulated_s": round(result.duration_s, 3),
        **{f"amputee_{knee}_sim_s_per_wall_s": speed for knee, speed in amputee.items()},
        "dt_s": dt,
        "pinocchio": pin.__version__,
    }


def _amputee_walk_speeds(walk_s: float) -> dict[str, float]:
    """Simulated seconds per wall second of the amputee walk with each shipped prosthesis (transfemoral model)."""
    gait_model, side = load_prosthetic_model("transfemoral")
    reference = load_reference()
    cycles = max(1, round(walk_s / reference.cycle_s))
    speeds = {}
    for knee in SHIPPED_PROSTHESES:
        prosthesis, _ = shipped_prosthesis(knee)
        simulate_prosthesis(gait_model, side, reference, prosthesis, 1)  # compile (or load) its kernel first
        start = time.perf_counter()
        walk = simulate_prosthesis(gait_model, side, reference, prosthesis, cycles)
        speeds[knee] = round(walk.result.duration_s / (time.perf_counter() - start), 3)
    return speeds


def format_benchmark(figures: dict) -> str:
    """The figures as an aligned table."""
    width = max(map(len, figures))
    return "\n".join(f"{key:<{width}}  {value}" for key, value in figures.items())
