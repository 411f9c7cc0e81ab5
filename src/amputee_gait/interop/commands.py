"""The ``export`` subcommand, and the ``--export`` option that ``simulate`` and ``compare`` share.

Registering them imports nothing heavy: the exporters load in the handlers.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .export import FORMATS


def add_export_option(parser: argparse.ArgumentParser) -> None:
    """``--export FORMAT`` (repeatable): also write each walk folder in FORMAT, into that folder."""
    parser.add_argument("--export", action="append", choices=FORMATS, default=[], metavar="FORMAT",
                        help=f"also export each walk into its folder: {', '.join(FORMATS)} (repeatable)")


def check_export_formats(formats) -> None:
    """Refuse, before any walk is simulated, an export whose optional package is missing."""
    if "c3d" in formats:
        from .optional_packages import require

        require("ezc3d")


def export_walks(run_dirs, formats) -> list[Path]:
    """Export every folder of ``run_dirs`` into itself in ``formats``; return the files written."""
    if not formats:  # the usual case: the exporters import yourdfpy and trimesh (0.5 s), for nothing
        return []
    from .export import export_run

    return [path for run_dir in run_dirs for path in export_run(run_dir, formats, run_dir)]


def add_export_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``export RUN_DIR --format {opensim,c3d,csv} --out DIR``."""
    p = subparsers.add_parser(
        "export",
        help="write a run folder for OpenSim (.osim, .mot, ExternalLoads), as a C3D, or as a gait-lab CSV",
        description="Write a run folder (from simulate or compare) in the formats of the field. opensim: "
        "NAME.osim (the model), NAME.mot (coordinates, degrees), NAME_grf.mot and NAME_external_loads.xml; "
        'c3d: NAME.c3d (needs pip install "amputee-gait[c3d]"); csv: NAME_gait_cycle.csv.',
    )
    p.add_argument("run", type=Path, metavar="RUN_DIR", help="folder holding trajectory.npz and summary.json")
    p.add_argument("--format", action="append", choices=FORMATS, required=True, dest="formats",
                   help="opensim, c3d or csv (repeatable)")
    p.add_argument("--out", type=Path, required=True, help="output folder")
    p.set_defaults(handler=run_export)
    return p


def run_export(args) -> int:
    from .export import export_run

    for path in export_run(args.run, args.formats, args.out):
        print(f"wrote {path}")
    return 0
