"""A study's outcome measures per geometry, as the figures plot them and the table lists them.

Each measure reads one geometry's entry of ``study.json``: its optimum's design
cost, its walk's knee and ankle differences from normal and clinical measures
(:mod:`~amputee_gait.gait.clinical_measures`; P is the prosthetic side). A
figure that cannot be computed (a walk that fell before a stride) is None, and so
is a symmetry index of a walk that fell: its last steps are the fall's (a step SI
of 400 % in a study of hydraulic lever arms), not the gait's.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from ..walking.runs import format_number
from .geometry_grid import shown


@dataclass(frozen=True)
class Measure:
    """One outcome measure of a geometry.

    Attributes:
        key: its name in figures' gids and file names.
        label: axis label, with its unit.
        column: table header, with its unit.
        read: the value from the geometry's ``study.json`` entry (None if missing).
        fmt: its format in the table.
        steady: only a walk that did not fall has it.
    """

    key: str
    label: str
    column: str
    read: Callable[[dict], float | None]
    fmt: str
    steady: bool = False

    def value(self, geometry: dict) -> float | None:
        """The geometry's value, None where it has none."""
        return None if self.steady and geometry["fell"] else self.read(geometry)


def _number(value) -> float | None:
    return None if value is None or not math.isfinite(value) else float(value)


def _clinical(name: str, per_side: bool = False, scale: float = 1.0):
    def read(geometry: dict) -> float | None:
        outcome = geometry["outcome"]
        value = outcome["clinical"][name]
        if per_side:
            value = value[outcome["prosthetic_side"]]
        value = _number(value)
        return None if value is None else scale * value
    return read


MEASURES = (
    Measure("design_cost", "design cost (deg)", "design cost (deg)",
            lambda g: _number(g["optimum"]["best_cost"]), ".2f"),
    Measure("knee_diff", "prosthetic knee vs normal (deg)", "knee diff (deg)",
            lambda g: _number(g["outcome"]["knee_mean_abs_diff_deg"]), ".1f"),
    Measure("ankle_diff", "prosthetic ankle vs normal (deg)", "ankle diff (deg)",
            lambda g: _number(g["outcome"]["ankle_mean_abs_diff_deg"]), ".1f"),
    Measure("speed", "walking speed (m/s)", "speed (m/s)", _clinical("walking_speed_m_s"), ".2f"),
    Measure("step_si", "step length SI (%)", "step SI (%)", _clinical("step_length_symmetry_pct"), ".1f", True),
    Measure("stance_si", "stance time SI (%)", "stance SI (%)", _clinical("stance_time_symmetry_pct"), ".1f", True),
    Measure("toe_clearance", "toe clearance P (mm)", "toe clearance P (mm)",
            _clinical("min_toe_clearance_m", per_side=True, scale=1e3), ".0f"),
    Measure("swing_knee_peak", "swing knee peak P (deg)", "swing knee peak P (deg)",
            _clinical("peak_swing_knee_flexion_deg", per_side=True), ".0f"),
)


def study_header(document: dict) -> tuple[str, ...]:
    return (*(f["name"] for f in document["vary"]), *(m.column for m in MEASURES), "cycles", "fell")


def study_rows(document: dict) -> list[tuple[str, ...]]:
    """One row per geometry, in grid order: its varied values, every measure, cycles walked, fell."""
    rows = []
    for g in document["geometries"]:
        mark = " (best)" if g["index"] == document["best"] else " (worst)" if g["index"] == document["worst"] else ""
        values = [shown(g["varied"][f["name"]]) for f in document["vary"]]
        values[0] += mark
        rows.append((*values, *(format_number(m.value(g), m.fmt) for m in MEASURES),
                     str(g["outcome"]["cycles_completed"]), "yes" if g["fell"] else "no"))
    return rows


def markdown_study(document: dict) -> str:
    """The study's table in Markdown (``DIR/table.md``, the README's)."""
    header = study_header(document)
    rows = [header, ("---",) * len(header), *study_rows(document)]
    return "\n".join("| " + " | ".join(row) + " |" for row in rows) + "\n"


def format_study(document: dict) -> str:
    """The study's table in fixed-width text (printed by the command)."""
    rows = [study_header(document), *study_rows(document)]
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(cell.rjust(w) for cell, w in zip(row, widths)) for row in rows]
    lines.insert(1, "-" * len(lines[0]))
    return "\n".join(lines)
