"""Importing the package and its CLI stays cheap: Meshcat, matplotlib and the exporters load only when a command needs them."""

from __future__ import annotations

import subprocess
import sys


def test_package_and_cli_import_neither_meshcat_nor_matplotlib():
    code = (
        "import amputee_gait, amputee_gait.cli, amputee_gait.visualisation, amputee_gait.visualisation.commands, sys; "
        "heavy = sorted(m for m in sys.modules if m.split('.')[0] in ('meshcat', 'matplotlib')); "
        "assert not heavy, heavy"
    )
    done = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr


def test_simulate_without_export_loads_no_exporter(tmp_path):
    # The OpenSim exporter pulls in yourdfpy and trimesh (0.5 s); simulate must not pay for them unasked.
    code = (
        "import sys; from amputee_gait.cli import main; "
        f"assert main(['simulate', '--cycles', '1', '--out', {str(tmp_path)!r}, '--quiet']) == 0; "
        "heavy = sorted(m for m in sys.modules if m.split('.')[0] in ('yourdfpy', 'trimesh', 'matplotlib', 'meshcat')); "
        "assert not heavy, heavy"
    )
    done = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
