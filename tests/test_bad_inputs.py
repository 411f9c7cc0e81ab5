"""A corpus of bad inputs: each is refused with exit code 2, one line naming the file and the field, no
traceback, and nothing written.

The commands run in-process through ``cli.main`` (fast); only behaviour that
needs a real process (signals) runs a subprocess, in test_replay_signals.py.
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import pytest

from amputee_gait.cli import main
from amputee_gait.io import DEFAULT_GAINS, load_gains_file
from amputee_gait.prosthesis_walk import SHIPPED_PROSTHESES, load_prosthesis_parameters

GAINS = json.loads(DEFAULT_GAINS.read_text())
PROSTHESIS = json.loads(SHIPPED_PROSTHESES["hydraulic"].read_text())


def refused(argv: list[str], capsys, *needles: str) -> str:
    """Run ``argv``; assert exit code 2, one line on stderr holding every needle, no traceback."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err, err
    assert err.count("\n") == 1 and err.startswith("error: "), err
    for needle in needles:
        assert needle in err, (needle, err)
    return err


def _edit(document: dict, path: str, value) -> dict:
    """A deep copy of ``document`` with dotted ``path`` set to ``value`` (deleted if value is ...)."""
    document = copy.deepcopy(document)
    *parents, last = path.split(".")
    node = document
    for key in parents:
        node = node[key]
    if value is ...:
        del node[last]
    else:
        node[last] = value
    return document


GAINS_CASES = [
    ("controller.gains.damping_nm_s_per_rad", ..., "controller.gains.damping_nm_s_per_rad is missing"),
    ("controller.hat_pitch_target_rad", math.nan, "controller.hat_pitch_target_rad = nan"),
    ("controller.balance_velocity_gain_rad_s_per_m", math.nan, "controller.balance_velocity_gain_rad_s_per_m = nan"),
    ("controller.swing_extra_rad", [0.1, math.nan, 0.0], "controller.swing_extra_rad"),
    ("controller.swing_extra_rad", [0.1, 0.0], "controller.swing_extra_rad"),
    ("controller.phase_reset", "no", "controller.phase_reset = 'no': expected true or false"),
    ("controller.phase_reset", 0, "controller.phase_reset = 0"),
    ("controller.gains.stiffness_nm_per_rad", [-1.0] * 7, "controller.gains.stiffness_nm_per_rad"),
    ("controller.gains.stiffness_nm_per_rad", [True] * 7, "controller.gains.stiffness_nm_per_rad"),
    ("controller.hat_mode", "hands", "controller.hat_mode = 'hands': expected one of 'residual', 'stance_hip'"),
    ("controller.cycle_s", 0.1, "controller.cycle_s = 0.1: expected a finite number in [0.3, 5] s or null"),
    ("controller.hat_gain", 3.0, "controller.hat_gain: unknown key"),
    ("controller.gains.k_hip", 3.0, "controller.gains.k_hip: unknown key"),
    ("gains_version", 2, "gains_version: unknown top-level key"),
    ("controller", ..., "controller is missing"),
    ("controller", [1, 2], "controller = [1, 2]: expected an object"),
    ("extends", "no_such_base.json", "extends = 'no_such_base.json'"),
    ("extends", 3, "extends = 3"),
]


@pytest.mark.parametrize(("key", "value", "message"), GAINS_CASES, ids=[f"{c[0]}={c[1]!r}" for c in GAINS_CASES])
def test_a_bad_gains_file_is_refused(tmp_path, capsys, key, value, message):
    gains = tmp_path / "gains.json"
    gains.write_text(json.dumps(_edit(GAINS, key, value)))
    out = tmp_path / "out"
    refused(["simulate", "--gains", str(gains), "--out", str(out), "--quiet"], capsys, f"gains file {gains}",
            message)
    assert not out.exists()


PROSTHESIS_CASES = [
    ("prosthesis.knee_stance", ..., "prosthesis.knee_stance is missing"),
    ("prosthesis.knee_swing", -5.0, "prosthesis.knee_swing = -5.0: expected a finite number in [0, 1e+08]"),
    # The old range check skipped every name ending in _rad, which also matched these.
    ("prosthesis.ankle_stiffness_stance_nm_per_rad", -1.0, "prosthesis.ankle_stiffness_stance_nm_per_rad = -1.0"),
    ("prosthesis.ankle_damping_swing_nm_s_per_rad", -1.0, "prosthesis.ankle_damping_swing_nm_s_per_rad = -1.0"),
    ("prosthesis.stop_stiffness_nm_per_rad", -3000.0, "prosthesis.stop_stiffness_nm_per_rad = -3000.0"),
    ("prosthesis.stop_damping_nm_s_per_rad", -30.0, "prosthesis.stop_damping_nm_s_per_rad = -30.0"),
    ("prosthesis.ankle_rest_rad", math.nan, "prosthesis.ankle_rest_rad = nan"),
    ("prosthesis.ankle_rest_rad", 3.0, "prosthesis.ankle_rest_rad = 3.0: expected a finite number in [-0.6, 0.6]"),
    ("prosthesis.knee", "pneumatic", "prosthesis.knee = 'pneumatic': expected one of 'hydraulic'"),
    ("prosthesis.knee_stance", True, "prosthesis.knee_stance = true"),
    ("prosthesis.knee_stance", "1e5", "prosthesis.knee_stance = '1e5'"),
    ("prosthesis.friction_regularisation_rad_s", 0.0, "prosthesis.friction_regularisation_rad_s = 0.0"),
    ("prosthesis.stance_off_n", 80.0, "prosthesis.stance_off_n = 80: expected a force below stance_on_n = 50 N"),
    ("prosthesis.knee_damping", 1.0, "prosthesis.knee_damping: unknown key"),
    ("design", "x", "design: unknown top-level key"),
    ("prosthesis", ..., "prosthesis is missing"),
]


