"""Maintainers: rewrite the shipped models, urdf/normal.urdf and urdf/transfemoral.urdf, with the package's generators.

    python tools/regenerate_shipped_models.py

Run it after changing the anthropometry or the prosthesis defaults, and commit
the files (the tests regenerate them and compare bytes). Users write their own
models with ``amputee-gait model normal|prosthesis --out FILE``, which never
replaces a file without ``--force``; this script does so on purpose.
"""

from __future__ import annotations

import sys
from pathlib import Path

from amputee_gait.cli import main as cli

URDF_DIR = Path(__file__).resolve().parents[1] / "urdf"


def main() -> int:
    normal, transfemoral = URDF_DIR / "normal.urdf", URDF_DIR / "transfemoral.urdf"
    return (cli(["model", "normal", "--out", str(normal), "--force"])
            or cli(["model", "prosthesis", "--base", str(normal), "--out", str(transfemoral), "--force"]))


if __name__ == "__main__":
    sys.exit(main())
