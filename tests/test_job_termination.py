"""A job stopped by SIGTERM (a cluster's time limit, `kill`) stops its workers too, its log kept for a resume."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import psutil
import pytest

JOB = textwrap.dedent("""\
    kind = "normal"
    seed = 1
    [parameters.free]
    k_knee = { low = 500.0, high = 5000.0 }
    [parameters.fixed]
    hat_mode = "residual"
    [simulation]
    cycles = 3
    [optimiser.differential_evolution]
    popsize = 6
    maxiter = 30
    [optimiser.local]
    maxfev = 5
    """)


@pytest.mark.long
def test_sigterm_ends_the_job_and_its_worker_processes(tmp_path):
    (tmp_path / "job.toml").write_text(JOB)
    log = tmp_path / "out" / "evaluations.jsonl"
    command = [sys.executable, "-m", "amputee_gait",  # the command, as where its script is not on PATH
               "optimise", "normal", "--job", "job.toml", "--out", "out", "--workers", "2", "--quiet"]
    job = subprocess.Popen(command, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while not (log.exists() and log.read_text().count("\n") >= 2):
        assert job.poll() is None, job.stderr.read().decode()
        assert time.monotonic() < deadline, "the job logged no evaluation in 60 s"
        time.sleep(0.1)
    workers = psutil.Process(job.pid).children(recursive=True)
    assert len(workers) >= 2
    os.kill(job.pid, signal.SIGTERM)
    assert job.wait(timeout=60) == 128 + signal.SIGTERM
    _, alive = psutil.wait_procs(workers, timeout=30)
    assert not alive, f"worker processes left running: {[p.pid for p in alive]}"
    # What a resume reads (resuming itself is tested in test_optimisation_normal.py and test_optimisation_search.py).
    assert (tmp_path / "out" / "job.json").exists() and log.read_text().endswith("\n")