@pytest.mark.parametrize(("key", "value", "message"), PROSTHESIS_CASES,
                         ids=[f"{c[0]}={c[1]!r}" for c in PROSTHESIS_CASES])
def test_a_bad_prosthesis_file_is_refused(tmp_path, capsys, key, value, message):
    prosthesis = tmp_path / "prosthesis.json"
    prosthesis.write_text(json.dumps(_edit(PROSTHESIS, key, value)))
    out = tmp_path / "out"
    refused(["compare", "--prosthesis", str(prosthesis), "--out", str(out), "--cycles", "2", "--quiet"], capsys,
            f"prosthesis file {prosthesis}", message)
    assert not out.exists()


def test_a_partial_file_must_name_its_base_and_records_what_it_filled(tmp_path):
    partial = tmp_path / "softer_ankle.json"
    partial.write_text(json.dumps({"extends": "hydraulic", "prosthesis": {"ankle_rest_rad": 0.05}}))
    params, completion = load_prosthesis_parameters(partial)
    shipped, _ = load_prosthesis_parameters(SHIPPED_PROSTHESES["hydraulic"])
    assert params.ankle_rest_rad == 0.05
    assert params.knee_stance == shipped.knee_stance
    assert completion["extends"] == str(SHIPPED_PROSTHESES["hydraulic"])
    assert "prosthesis.knee_stance" in completion["filled_from_base"]
    assert "prosthesis.ankle_rest_rad" not in completion["filled_from_base"]
    # A base of its own: a relative path, completed key by key inside nested tables.
    gains = tmp_path / "gains.json"
    gains.write_text(json.dumps({"extends": "default", "controller": {"gains": {"damping_nm_s_per_rad": [1.0] * 7}}}))
    child = tmp_path / "child.json"
    child.write_text(json.dumps({"extends": "gains.json", "controller": {"phase_reset": True}}))
    params, completion = load_gains_file(child)
    default, _ = load_gains_file()
    assert params.phase_reset is True and params.gains.damping_nm_s_per_rad == (1.0,) * 7
    assert params.gains.stiffness_nm_per_rad == default.gains.stiffness_nm_per_rad
    assert completion == {"extends": str(gains), "filled_from_base": [
        "controller.gains.stiffness_nm_per_rad", "controller.gains.damping_nm_s_per_rad", "controller.hat_mode",
        "controller.hat_pitch_target_rad",
        "controller.swing_extra_rad", "controller.balance_velocity_gain_rad_s_per_m",
        "controller.balance_nominal_speed_m_s", "controller.cycle_s"]}


def test_files_extending_each_other_in_a_circle_are_refused(tmp_path, capsys):
    (tmp_path / "a.json").write_text(json.dumps({"extends": "b.json", "controller": {}}))
    (tmp_path / "b.json").write_text(json.dumps({"extends": "a.json", "controller": {}}))
    refused(["simulate", "--gains", str(tmp_path / "a.json"), "--out", str(tmp_path / "out"), "--quiet"], capsys,
            "in a circle")
    assert not (tmp_path / "out").exists()


def test_the_shipped_files_are_complete(tmp_path):
    for path in (DEFAULT_GAINS, *SHIPPED_PROSTHESES.values()):
        loader = load_gains_file if path == DEFAULT_GAINS else load_prosthesis_parameters
        assert loader(path)[1] == {}, path


def test_the_knee_kinds_declared_are_the_kernels(tmp_path):
    from amputee_gait.controllers import knee, parameter_declarations

    assert parameter_declarations.KNEE_KINDS == knee.KNEE_KINDS


def test_the_parameter_documentation_is_generated_from_the_declaration():
    import importlib.util

    tool = Path(__file__).resolve().parents[1] / "tools" / "generate_parameter_docs.py"
    spec = importlib.util.spec_from_file_location("_tool_parameter_docs", tool)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.DEFAULT_OUT.read_text(encoding="utf-8") == module.parameter_docs(), (
        "docs/parameter_files.md is stale: run python tools/generate_parameter_docs.py")
