"""Files: trajectories (.npz, no pickle), JSON summaries and gains, written atomically.

A result file either exists complete or not at all: everything is written to a
temporary file in the destination folder and renamed over the target, so a run
killed mid-write never leaves a partial file that looks like a result.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from io import BytesIO
from pathlib import Path

import numpy as np

from .control.pd_tracking import PDTrackingParameters
from .errors import ConfigError
from .dynamics.events import GaitEvent
from .dynamics.simulation import SimulationResult

DATA_DIR = Path(__file__).resolve().parent / "data"
DEFAULT_GAINS = DATA_DIR / "default_gains.json"


def atomic_write_bytes(path: Path, payload: bytes) -> None:
    """Write ``payload`` to ``path`` via a temporary file and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        # mkstemp creates the file 0600; results are meant to be shared, so apply the umask as open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask)
        with os.fdopen(fd, "wb") as handle:
            handle.write(payload)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _jsonable(value):
    """NaN/inf become null (JSON has no NaN); numpy scalars and arrays become Python."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def write_json(path: Path, document: dict) -> None:
    """Write ``document`` as indented JSON, atomically."""
    text = json.dumps(_jsonable(document), indent=2, sort_keys=False) + "\n"
    atomic_write_bytes(Path(path), text.encode("utf-8"))


def read_json(path: Path, what: str) -> dict:
    """Read a JSON object, with an error naming the file if it is missing or broken."""
    path = Path(path)
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{what} file {path} does not exist") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{what} file {path} is not valid JSON: {exc}") from None
    if not isinstance(document, dict):
        raise ConfigError(f"{what} file {path} must hold a JSON object")
    return document


def save_trajectory(path: Path, result: SimulationResult) -> None:
    """Write the recorded walk as .npz (loadable with ``allow_pickle=False``).

    Keys: ``t`` (T,), ``q``/``v``/``tau`` (T, nq), ``grf`` (T, 2, 2) [right, left] x
    [forward x, vertical z] in N, ``joint_names`` (nq,), ``event_time_s``,
    ``event_side``, ``event_kind``, ``dt_s``, ``status``.
    """
    buffer = BytesIO()
    np.savez_compressed(
        buffer,
        t=result.t,
        q=result.q,
        v=result.v,
        tau=result.tau,
        grf=result.grf,
        joint_names=np.array(result.joint_names),
        event_time_s=np.array([e.time_s for e in result.events], dtype=float),
        event_side=np.array([e.side for e in result.events], dtype="<U5"),
        event_kind=np.array([e.kind for e in result.events], dtype="<U11"),
        dt_s=np.array(result.dt_s),
        status=np.array(result.status),
        reason=np.array(result.reason),
    )
    atomic_write_bytes(Path(path), buffer.getvalue())


def load_trajectory(path: Path) -> SimulationResult:
    """Read a trajectory written by :func:`save_trajectory`."""
    path = Path(path)
    if path.is_dir():
        path = path / "trajectory.npz"
    try:
        with np.load(path, allow_pickle=False) as f:
            events = [
                GaitEvent(float(t), str(s), str(k))
                for t, s, k in zip(f["event_time_s"], f["event_side"], f["event_kind"])
            ]
            return SimulationResult(
                t=f["t"], q=f["q"], v=f["v"], tau=f["tau"], grf=f["grf"],
                joint_names=tuple(str(n) for n in f["joint_names"]), events=events,
                status=str(f["status"]), reason=str(f["reason"]), dt_s=float(f["dt_s"]),
            )
    except FileNotFoundError:
        raise ConfigError(f"no trajectory at {path}; run `amputee-gait simulate --out DIR` first") from None
    except (KeyError, ValueError, OSError) as exc:
        raise ConfigError(f"{path} is not a trajectory written by amputee-gait ({exc})") from None


def load_gains(path: Path | None = None) -> PDTrackingParameters:
    """Controller parameters from a gains file (default: the shipped gains).

    A gains file is JSON with a ``controller`` object as written by
    :meth:`PDTrackingParameters.to_dict` (other keys, e.g. provenance, are kept
    for the reader and ignored here).
    """
    path = Path(path) if path is not None else DEFAULT_GAINS
    document = read_json(path, "gains")
    if "controller" not in document:
        raise ConfigError(f"gains file {path} has no 'controller' object")
    return PDTrackingParameters.from_dict(document["controller"], source=f"gains file {path}")


def save_gains(path: Path, parameters: PDTrackingParameters, provenance: dict) -> None:
    """Write a gains file that :func:`load_gains` (and ``simulate --gains``) reads."""
    write_json(Path(path), {"controller": parameters.to_dict(), "provenance": provenance})
