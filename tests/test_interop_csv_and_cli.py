"""The gait-lab CSV (checked against the run's own metrics), the export command, and its errors."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

from amputee_gait.cli import main
from amputee_gait.interop.gait_lab_csv import gait_lab_csv_text
from amputee_gait.interop.run_input import load_run
from amputee_gait.walking.prosthesis_walk import SHIPPED_PROSTHESES


def _read_csv(text: str):
    comments = [line[1:].strip() for line in text.splitlines() if line.startswith("#")]
    rows = list(csv.reader(line for line in text.splitlines() if not line.startswith("#")))
    header, body = rows[0], rows[1:]
    columns = {name: np.array([float(r[i]) if r[i] else np.nan for r in body]) for i, name in enumerate(header)}
    return comments, columns


def test_csv_is_stride_normalised_and_its_mean_and_sd_give_the_summarys_rms_error(short_walk_dir, ref):
    comments, columns = _read_csv(gait_lab_csv_text(load_run(short_walk_dir)))
    np.testing.assert_array_equal(columns["percent_cycle"], np.arange(101))
    summary = json.loads((short_walk_dir / "summary.json").read_text())
    strides = {side: int(next(c for c in comments if c.startswith(f"{side}_strides")).split("=")[1])
               for side in ("right", "left")}
    assert strides == summary["analysed_strides"]
    reference = np.degrees(ref.angles(np.linspace(0.0, 1.0, 101)))
    names = {"hip": "hip_flexion", "knee": "knee_flexion", "ankle": "ankle_dorsiflexion"}
    for j, (kind, name) in enumerate(names.items()):
        n = strides["right"]
        mean, sd = columns[f"right_{name}_deg_mean"], columns[f"right_{name}_deg_sd"]
        # Over n strides: mean (c - r)^2 = (mean c - r)^2 + population variance = ... + sd^2 (n - 1) / n.
        variance = np.nan_to_num(sd) ** 2 * (n - 1) / n
        rms = np.sqrt(np.mean((mean - reference[j]) ** 2 + variance))
        assert rms == pytest.approx(summary["rms_error_deg"][f"right_{kind}"], rel=1e-4)
    # Body weight is carried: the mean vertical GRF over a stride, both feet, is about m g.
    total = columns["right_grf_vertical_n_mean"].mean() + columns["left_grf_vertical_n_mean"].mean()
    assert 0.8 * 75 * 9.81 < total < 1.2 * 75 * 9.81


def test_export_command_writes_every_format(short_walk_dir, tmp_path, capsys):
    out = tmp_path / "export"
    assert main(["export", str(short_walk_dir), "--format", "opensim", "--format", "csv", "--out", str(out)]) == 0
    name = short_walk_dir.name
    expected = {f"{name}.osim", f"{name}.mot", f"{name}_grf.mot", f"{name}_external_loads.xml",
                f"{name}_gait_cycle.csv"}
    assert {p.name for p in out.iterdir()} == expected
    assert capsys.readouterr().out.count("wrote") == len(expected)


def test_export_of_a_missing_run_is_one_line_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "export"
    assert main(["export", str(tmp_path / "absent"), "--format", "csv", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "absent does not exist" in err
    assert not out.exists()


def test_export_of_a_run_whose_summary_names_no_model_path_is_one_line(short_walk_dir, tmp_path, capsys):
    import json
    import shutil

    run = tmp_path / "run"
    shutil.copytree(short_walk_dir, run)
    summary = json.loads((run / "summary.json").read_text())
    summary["model"] = 5
    (run / "summary.json").write_text(json.dumps(summary))
    out = tmp_path / "export"
    assert main(["export", str(run), "--format", "csv", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "summary.json: model = 5" in err and "Traceback" not in err
    assert not out.exists()


def test_c3d_export_without_ezc3d_names_the_extra_and_writes_nothing(short_walk_dir, tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "ezc3d", None)  # import ezc3d now raises ImportError
    out = tmp_path / "export"
    assert main(["export", str(short_walk_dir), "--format", "csv", "--format", "c3d", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and 'pip install "amputee-gait[c3d]"' in err
    assert not out.exists()


def test_importing_the_cli_loads_neither_opensim_nor_ezc3d():
    code = ("import amputee_gait, amputee_gait.cli, amputee_gait.interop.commands, sys; "
            "heavy = sorted(m for m in sys.modules if m.split('.')[0] in ('opensim', 'ezc3d')); "
            "assert not heavy, heavy")
    done = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr


def test_simulate_with_c3d_export_but_no_ezc3d_refuses_before_simulating(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "ezc3d", None)
    out = tmp_path / "walk"
    assert main(["simulate", "--out", str(out), "--cycles", "1", "--export", "c3d", "--quiet"]) == 2
    assert "amputee-gait[c3d]" in capsys.readouterr().err
    assert not out.exists()


def test_simulate_exports_into_its_folder(tmp_path):
    out = tmp_path / "walk"
    assert main(["simulate", "--out", str(out), "--cycles", "1", "--export", "opensim", "--quiet"]) == 0
    assert {"walk.osim", "walk.mot", "walk_grf.mot", "walk_external_loads.xml"} <= {p.name for p in out.iterdir()}


def test_compare_exports_the_prosthetic_walk_too(tmp_path):
    opensim = pytest.importorskip("opensim", reason='reading the export back needs pip install ".[opensim]"')
    out = tmp_path / "cmp"
    assert main(["compare", "--out", str(out), "--cycles", "1", "--prosthesis", str(SHIPPED_PROSTHESES["hydraulic"]),
                 "--export", "opensim", "--quiet"]) == 0
    model = opensim.Model(str(out / "hydraulic" / "hydraulic.osim"))
    state = model.initSystem()
    # The transfemoral model: a lighter prosthetic leg, and its knee mechanism's frames as markers.
    assert 70.0 < model.getTotalMass(state) < 74.0
    markers = model.getMarkerSet()
    assert any(markers.get(i).getName().endswith("_knee_damper_upper") for i in range(markers.getSize()))
    assert (out / "normal" / "normal.mot").is_file()
