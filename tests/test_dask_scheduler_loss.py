"""A Dask scheduler lost mid-job ends ``optimise`` with one line: the finished evaluations are safe, and how to
resume. Needs a real scheduler process to kill, and ``dask`` installed (skipped otherwise)."""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import textwrap
import time

import pytest

pytest.importorskip("distributed")
BIN = os.path.dirname(sys.executable)
# Walks of 2 cycles, one evaluation at a time on one worker: the scheduler is killed after the second.
JOB = textwrap.dedent("""\
    kind = "normal"
    seed = 2
    [parameters.free]
    k_knee = { low = 2000.0, high = 6000.0 }
    [simulation]
    cycles = 2
    [optimiser.differential_evolution]
    popsize = 5
    maxiter = 2
    [optimiser.local]
    maxfev = 0
    """)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start(argv: list[str], log) -> subprocess.Popen:
    return subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT)


def _wait_for(condition, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.1)


@pytest.mark.long
def test_a_lost_scheduler_ends_the_job_in_one_line_saying_how_to_resume(tmp_path):
    address = f"tcp://127.0.0.1:{_free_port()}"
    job = tmp_path / "job.toml"
    job.write_text(JOB)
    out = tmp_path / "out"
    with open(tmp_path / "cluster.log", "w") as cluster_log:
        scheduler = _start([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                            "--port", address.rsplit(":", 1)[1], "--no-dashboard"], cluster_log)
        worker = _start([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
                         "--nworkers", "1", "--no-dashboard"], cluster_log)
        command = None
        try:
            command = subprocess.Popen(
                [shutil.which("amputee-gait", path=BIN), "optimise", "normal", "--job", str(job), "--out", str(out),
                 "--scheduler", address, "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            log = out / "evaluations.jsonl"
            _wait_for(lambda: log.is_file() and log.read_bytes().count(b"\n") >= 2 or command.poll() is not None,
                      120, "two finished evaluations")
            scheduler.kill()
            _, stderr = command.communicate(timeout=60)
        finally:
            for process in (command, worker, scheduler):
                if process is not None and process.poll() is None:
                    process.kill()
                    process.wait()
    assert command.returncode == 2, stderr
    assert "Traceback" not in stderr, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    finished = log.read_bytes().count(b"\n")
    assert finished >= 2
    assert f"the {finished} finished evaluations are safe in {log}" in lines[0]
    assert f"--job {job} --out {out} --scheduler ADDRESS --resume" in lines[0]
    for line in log.read_text().splitlines():  # every logged evaluation is whole
        assert json.loads(line)["cost"] > 0
