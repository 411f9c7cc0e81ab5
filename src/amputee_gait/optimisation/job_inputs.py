"""The content hashes a job's identity includes: every file it reads, and the package's own source.

A job's parsed TOML names its model, reference and gains by path; the files
behind those paths can change between a kill and a ``--resume`` (an edited
URDF, a re-fitted reference, new gains), and so can the code that computes the
cost. Any of them changing would mix costs of two different problems in one
log, so :mod:`.run_folder` records these hashes and refuses a resume when one
differs.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from ..gait.reference import DATA_DIR as REFERENCE_DATA_DIR
from ..gait.reference import SHIPPED as SHIPPED_REFERENCES
from ..model.gait_model import resolve_model_path

PACKAGE_DIR = Path(__file__).resolve().parents[1]


def file_sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def source_sha256() -> str:
    """Hash of the installed package's Python source: every ``.py`` file's relative path and bytes."""
    digest = hashlib.sha256()
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        digest.update(path.relative_to(PACKAGE_DIR).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


def model_file(model: str) -> Path:
    """The URDF behind a shipped model name or a path."""
    return resolve_model_path(model)


def reference_file(reference: str) -> Path:
    """The file behind a shipped reference name (its fitted JSON) or a reference file's path."""
    return REFERENCE_DATA_DIR / SHIPPED_REFERENCES[reference] if reference in SHIPPED_REFERENCES else Path(reference)


def input_record(files: dict[str, Path]) -> dict[str, dict[str, str]]:
    """``{what: {"path": ..., "sha256": ...}}`` for the files a job reads."""
    return {what: {"path": str(path), "sha256": file_sha256(path)} for what, path in sorted(files.items())}


def changed_inputs(recorded: dict | None, current: dict[str, dict[str, str]]) -> list[str]:
    """A sentence per input that differs between a recorded and the current :func:`input_record`."""
    recorded = recorded if isinstance(recorded, dict) else {}
    changes = []
    for what in sorted(set(recorded) | set(current)):
        before, now = recorded.get(what), current.get(what)
        if before == now:
            continue
        if before is None or now is None:
            changes.append(f"the job {'no longer reads' if now is None else 'now reads'} a {what} file")
        elif before.get("path") != now["path"]:
            changes.append(f"the {what} file was {before.get('path')}, it is now {now['path']}")
        else:
            changes.append(f"the {what} file {now['path']} changed (sha256 {str(before.get('sha256'))[:12]}... "
                           f"then, {now['sha256'][:12]}... now)")
    return changes
