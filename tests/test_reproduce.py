"""``amputee-gait reproduce`` on the shipped defaults: the report, its figures in a real browser."""

from __future__ import annotations

import json
import re
import shutil
import subprocess

import pytest

from amputee_gait.cli import main
from amputee_gait.prosthesis_walk import SHIPPED_PROSTHESES


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    assert main(["reproduce", "--out", str(out), "--cycles", "3", "--quiet"]) == 0
    return out


def test_the_study_writes_the_comparison_and_every_walk(study):
    comparison = json.loads((study / "comparison.json").read_text())
    assert set(comparison["prostheses"]) == set(SHIPPED_PROSTHESES)
    for knee, entry in comparison["prostheses"].items():
        assert entry["knee"] == knee
        assert (study / knee / "trajectory.npz").is_file()
    assert (study / "normal" / "trajectory.npz").is_file()
    assert comparison["paper"]["knee_mean_abs_diff_deg"] == {"hydraulic": 5.9, "elastic": 11.6, "friction": 13.2}


def test_the_report_links_its_figures_replay_and_table(study):
    page = (study / "report.html").read_text()
    images = re.findall(r'<img src="([^"]+)"', page)
    assert len(images) >= 8
    for src in images:
        assert (study / src).is_file() and (study / src).stat().st_size > 10_000
    assert 'src="replay.html"' in page and (study / "replay.html").is_file()
    assert "Fig. 8" in page and "5.9" in page
    assert "http://" not in page and "https://" not in page  # opens offline


def _chromium():
    return shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.skipif(_chromium() is None, reason="chromium is not installed (CI installs it: see .ci/run)")
def test_the_reports_images_load_in_a_real_browser(study, tmp_path):
    dom = subprocess.run(
        [_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run",
         f"--user-data-dir={tmp_path / 'profile'}", "--virtual-time-budget=15000", "--dump-dom",
         (study / "report.html").as_uri()],
        capture_output=True, text=True, timeout=120, check=True,
    ).stdout
    match = re.search(r'data-images-loaded="(\d+)/(\d+)"', dom)
    assert match, "the report's load handler did not run"
    loaded, total = map(int, match.groups())
    assert total >= 8 and loaded == total
