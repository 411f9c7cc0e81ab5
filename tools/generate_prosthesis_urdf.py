"""Write a transfemoral-amputee variant of the normal biped URDF.

    python tools/generate_prosthesis_urdf.py                     # -> urdf/transfemoral.urdf
    python tools/generate_prosthesis_urdf.py --side left --pylon-length-m 0.40 \\
        --knee-unit-mass-kg 1.0 --damper-a-m 0.04 --out my_prosthesis.urdf

Every field of ``amputee_gait.model.prosthesis_urdf.ProsthesisGeometry`` is a flag
(inertial parameters and the knee mechanism's attachment geometry); the result
runs through ``amputee-gait compare --model FILE`` without code changes.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from amputee_gait.errors import AmputeeGaitError
from amputee_gait.model.prosthesis_urdf import ProsthesisGeometry, write_prosthesis_urdf

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", type=Path, default=ROOT / "urdf" / "normal.urdf", help="normal model to edit")
    parser.add_argument("--out", type=Path, default=ROOT / "urdf" / "transfemoral.urdf", help="output URDF")
    defaults = ProsthesisGeometry()
    for f in dataclasses.fields(ProsthesisGeometry):
        flag = "--" + f.name.replace("_", "-")
        if f.name == "side":
            parser.add_argument(flag, choices=("right", "left"), default=defaults.side, help="prosthetic leg")
        else:
            default = getattr(defaults, f.name)
            parser.add_argument(flag, type=float, default=default, help=f"default {default}")
    args = parser.parse_args(argv)
    values = {f.name: getattr(args, f.name) for f in dataclasses.fields(ProsthesisGeometry)}
    try:
        write_prosthesis_urdf(args.base, args.out, ProsthesisGeometry(**values))
    except AmputeeGaitError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
