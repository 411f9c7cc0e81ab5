"""``amputee-gait study``: bad input refused up front, kill -9 and resume, a Dask cluster, the report in a browser.

One tiny study (two damper lever arms, a 5-walk design job each, 2-cycle
walks) is run three ways: killed with SIGKILL mid-study and resumed, through
the installed command on a process pool; on a Dask LocalCluster; and one
geometry's job alone. All three give the same optima.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from amputee_gait.cli import main
from amputee_gait.model.gait_model import resolve_model_path
from amputee_gait.model.prosthesis_fit import leg_lengths, valid_range
from amputee_gait.model.prosthesis_geometry import ProsthesisGeometry
from amputee_gait.optimisation.parallel import DaskMap, SerialMap
from amputee_gait.optimisation.search import run_job
from amputee_gait.studies.geometry_grid import parse_vary
from amputee_gait.studies.geometry_study import run_study
from amputee_gait.studies.study_plan import plan_study
from tiny_design_jobs import HYDRAULIC_NEAR_SHIPPED

TINY_JOB = HYDRAULIC_NEAR_SHIPPED + textwrap.dedent("""\
    [optimiser.differential_evolution]
    popsize = 1
    maxiter = 0
    [optimiser.local]
    maxfev = 0
    """)
VARY = "damper_a_m=0.03:0.04:2"
HYDRAULIC_FRAMES = ("knee_damper_upper", "knee_damper_lower")


@pytest.fixture(scope="module")
def job_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("job") / "tiny.toml"
    path.write_text(TINY_JOB)
    return path


def study_argv(job: Path, out: Path, *extra: str) -> list[str]:
    return ["study", "--knee", "hydraulic", "--vary", VARY, "--job", str(job), "--cycles", "2", "--out", str(out),
            "--quiet", *extra]


def optima(out: Path) -> list:
    """What must not depend on the back-end, the interleaving of the jobs or a kill: each geometry's optimum."""
    document = json.loads((out / "study.json").read_text())
    return [(g["label"], g["optimum"]["best_params"], g["optimum"]["best_cost"], g["outcome"]["knee_mean_abs_diff_deg"])
            for g in document["geometries"]]


def refused(argv: list[str], capsys, *needles: str) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("\n") == 1 and err.startswith("error: "), err
    for needle in needles:
        assert needle in err, (needle, err)
    return err


BAD_INPUTS = {
    "unknown field": (["--vary", "damper_c_m=0.1:0.2:2"], ("'damper_c_m' is not a prosthesis geometry field",
                                                         "damper_a_m, damper_b_m")),
    "negative length": (["--vary", "damper_b_m=-0.1:0.3:3"], ("damper_b_m = -0.1", "must be > 0",
                                                            "valid range of damper_b_m: 0.031 to 0.4428 m")),
    "attachment below the ankle": (["--vary", "damper_b_m=0.2:0.6:3"], ("damper_b_m = 0.6", "below the ankle",
                                                                      "valid range of damper_b_m: 0.031 to 0.4428 m")),
    "pylon shorter than the damper": (["--vary", "pylon_length_m=0.15:0.45:3"], (
        "pylon_length_m = 0.15", "valid range of pylon_length_m: 0.21 m or more")),
    "upper attachment past the lower": (["--vary", "damper_b_m=0.1:0.2:2", "--vary", "damper_a_m=0.05:0.15:2"], (
        "damper_b_m = 0.1 with damper_a_m=0.15", "zero length",
        "valid range of damper_b_m with damper_a_m=0.15: 0.15 to 0.4428 m")),
    "elastic slider below the ankle": (["--knee", "elastic", "--vary", "coupler_length_m=0.3:0.5:3"], (
        "coupler_length_m = 0.5", "off the pylon", "valid range of coupler_length_m: 0.22 to 0.4338 m")),
    "no range": (["--vary", "damper_a_m=0.02:0.05"], ("expected damper_a_m=START:STOP:N",)),
    "side as a range": (["--vary", "side=0:1:2"], ("side takes right or left",)),
    "heavy subject": (["--vary", VARY, "--mass-kg", "400"], ("--mass-kg 400",
                                                             "expected a number in the validated range 50..110 kg")),
    "twice the same field": (["--vary", VARY, "--vary", "damper_a_m=0.05:0.06:2"], ("damper_a_m is given twice",)),
}


@pytest.mark.parametrize("case", list(BAD_INPUTS))
def test_bad_input_is_refused_in_one_line_before_anything_is_written(tmp_path, capsys, case):
    flags, needles = BAD_INPUTS[case]
    if "--knee" not in flags:
        flags = ["--knee", "hydraulic", *flags]
    out = tmp_path / "out"
    refused(["study", *flags, "--out", str(out), "--quiet"], capsys, *needles)  # the shipped job: no --job
    assert not out.exists()


