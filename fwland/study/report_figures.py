"""The sweep reports' heat maps: one PNG per airframe, airspeed path and :data:`HEATMAPS` entry,
over the two swept parameters, PX4 default (star) and recommendation (circle) marked. Needs the
``plot`` extra (:mod:`fwland.io.plotting`); without it the CSVs are still written."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fwland.io.atomic import atomic_open
from fwland.io.plotting import have_matplotlib, pyplot
from fwland.study.plan import SweepPlan

#: Heat maps: (aggregate column, scenario table it is read from, title, colour-bar label);
#: the landing delay comes from the approach runs (as in the recommendation), if swept.
HEATMAPS: tuple[tuple[str, str, str, str], ...] = (
    ("landing_delay_p95_s", "approach", "p95 landing delay (approach runs)", "s"),
    ("false_landed_rate", "all", "false-landed rate (all runs)", "fraction of runs"),
    ("takeoff_delay_p95_s", "all", "p95 takeoff delay after release", "s"),
)


def write_heatmap(
    path: Path,
    title: str,
    label: str,
    grid_names: Sequence[str],
    axes: Sequence[Sequence[float]],
    z: Any,
    default_xy: Sequence[float] | None,
    recommended_xy: Sequence[float] | None,
) -> None:
    """One heat map of ``z`` (``(len(axes[0]), len(axes[1]))``) over two swept parameters.

    The first grid parameter is on the y axis, the second on the x axis; the PX4 default is a
    white star, the recommendation a red circle. matplotlib (Agg) is imported here only.
    """
    plt = pyplot("heat maps")
    y, x = np.asarray(axes[0], float), np.asarray(axes[1], float)
    data = np.ma.masked_invalid(np.asarray(z, dtype=float).reshape(len(y), len(x)))
    fig, ax = plt.subplots(figsize=(6.4, 5.0), dpi=100)
    try:
        mesh = ax.pcolormesh(_edges(x), _edges(y), data, cmap="viridis", shading="flat")
        fig.colorbar(mesh, ax=ax, label=label)
        marks = (  # PX4 default: white star; recommendation: red circle
            (default_xy, "*", {"ms": 16, "mfc": "white", "mec": "black", "label": "PX4 default"}),
            (recommended_xy, "o", {"ms": 11, "mfc": "none", "mec": "red", "mew": 2.5,
                                   "label": "recommended"}),
        )  # fmt: skip
        for xy, fmt, style in marks:
            if xy is not None:
                ax.plot(xy[1], xy[0], fmt, **style)
        ax.set_xlabel(grid_names[1])
        ax.set_ylabel(grid_names[0])
        ax.set_title(title, fontsize=10)
        ax.legend(loc="upper right", fontsize=8, framealpha=0.8)
        fig.tight_layout()
        with atomic_open(path, "wb") as f:
            fig.savefig(f, format="png", metadata={"Software": None})
    finally:
        plt.close(fig)


def _edges(c: Any) -> Any:
    c = np.asarray(c, dtype=float)
    if c.size == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5])
    mid = (c[1:] + c[:-1]) / 2
    return np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]])


def write_heatmaps(
    plan: SweepPlan,
    airframe: str,
    path_name: str,
    tables: Mapping[str, Mapping[str, Any]],
    rec_index: int,
) -> list[Path]:
    """The HEATMAPS of one airframe and airspeed path (two swept parameters only)."""
    if len(plan.grid_names) != 2 or not have_matplotlib():
        return []
    n = plan.n_grid
    out = []
    for col, source, title, label in HEATMAPS:
        z = np.asarray(tables.get(source, tables["all"])[col], dtype=float)[:n]
        if not np.isfinite(z).any():
            continue  # e.g. takeoff delay of an airframe without hand launches
        z = np.where(np.isinf(z), np.nan, z)
        head = f"{airframe} ({path_name} airspeed, {plan.config.profile}): {title}"
        if col.endswith("_s"):
            head += "\nblank = missed detections (infinite)"
        target = plan.output_dir / f"{airframe}_{path_name}_{col}.png"
        write_heatmap(
            target,
            head,
            label,
            plan.grid_names,
            plan.grid_axes,
            z,
            plan.default_values,
            plan.point_values[rec_index],
        )
        out.append(target)
    return out


def heatmap_note(plan: SweepPlan, written: Sequence[Path] | None = None) -> str:
    """Why heat maps were or were not written (for the JSON sidecar); ``written``: the heat
    maps the airframe's reports did write (none: no successful run had a finite value)."""
    if len(plan.grid_names) != 2:
        return f"skipped: heat maps need exactly two swept parameters, got {len(plan.grid_names)}"
    if not have_matplotlib():
        return 'skipped: matplotlib is not installed (pip install "fwland[plot]")'
    if written is not None and not written:
        return "skipped: no successful run, nothing to map"
    return "written"
