"""A study's figures: every outcome measure against each varied field, and a heat map for two fields.

Both read ``study.json``'s document (:mod:`.geometry_study`). Lines and images
carry a ``gid`` naming what they show, as in :mod:`~amputee_gait.visualisation.figures`.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure

from .geometry_grid import shown
from .study_table import MEASURES

FELL_STYLE = {"marker": "x", "color": "tab:red", "markersize": 10, "markeredgewidth": 2, "linestyle": "none"}
HEAT_MAP_MEASURES = ("design_cost", "knee_diff", "ankle_diff")


def _value(measure, geometry: dict) -> float:
    value = measure.value(geometry)
    return math.nan if value is None else value


def _padded(low: float, high: float) -> tuple[float, float]:
    pad = 0.05 * (high - low) if high > low else 0.5 * max(abs(low), 1.0)
    return low - pad, high + pad


def outcomes_figure(document: dict, field: str) -> Figure:
    """Every measure (one panel each) against varied field ``field``.

    With more than one field varied, each combination of the others is a line
    of its own; a geometry whose walk fell is marked with a red cross.
    """
    vary = {f["name"]: f["values"] for f in document["vary"]}
    positions = {value: i for i, value in enumerate(vary[field])}
    categorical = any(isinstance(v, str) for v in vary[field])
    others = [name for name in vary if name != field]
    groups: dict[tuple, list[dict]] = {}
    for g in document["geometries"]:
        groups.setdefault(tuple(g["varied"][name] for name in others), []).append(g)

    def x(g: dict) -> float:
        return positions[g["varied"][field]] if categorical else g["varied"][field]

    fig = Figure(figsize=(13.0, 6.0), layout="constrained")
    axes = fig.subplots(2, (len(MEASURES) + 1) // 2)
    for ax, measure in zip(axes.flat, MEASURES):
        for k, (key, members) in enumerate(groups.items()):
            members = sorted(members, key=x)
            label = ", ".join(f"{name}={shown(v)}" for name, v in zip(others, key)) or None
            ax.plot([x(g) for g in members], [_value(measure, g) for g in members], marker="o", color=f"C{k}",
                    label=label, gid=f"{measure.key}_{k}")
            fell = [g for g in members if g["fell"]]
            if fell:
                ax.plot([x(g) for g in fell], [_value(measure, g) for g in fell], gid=f"{measure.key}_{k}_fell",
                        label="fell" if k == 0 else None, **FELL_STYLE)
        if all(math.isnan(_value(measure, g)) for g in document["geometries"]):
            ax.text(0.5, 0.5, "n/a: no walk has the strides\nthis measure needs", transform=ax.transAxes,
                    ha="center", va="center", color="0.4")
        ax.set_xlabel(field)
        ax.set_ylabel(measure.label)
        ax.grid(True, color="0.92")
        # The grid's values are the ticks: a study is read at those.
        ax.set_xticks(range(len(vary[field])) if categorical else vary[field], [shown(v) for v in vary[field]])
        ax.set_xlim(*_padded(0, len(vary[field]) - 1) if categorical else _padded(min(vary[field]), max(vary[field])))
    handles, labels = axes.flat[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncol=min(len(handles), 6), fontsize="small",
                   frameon=False)
    fig.suptitle(f"{document['knee']} knee, each geometry re-optimised: outcome measures against {field}")
    return fig


def heat_map_figure(document: dict) -> Figure:
    """The design cost and the knee and ankle differences over the grid of the two varied fields."""
    (fx, vx), (fy, vy) = ((f["name"], f["values"]) for f in document["vary"])
    measures = [m for m in MEASURES if m.key in HEAT_MAP_MEASURES]
    cell = {(g["varied"][fx], g["varied"][fy]): g for g in document["geometries"]}
    fig = Figure(figsize=(4.6 * len(measures), 4.2), layout="constrained")
    for ax, measure in zip(fig.subplots(1, len(measures)), measures):
        grid = np.array([[_value(measure, cell[(a, b)]) for a in vx] for b in vy])
        image = ax.imshow(np.ma.masked_invalid(grid), origin="lower", cmap="viridis_r", aspect="auto",
                          gid=f"heat_map_{measure.key}")
        for j, b in enumerate(vy):
            for i, a in enumerate(vx):
                text = "n/a" if math.isnan(grid[j, i]) else f"{grid[j, i]:.3g}"
                if cell[(a, b)]["fell"]:
                    text += "\nfell"
                # viridis_r is bright at the low end: dark text there, light text on the dark high end.
                light = not math.isnan(grid[j, i]) and image.norm(grid[j, i]) > 0.5
                ax.text(i, j, text, ha="center", va="center", fontsize="small", color="white" if light else "black")
        ax.set_xticks(range(len(vx)), [shown(v) for v in vx])
        ax.set_yticks(range(len(vy)), [shown(v) for v in vy])
        ax.set_xlabel(fx)
        ax.set_ylabel(fy)
        ax.set_title(measure.label)
        fig.colorbar(image, ax=ax, shrink=0.85)
    fig.suptitle(f"{document['knee']} knee, each geometry re-optimised (lower is closer to normal)")
    return fig
