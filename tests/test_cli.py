"""The command line: outputs of ``simulate`` and ``bench``, and clean errors on bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from amputee_gait.cli import build_parser, main
from amputee_gait.model.gait_model import shipped_models


@pytest.fixture(scope="module")
def walk_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("walk")
    assert main(["simulate", "--out", str(out), "--cycles", "3", "--quiet"]) == 0
    return out


def test_simulate_writes_the_documented_trajectory(walk_dir):
    with np.load(walk_dir / "trajectory.npz", allow_pickle=False) as f:
        t, q, v, tau, grf = f["t"], f["q"], f["v"], f["tau"], f["grf"]
        names = [str(n) for n in f["joint_names"]]
    n = len(t)
    assert n > 100 and np.all(np.diff(t) > 0)
    assert q.shape == v.shape == tau.shape == (n, 9)
    assert grf.shape == (n, 2, 2)
    assert sorted(names) == sorted(
        ["root_x", "root_z", "root_pitch"] + [f"{s}_{k}" for s in ("right", "left") for k in ("hip", "knee", "ankle")]
    )
    # The hip moves forward and the feet carry the body weight on average (75 kg).
    assert q[-1, names.index("root_x")] > 1.0
    assert 0.8 * 75 * 9.81 < grf[:, :, 1].sum(axis=1).mean() < 1.2 * 75 * 9.81


def test_simulate_summary_has_the_documented_keys(walk_dir, readme_summary_fields):
    summary = json.loads((walk_dir / "summary.json").read_text())
    for key in readme_summary_fields:
        assert key in summary
    assert summary["fell"] is False
    assert summary["cycles_completed"] == 3
    assert set(summary["rms_error_deg"]) == {f"{s}_{k}" for s in ("right", "left") for k in ("hip", "knee", "ankle")}
    # The shipped walk is self-balanced: no torque from the world, and its summary says so.
    assert summary["hat_mode"] == "stance_hip" and summary["residual_hat_rms_nm"] == 0.0


def test_shipped_models_include_normal():
    assert "normal" in shipped_models()


@pytest.mark.parametrize(
    "argv, message",
    [
        (["simulate", "--cycles", "0"], "--cycles"),
        (["simulate", "--cycles", "two"], "--cycles"),
        (["simulate", "--dt", "-1"], "--dt"),
        (["simulate", "--dt", "0.5"], "dt_s"),
        (["simulate", "--dt", "0.003"], "largest tested step of the linearly_implicit integrator; use dt_s <= 0.002 s"),
        (["simulate", "--integrator", "rk4", "--dt", "0.001"], "largest tested step of the rk4 integrator"),
        (["simulate", "--integrator", "euler"], "invalid choice"),
        (["simulate", "--model", "no_such_model"], "no_such_model"),
        (["simulate", "--reference", "no_such.csv"], "no_such.csv"),
        (["simulate", "--gains", "no_such_gains.json"], "no_such_gains.json"),
        (["no-such-command"], "invalid choice"),
    ],
)
def test_bad_input_is_one_clear_error_and_exit_2(argv, message, tmp_path, capsys):
    if argv[0] == "simulate":
        argv = [*argv, "--out", str(tmp_path / "out"), "--quiet"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err
    assert "Traceback" not in err
    assert not (tmp_path / "out" / "summary.json").exists()


def test_broken_gains_file_names_the_file_and_key(tmp_path, capsys):
    gains = tmp_path / "gains.json"
    gains.write_text(json.dumps({"controller": {"gains": {"stiffness_nm_per_rad": [1, 2]}}}))
    assert main(["simulate", "--out", str(tmp_path / "o"), "--gains", str(gains), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert str(gains) in err or "stiffness_nm_per_rad" in err
    gains.write_text("{not json")
    assert main(["simulate", "--out", str(tmp_path / "o"), "--gains", str(gains), "--quiet"]) == 2
    assert "not valid JSON" in capsys.readouterr().err


@pytest.mark.long
def test_bench_prints_one_json_object(capsys):
    assert main(["bench", "--json", "--walk-s", "0.2"]) == 0
    figures = json.loads(capsys.readouterr().out)
    for key in ("aba_us", "rhs_us", "rk4_step_us", "sim_s_per_wall_s", "sim_s_per_cpu_s"):
        assert figures[key] > 0
    # An RK4 step is four right-hand sides; a right-hand side includes an ABA.
    assert figures["integrator"] == "linearly_implicit"
    for name, dt in (("linearly_implicit", 2e-3), ("rk4", 5e-4)):
        entry = figures["integrators"][name]
        assert entry["dt_s"] == dt and entry["step_us"] > 0 and entry["sim_s_per_wall_s"] > 0 < entry["sim_s_per_cpu_s"]
    assert figures["sim_s_per_wall_s"] == figures["integrators"]["linearly_implicit"]["sim_s_per_wall_s"]
    pytest.importorskip("mujoco")
    assert figures["mujoco"]["mj_step_us"] > 0 and figures["mujoco"]["contacts_at_end"] == 10


@pytest.mark.parametrize("command", ["simulate", "compare", "reproduce"])
def test_both_integrators_are_listed_in_the_help(command, capsys):
    with pytest.raises(SystemExit):
        build_parser().parse_args([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--integrator {linearly_implicit,rk4}" in text
    assert "largest step 0.002 s" in text and "largest step 0.0005 s" in text


ENTRY_POINT_PROBE = """
import os, sys
from amputee_gait.entry_point import main
assert "numpy" not in sys.modules, "importing the entry point must not load NumPy"
code = main(["model", "--help"])
import numpy
print(code, os.environ["OPENBLAS_NUM_THREADS"])
"""


@pytest.mark.parametrize(("environment", "threads"), [({}, "1"), ({"OPENBLAS_NUM_THREADS": "2"}, "2")])
def test_the_command_sets_one_blas_thread_before_numpy_unless_the_user_chose(environment, threads):
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"} | environment
    out = subprocess.run([sys.executable, "-c", ENTRY_POINT_PROBE], env=env, capture_output=True, text=True,
                         check=True).stdout
    assert out.split()[-2:] == ["0", threads]
