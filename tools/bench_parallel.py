"""Evaluations per second of the real normal-walk cost with 1 and N pool workers, and the parallel efficiency.

    python tools/bench_parallel.py [--job jobs/normal.toml] [--evaluations 72] [--workers 2] [--repeats 2]
                                   [--integrator rk4 --dt 5e-4]

A benchmark, not a test: it prints and asserts nothing (shared machines are
noisy). The candidates are drawn uniformly inside the job's bounds with a fixed
seed, as differential evolution's first generations are, so early falls and
complete walks mix as they do in a real run; they are handed over as batches
the size of the job's population, one DE generation each, so the idle tail at
the end of each generation is counted. Each back-end first evaluates a few
walks untimed, so process start-up and JIT loading are not counted, and the
back-ends take turns ``--repeats`` times, the best rate of each reported: a
worker still starting when the timing begins, or a burst of load from another
process, then costs one round rather than the figure.

efficiency = (evaluations/s with N workers) / (N x evaluations/s with 1 worker)

It also prints the simulated seconds the pool walks per wall second: jobs whose
walks are longer, or fall later, cost more per evaluation, so that figure
compares jobs of different lengths. ``--integrator`` and ``--dt`` walk the job's
evaluations with another integration than its own (e.g. an older job file at
today's default step).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from functools import partial
from pathlib import Path

import numpy as np

from amputee_gait.dynamics.integrators import INTEGRATORS, LARGEST_TESTED_STEP_S
from amputee_gait.optimisation.jobs import load_job
from amputee_gait.optimisation.parallel import ProcessPoolMap
from amputee_gait.optimisation.problem import evaluate_timed

REPO = Path(__file__).resolve().parents[1]


def evaluations_per_second(
    evaluation_map, task, batches: list[list[np.ndarray]], warm_up: list[np.ndarray]
) -> tuple[float, float]:
    """(evaluations, simulated seconds walked) per wall second."""
    for _ in evaluation_map.imap_unordered(task, warm_up):
        pass
    start = time.perf_counter()
    n, simulated_s = 0, 0.0
    for batch in batches:
        for _, evaluation in evaluation_map.imap_unordered(task, batch):
            n += 1
            simulated_s += evaluation.metrics.get("duration_s", 0.0)
    elapsed = time.perf_counter() - start
    return n / elapsed, simulated_s / elapsed


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--job", type=Path, default=REPO / "jobs" / "normal.toml")
    parser.add_argument("--evaluations", type=int, default=72, help="timed evaluations per back-end")
    parser.add_argument("--workers", type=int, default=2, help="processes of the pool")
    parser.add_argument("--repeats", type=int, default=2, help="rounds of serial then pool; the best of each counts")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--integrator", choices=INTEGRATORS, default=None, help="instead of the job's")
    parser.add_argument("--dt", type=float, default=None, help="step, s, instead of the job's (with --integrator:"
                        " default that integrator's largest tested step)")
    args = parser.parse_args(argv)

    job = load_job(args.job)
    if args.integrator or args.dt:
        integrator = args.integrator or job.problem.integrator
        dt_s = args.dt or (LARGEST_TESTED_STEP_S[integrator] if args.integrator else job.problem.dt_s)
        job = replace(job, problem=replace(job.problem, integrator=integrator, dt_s=dt_s))
    low = np.array([p.low for p in job.problem.free])
    high = np.array([p.high for p in job.problem.free])
    rng = np.random.default_rng(args.seed)
    candidates = [low + rng.random(low.size) * (high - low) for _ in range(args.evaluations)]
    size = job.population_size
    batches = [candidates[i : i + size] for i in range(0, len(candidates), size)]
    warm_up = [low + rng.random(low.size) * (high - low) for _ in range(2 * args.workers)]
    task = partial(evaluate_timed, job.problem)

    # Both through a process pool, so inter-process overhead is in both rates and
    # the ratio measures only how well the work spreads over the cores.
    one_rate = pool_rate = (0.0, 0.0)
    with ProcessPoolMap(1) as one, ProcessPoolMap(args.workers) as pool:
        for _ in range(args.repeats):
            one_rate = max(one_rate, evaluations_per_second(one, task, batches, warm_up[:1]))
            pool_rate = max(pool_rate, evaluations_per_second(pool, task, batches, warm_up))
    efficiency = pool_rate[0] / (args.workers * one_rate[0])
    print(f"job {args.job} ({job.problem.integrator} at {job.problem.dt_s} s): {args.evaluations} evaluations"
          f" in batches of {size} (one DE generation), best of {args.repeats}")
    print(f"1 worker   {one_rate[0]:6.2f} evaluations/s  ({1 / one_rate[0]:.3f} s each),"
          f" {one_rate[1]:6.1f} simulated s per wall s")
    print(f"{args.workers} workers  {pool_rate[0]:6.2f} evaluations/s, {pool_rate[1]:6.1f} simulated s per wall s")
    print(f"parallel efficiency  {100 * efficiency:5.1f} %")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
