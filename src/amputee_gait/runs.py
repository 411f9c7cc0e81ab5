"""The normal walk as the CLI runs it: load everything, simulate, write results, summarise."""

from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import asdict
from pathlib import Path

from . import __version__
from .io import DEFAULT_GAINS, load_gains, save_trajectory, write_json
from .metrics import compute_metrics
from .model import load_model
from .reference import load_reference
from .walk import simulate_walk, walk_options


def run_normal_walk(
    out_dir: Path,
    model="normal",
    gains: Path | None = None,
    reference="winter1991",
    cycles: int = 10,
    dt_s: float | None = None,
    show_progress: bool = True,
) -> dict:
    """Simulate ``cycles`` gait cycles of the normal walk; write trajectory.npz and summary.json."""
    gait_model = load_model(model)
    ref = load_reference(reference)
    parameters = load_gains(gains)
    cycle_s = parameters.cycle_s or ref.cycle_s
    options = walk_options(cycles, cycle_s, dt_s)
    with progress_bar(options.duration_s, show_progress, "simulating") as update:
        result = simulate_walk(gait_model, ref, parameters, options, progress=update)
    metrics = compute_metrics(result, ref, gait_model.total_mass_kg)
    summary = {
        "fell": result.fell,
        "status": result.status,
        "reason": result.reason,
        "duration_s": result.duration_s,
        "cycles_requested": cycles,
        "cycles_completed": metrics.cycles_completed,
        "mean_speed_m_s": metrics.mean_speed_m_s,
        "stride_time_s": metrics.stride_time_s,
        "rms_error_deg": metrics.rms_error_deg,
        "mean_abs_error_deg": metrics.mean_abs_error_deg,
        "residual_hat_rms_nm": metrics.residual_hat_rms_nm,
        "peak_vertical_grf_bw": metrics.peak_vertical_grf_bw,
        "vertical_grf_correlation": metrics.vertical_grf_correlation,
        "stride_variability_deg": metrics.stride_variability_deg,
        "hat_mode": parameters.hat_mode,
        "analysed_strides": metrics.analysed_strides,
        "model": str(gait_model.path),
        "reference": ref.name,
        "gains": str(gains or DEFAULT_GAINS),
        "controller": asdict(parameters),
        "dt_s": options.dt_s,
        "amputee_gait_version": __version__,
    }
    out_dir = Path(out_dir)
    save_trajectory(out_dir / "trajectory.npz", result)
    write_json(out_dir / "summary.json", summary)
    return summary


@contextmanager
def progress_bar(total: float, enabled: bool, label: str, unit: str = "sim s"):
    """Yield ``update(done)`` for a tqdm bar (default over simulated seconds); silent off a terminal."""
    from tqdm import tqdm

    fmt = "{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} " + unit + " [{elapsed}<{remaining}]"
    with tqdm(total=round(total, 1), desc=label, disable=None if enabled else True, leave=False,
              bar_format=fmt) as bar:
        yield lambda done: bar.update(max(0.0, round(done, 1) - bar.n))


def format_number(x, fmt: str) -> str:
    """``x`` formatted, or ``n/a`` for a missing (None or NaN) figure."""
    return "n/a" if x is None or math.isnan(x) else format(x, fmt)


def format_summary(summary: dict) -> str:
    """A short human-readable table of a walk's summary."""
    num = format_number
    lines = [
        f"status            {summary['status']}" + (f" ({summary['reason']})" if summary["reason"] else ""),
        f"cycles completed  {summary['cycles_completed']} of {summary['cycles_requested']}",
        f"mean speed        {num(summary['mean_speed_m_s'], '.3f')} m/s",
        f"stride time       {num(summary['stride_time_s'], '.3f')} s",
        "HAT held by       " + ("a residual torque from the world (hat_mode = residual)"
                                 if summary.get("hat_mode") == "residual" else "the hips: no world torque"),
        f"residual HAT      {num(summary['residual_hat_rms_nm'], '.1f')} N*m RMS",
        f"peak vertical GRF {num(summary['peak_vertical_grf_bw'], '.2f')} BW",
        "RMS error (deg)   " + "  ".join(f"{k} {num(v, '.1f')}" for k, v in summary["rms_error_deg"].items()),
    ]
    return "\n".join(lines)
