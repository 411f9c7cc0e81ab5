"""Write the normal 7-segment biped URDF for a subject (default 75 kg, 1.80 m).

    python tools/generate_normal_urdf.py                      # -> urdf/normal.urdf
    python tools/generate_normal_urdf.py --mass-kg 60 --height-m 1.65 --out my.urdf

The segment parameters are Dempster's via Winter (2009), carried in
``amputee_gait.model.anthropometry`` and checked against ``../shared/data/`` by the tests.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from amputee_gait.errors import AmputeeGaitError
from amputee_gait.model.anthropometry import Subject
from amputee_gait.model.normal_urdf import build_normal_robot, write_urdf

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "urdf" / "normal.urdf"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mass-kg", type=float, default=75.0, help="body mass in kg (default 75)")
    parser.add_argument("--height-m", type=float, default=1.80, help="standing height in m (default 1.80)")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"output URDF (default {DEFAULT_OUT})")
    args = parser.parse_args(argv)
    try:
        robot = build_normal_robot(Subject(mass_kg=args.mass_kg, height_m=args.height_m))
    except AmputeeGaitError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    write_urdf(robot, args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
