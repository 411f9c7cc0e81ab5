"""Export a run folder in the formats of the field: ``opensim``, ``c3d``, ``csv``."""

from __future__ import annotations

from pathlib import Path

from .optional_packages import require

FORMATS = ("opensim", "c3d", "csv")


def export_run(run_dir: Path, formats, out_dir: Path) -> list[Path]:
    """Write ``run_dir`` in each of ``formats`` into ``out_dir``; return the files written.

    Each format computes its content before writing its files, and a C3D without
    ezc3d is refused before anything is written.
    """
    from .c3d_files import export_c3d
    from .gait_lab_csv import export_gait_lab_csv
    from .opensim_export import export_opensim
    from .run_input import load_run

    run = load_run(run_dir)
    if "c3d" in formats:
        require("ezc3d")  # refuse now, naming the [c3d] extra, rather than after writing the other formats
    writers = {"opensim": export_opensim, "c3d": export_c3d, "csv": export_gait_lab_csv}
    written = []
    for name in dict.fromkeys(formats):
        written += writers[name](run, out_dir)
    return written