def test_an_output_folder_that_is_a_file_is_refused(tmp_path, capsys):
    out = tmp_path / "study"
    out.write_text("not a folder")
    refused(["study", "--knee", "hydraulic", "--vary", VARY, "--out", str(out), "--quiet"], capsys,
            f"--out {out} is a file")
    assert out.read_text() == "not a folder"


def test_a_range_gives_its_values_as_written_and_a_list_its_own():
    assert parse_vary("damper_a_m=0.02:0.06:5").values == (0.02, 0.03, 0.04, 0.05, 0.06)  # not 0.030000000000000002
    assert parse_vary("side=left,right").values == ("left", "right")
    assert parse_vary("pylon_length_m=0.4").values == (0.4,)


def test_a_fields_valid_range_is_the_geometry_that_fits():
    legs = leg_lengths(resolve_model_path("normal").read_bytes(), "right", "normal")
    values = dataclasses.asdict(ProsthesisGeometry())
    # Between the upper attachment (a < b) and the ankle (the shank's length: the default pylon).
    assert valid_range("damper_b_m", values, legs, HYDRAULIC_FRAMES) == f"0.031 to {legs.shank_m:.4g} m"
    assert valid_range("damper_a_m", values, legs, HYDRAULIC_FRAMES) == "more than 0 and up to 0.21 m"
    # A friction knee reads no mechanism frame: only the knee unit must lie on the pylon.
    assert valid_range("pylon_length_m", values, legs, ()) == "0.05 m or more"


# The tests that read the module's killed_and_resumed fixture run on one xdist worker (--dist loadgroup): spread
# over both, each worker made the fixture itself (~14 s).
SHARES_ITS_STUDY = pytest.mark.xdist_group("killed_study")


@pytest.fixture(scope="module")
def killed_and_resumed(job_file, tmp_path_factory):
    """The study through the installed command, killed with SIGKILL mid-way, then resumed on a process pool.

    The killed run evaluates in its own process (no pool to start: the kill comes sooner); the back-end is not
    part of a study's identity, so the resume may use another.
    """
    out = tmp_path_factory.mktemp("killed") / "study"
    command = shutil.which("amputee-gait", path=str(Path(sys.executable).parent))
    argv = [*([command] if command else [sys.executable, "-m", "amputee_gait"]), *study_argv(job_file, out)]
    # Its own process group, so the kill takes the pool's workers too, as a batch system's would.
    process = subprocess.Popen(argv, start_new_session=True, stderr=subprocess.PIPE, cwd=out.parent)
    deadline = time.monotonic() + 60

    def logged() -> dict[str, int]:
        return {log.parent.parent.name: len(log.read_bytes().splitlines())
                for log in out.glob("geometries/*/optimisation/evaluations.jsonl")}

    while sum(logged().values()) < 3:
        assert process.poll() is None, process.stderr.read().decode()
        assert time.monotonic() < deadline, "no evaluations logged within 60 s"
        time.sleep(0.02)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    process.stderr.close()
    before = logged()
    assert not (out / "study.json").exists()
    finished = subprocess.run([*argv, "--workers", "2", "--resume"], check=False, capture_output=True, text=True, timeout=120, cwd=out.parent)
    assert finished.returncode == 0, finished.stderr
    return out, before, finished.stdout


@pytest.mark.long
@SHARES_ITS_STUDY
def test_a_killed_study_resumes_without_rerunning_a_finished_evaluation(killed_and_resumed):
    out, before, _ = killed_and_resumed
    for folder, lines in before.items():
        result = json.loads((out / "geometries" / folder / "optimisation" / "result.json").read_text())
        assert result["resumed"]
        assert result["evaluations_replayed"] >= lines - 1  # all but a line the kill may have cut short
        assert result["evaluations_run"] == result["n_evaluations"] - result["evaluations_replayed"]


