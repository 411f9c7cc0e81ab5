"""Speed of this checkout against another revision, measured in one process, turn about.

    python tools/bench_against.py REV [--rounds 10] [--jobs] [--evaluations 12]

A benchmark, not a test: it prints and asserts nothing but that both revisions
compute the same thing. ``REV`` (a commit, branch or tag) is exported with
``git archive`` into a temporary folder and imported beside this checkout's
package as ``amputee_gait_base``; the two then run the same walks turn about,
each timed in CPU seconds of this thread, so a burst of load from another
process on a shared machine hits both alike and the ratio stays meaningful
(each revision's numba kernels compile on its first walk, untimed).

Walks: the normal walk (default integrator, and RK4) and each shipped prosthesis
(RK4, the prosthesis walks' default). With ``--jobs``, also each optimisation job
of ``jobs/`` that ships a result: the CPU time of ``--evaluations`` evaluations
of its cost (half drawn uniformly in its bounds, half near the shipped optimum),
the costs checked equal between the revisions, and the job's recorded wall time
scaled by the ratio: an estimate of what ``reproduce --from-scratch`` takes now.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
NEW, BASE = "amputee_gait", "amputee_gait_base"
# job file -> the shipped result it produced (data/<name>_result.json)
JOBS = {"normal.toml": "default_gains", "prosthesis_hydraulic.toml": "prosthesis_hydraulic",
        "prosthesis_elastic.toml": "prosthesis_elastic", "prosthesis_friction.toml": "prosthesis_friction",
        "prosthesis_mpk.toml": "prosthesis_mpk"}


def import_revision(rev: str, folder: Path) -> None:
    """Export ``rev`` into ``folder`` and import its package as ``amputee_gait_base``."""
    archive = subprocess.run(["git", "-C", str(REPO), "archive", rev], check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(folder)], input=archive, check=True)
    package = folder / "src" / "amputee_gait"
    spec = importlib.util.spec_from_file_location(BASE, package / "__init__.py",
                                                  submodule_search_locations=[str(package)])
    module = importlib.util.module_from_spec(spec)
    sys.modules[BASE] = module
    spec.loader.exec_module(module)


def walks(package: str) -> dict:
    """name -> a function that runs the walk and returns its simulated seconds."""
    def load(name):
        return importlib.import_module(f"{package}.{name}")

    reference = load("gait.reference").load_reference()
    gains = load("control.gains_file").load_gains()
    normal = load("model.gait_model").load_model("normal")
    prosthetic, side = load("model.prosthetic_model").load_prosthetic_model("transfemoral")
    options, walk, prosthesis_walk = load("dynamics.simulation").SimulationOptions, load("walking.walk"), \
        load("walking.prosthesis_walk")
    found = {
        "normal, default integrator": lambda: walk.simulate_walk(normal, reference, gains,
                                                                 options(duration_s=3.0)).duration_s,
        "normal, rk4": lambda: walk.simulate_walk(normal, reference, gains,
                                                  options(duration_s=1.0, integrator="rk4")).duration_s,
    }
    for knee in prosthesis_walk.SHIPPED_PROSTHESES:
        design, _ = prosthesis_walk.shipped_prosthesis(knee)
        found[f"{knee}, rk4"] = (lambda design=design: prosthesis_walk.simulate_prosthesis(
            prosthetic, side, reference, design, 1).result.duration_s)
    return found


def turn_about(tasks: dict, rounds: int) -> tuple[dict, dict]:
    """Run each task of both revisions ``rounds`` times, alternating which goes first.

    Returns per task and revision: the CPU seconds of each run, and what the last run returned.
    """
    seconds = {name: {NEW: [], BASE: []} for name in tasks}
    returned = {name: {} for name in tasks}
    for name, by_package in tasks.items():
        for run in by_package.values():
            run()  # numba compiles or loads its kernels
        for i in range(rounds):
            for package in (BASE, NEW) if i % 2 == 0 else (NEW, BASE):
                start = time.thread_time()
                returned[name][package] = by_package[package]()
                seconds[name][package].append(time.thread_time() - start)
    return seconds, returned


def job_estimates(n_evaluations: int) -> None:
    total_recorded = total_now = 0.0
    for job_file, result_name in JOBS.items():
        recorded = json.loads((REPO / "src" / "amputee_gait" / "data" / f"{result_name}_result.json").read_text())
        problems = {p: importlib.import_module(f"{p}.optimisation.jobs").load_job(REPO / "jobs" / job_file).problem
                    for p in (NEW, BASE)}
        free = problems[NEW].free
        low, high = np.array([p.low for p in free]), np.array([p.high for p in free])
        best = np.array([recorded["best_params"][p.name] for p in free])
        rng = np.random.default_rng(0)
        xs = [low + rng.random(low.size) * (high - low) if i % 2 else
              np.clip(best + 0.1 * (high - low) * rng.uniform(-1, 1, low.size), low, high) for i in range(n_evaluations)]
        tasks = {i: {p: (lambda problem=problem, x=x: problem.evaluate(x).cost) for p, problem in problems.items()}
                 for i, x in enumerate(xs)}
        seconds, costs = turn_about(tasks, 1)
        differ = [i for i, cost in costs.items() if cost[NEW] != cost[BASE]]
        if differ:
            raise SystemExit(f"{job_file}: the revisions' costs differ at evaluations {differ}")
        new = sum(s[NEW][0] for s in seconds.values())
        base = sum(s[BASE][0] for s in seconds.values())
        estimate = recorded["wall_time_s"] * new / base
        total_recorded += recorded["wall_time_s"]
        total_now += estimate
        print(f"  {job_file:27s} CPU s per evaluation {base / n_evaluations:.3f} -> {new / n_evaluations:.3f} "
              f"({base / new:.2f}x); recorded {recorded['wall_time_s']:.0f} s -> estimated {estimate:.0f} s")
    print(f"  the five jobs: recorded {total_recorded:.0f} s -> estimated {total_now:.0f} s")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rev", help="the revision to compare with (commit, branch, tag)")
    parser.add_argument("--rounds", type=int, default=10, help="timed walks of each revision, turn about")
    parser.add_argument("--jobs", action="store_true", help="also estimate each optimisation job's time")
    parser.add_argument("--evaluations", type=int, default=12, help="evaluations per job with --jobs")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        import_revision(args.rev, Path(folder))
        by_revision = {p: walks(p) for p in (NEW, BASE)}
        tasks = {name: {p: by_revision[p][name] for p in by_revision} for name in by_revision[NEW]}
        seconds, simulated = turn_about(tasks, args.rounds)
        print(f"simulated s per CPU s, {args.rev} -> this checkout (median of {args.rounds}, turn about):")
        for name, by_package in seconds.items():
            base, new = (simulated[name][p] / statistics.median(by_package[p]) for p in (BASE, NEW))
            print(f"  {name:28s} {base:8.2f} -> {new:8.2f}  ({new / base:.2f}x)")
        if args.jobs:
            print(f"optimisation jobs, {args.evaluations} evaluations each:")
            job_estimates(args.evaluations)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