@pytest.mark.long
@SHARES_ITS_STUDY
def test_the_study_writes_its_results_table_figures_and_report(killed_and_resumed):
    out, _, stdout = killed_and_resumed
    document = json.loads((out / "study.json").read_text())
    assert [g["varied"] for g in document["geometries"]] == [{"damper_a_m": 0.03}, {"damper_a_m": 0.04}]
    for g in document["geometries"]:
        assert set(g["optimum"]["best_params"]) == {"log10_knee_stance", "ankle_stiffness_stance_nm_per_rad"}
        assert g["geometry"]["damper_a_m"] == g["varied"]["damper_a_m"]
        assert g["outcome"]["clinical"]["affected_side"] == "right" and isinstance(g["fell"], bool)
        assert f'xyz="-{g["varied"]["damper_a_m"]} 0.0 -0.441"' in Path(g["model"]).read_text()  # the damper's frame
        # The optimum walked is the job's own (the same 2 cycles): its file read back in its dimensionless form
        # (a last-bit rounding of the coefficients: measured 2.4e-12 apart; read as absolute values, it falls).
        best = g["optimum"]["best_metrics"]
        assert g["fell"] == best["fell"] and g["outcome"]["duration_s"] == best["duration_s"]
        if best["knee_mean_abs_diff_deg"] is None:  # a geometry whose optimum falls before a stride
            assert g["outcome"]["knee_mean_abs_diff_deg"] is None and g["fell"]
        else:
            assert g["outcome"]["knee_mean_abs_diff_deg"] == pytest.approx(best["knee_mean_abs_diff_deg"], rel=1e-9)
    assert any(not g["fell"] for g in document["geometries"])  # at least one geometry walks, and is compared
    costs = {g["index"]: g["optimum"]["best_cost"] for g in document["geometries"]}
    assert costs[document["best"]] == min(costs.values()) and costs[document["worst"]] == max(costs.values())
    table = (out / "table.md").read_text()
    assert table.startswith("| damper_a_m | design cost (deg) |") and table.count("\n") == 4
    assert "damper_a_m" in stdout and "report.html" in stdout
    for stem in ("outcomes_vs_damper_a_m", "fig8_best_worst", "convergence_best", "convergence_worst"):
        assert (out / "figures" / f"{stem}.png").stat().st_size > 10_000
    page = (out / "report.html").read_text()
    assert 'src="replay.html"' in page and (out / "replay.html").is_file()
    assert "http://" not in page and "https://" not in page  # opens offline


@pytest.mark.long
@SHARES_ITS_STUDY
def test_a_resume_of_another_study_is_refused(killed_and_resumed, job_file, capsys):
    out, _, _ = killed_and_resumed
    argv = study_argv(job_file, out, "--resume")
    argv[argv.index(VARY)] = "damper_a_m=0.03:0.05:2"
    refused(argv, capsys, "--vary differ(s) from the study recorded in")
    refused(study_argv(job_file, out), capsys, "is not empty", "--resume")


@pytest.mark.long
@SHARES_ITS_STUDY
def test_a_dask_cluster_and_a_job_alone_reach_the_same_optima(killed_and_resumed, job_file, tmp_path):
    distributed = pytest.importorskip("distributed")
    out = tmp_path / "dask"
    plan = plan_study(out, "hydraulic", [parse_vary(VARY)], job_file, 2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, DaskMap(cluster.scheduler_address) as dask_map:
        document = run_study(plan, dask_map, show_progress=False)
    assert optima(out) == optima(killed_and_resumed[0])
    assert document["backend"].startswith("Dask scheduler tcp://127.0.0.1:")

    alone = run_job(plan.job_for(plan.points[1]), tmp_path / "alone", SerialMap())
    in_study = json.loads((out / "geometries" / "g01_damper_a_m=0.04" / "optimisation" / "result.json").read_text())
    for key in ("best_params", "best_cost", "history", "n_evaluations"):
        assert alone[key] == in_study[key], key


@pytest.mark.long
@SHARES_ITS_STUDY
def test_the_reports_figures_load_in_a_real_browser(killed_and_resumed, images_loaded):
    loaded, total = images_loaded(killed_and_resumed[0] / "report.html")
    assert total == 4 and loaded == total


def test_a_walk_that_fell_has_no_symmetry_indices_in_the_table():
    from amputee_gait.studies.study_table import markdown_study

    def geometry(index, a, fell):
        clinical = {"walking_speed_m_s": 1.5, "step_length_symmetry_pct": 399.5, "stance_time_symmetry_pct": -51.2,
                    "min_toe_clearance_m": {"right": 0.028, "left": 0.01},
                    "peak_swing_knee_flexion_deg": {"right": 70.0, "left": 60.0}}
        return {"index": index, "varied": {"damper_a_m": a}, "fell": fell, "optimum": {"best_cost": 9.0},
                "outcome": {"knee_mean_abs_diff_deg": 10.0, "ankle_mean_abs_diff_deg": 5.0, "clinical": clinical,
                            "prosthetic_side": "right", "cycles_completed": 3 if fell else 20}}

    document = {"vary": [{"name": "damper_a_m", "values": [0.02, 0.03]}], "best": 1, "worst": 0,
                "geometries": [geometry(0, 0.02, True), geometry(1, 0.03, False)]}
    fell, walked = markdown_study(document).splitlines()[2:]
    assert "| n/a | n/a |" in fell and "399.5" not in fell and "| 1.50 |" in fell
    assert "| 399.5 | -51.2 |" in walked
