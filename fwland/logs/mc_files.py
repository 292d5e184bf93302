"""What a multicopter / VTOL replay prints and writes (docs/replay.md): the comparison text,
``detector_inputs.csv`` (the multicopter cycle CSV, ``fwland detect --vehicle multicopter``'s
input), ``replay.params``, ``replay.csv``, ``replay.json``, ``grid.csv`` and ``replay.png``.

Number formats are those of the fixed-wing replay (:mod:`fwland.io.csvformat`); every file is
written atomically; the same log gives the same bytes.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from fwland.core.errors import FwlandError
from fwland.detector.mc_model import F32, MC_OUTPUT_COLUMNS, thresholds
from fwland.io import atomic
from fwland.io.mc_cyclecsv import write_mc_inputs_csv
from fwland.io.paramsfile import write_params_file
from fwland.io.plotting import pyplot
from fwland.logs.mc_logged import STAGES
from fwland.logs.mc_replay import McReplayResult
from fwland.logs.mc_topics import Series
from fwland.logs.replay_files import _csv_text_columns, _csv_text_rows, _grid_line, _num


def format_mc_report(res: McReplayResult) -> str:
    """The printed summary: log, vehicle, profile, parameters, inputs, start, substitutions,
    notes, every stage transition and the disarm."""
    m, tp = res.meta, res.log_topics
    lines = [
        f"log:      {Path(m.path).name}: PX4 {m.version_text} on {m.hardware}, "
        f"{m.duration_s:.1f} s",
        f"vehicle:  {res.vehicle.kind} (from {res.vehicle.evidence}): multicopter land detector",
        f"profile:  {res.profile.name} ({res.profile_reason}), {res.clock.rate_hz:g} Hz "
        f"({res.clock.reason})",
        "params:   " + ", ".join(f"{p.name}={p.value:g} ({p.origin})" for p in res.param_origins),
        "inputs:   "
        + ", ".join(_rate(s) for s in tp.used())
        + f"; held at {res.clock.rate_hz:g} Hz, {res.inputs.n} cycles",
        f"start:    {res.start.description}",
    ]
    lines += [f"assumed:  {s}" for s in tp.substitutions]
    lines += [f"note:     {n}" for n in res.notes]
    lines.append(
        f"stages vs {res.reference.source} (tolerance {res.tolerance_s:g} s, "
        "diff = replay - logged):"
    )
    lines.append(
        f"  {'stage':<15} {'change':<6} {'logged_s':>9} {'replay_s':>9} {'diff_s':>7}  "
        "result  cause"
    )
    for mt in (*res.matches, *res.disarms):
        note = f"[{mt.note}] " if mt.note else ""
        lines.append(
            f"  {mt.stage:<15} {mt.change:<6} {_num(mt.logged_s, 3):>9} {_num(mt.replay_s, 3):>9}"
            f" {_num(mt.diff_s, 3, signed=True):>7}  {'ok' if mt.ok else 'DIFF':<6}  "
            f"{note}{mt.cause}"
        )
    if not res.matches and not res.disarms:
        lines.append("  (no transitions logged or reconstructed)")
    if res.grid_rows:
        lines.append(_grid_line(res.grid_rows))
    c = summary_counts(res)
    verdict = "agrees" if res.agrees else "differs"
    lines.append(
        f"result:   {verdict}: {c['reproduced']}/{c['logged']} logged stage transitions "
        f"reproduced within {res.tolerance_s:g} s, {c['extra']} extra; auto-disarm "
        f"{c['disarms_ok']}/{c['disarms']} logged disarms consistent"
    )
    return "\n".join(lines)


def _rate(s: Series) -> str:
    if s.t_us.size < 2:
        return f"{s.source} {s.t_us.size} sample"
    return f"{s.source} {s.rate_hz:.3g} Hz"


def write_mc_outputs(res: McReplayResult, out_dir: str | Path, *, plot: bool = True) -> list[Path]:
    """Write the replay's files into ``out_dir`` (module docstring); returns the paths.

    ``fwland detect --vehicle multicopter detector_inputs.csv --profile P --params
    replay.params`` reproduces the replay's stages when the replay started from PX4's boot
    state (``replay.json`` ``start``); ``fwland detect`` always starts there.
    """
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise FwlandError(f"cannot create output directory {out}: {exc.strerror}") from exc
    names = ("detector_inputs.csv", "replay.params", "replay.csv", "replay.json")
    paths = [out / n for n in names]
    write_mc_inputs_csv(paths[0], res.inputs)
    values = {p.name: p.value for p in res.param_origins}
    write_params_file(paths[1], values, profile=res.profile.name)
    atomic.atomic_write_text(paths[2], _csv_text_columns(mc_replay_columns(res)))
    atomic.atomic_write_text(paths[3], mc_json_text(res))
    if res.grid_rows:
        paths.append(out / "grid.csv")
        atomic.atomic_write_text(paths[-1], _csv_text_rows(list(res.grid_rows)))
    if plot:
        paths.append(out / "replay.png")
        with atomic.atomic_open(paths[-1], "wb") as fh:
            plot_mc_replay(res, fh)
    return paths


def mc_replay_columns(res: McReplayResult) -> dict[str, Any]:
    """replay.csv: ``t_s`` (since log start), ``t_boot_s``, the inputs, every detector output
    and the logged stages (nan before their first sample), one row per cycle."""
    cols: dict[str, Any] = {"t_s": res.t_log_s}
    inputs = dict(res.inputs.columns())
    cols["t_boot_s"] = inputs.pop("t_s")
    cols.update(inputs)
    cols.update({k: np.asarray(getattr(res.output, k)) for k in MC_OUTPUT_COLUMNS[1:]})
    for stage in STAGES:
        cols[f"logged_{stage}"] = res.logged_at_cycles(stage)
    return cols


def mc_json_text(res: McReplayResult) -> str:
    """replay.json: vehicle, profile, cycle, parameters, start state, substitutions, notes,
    and the comparison of every stage transition and disarm."""
    m, st = res.meta, res.start.start
    doc = {
        "log": m.path,
        "px4_version": m.version_text,
        "hardware": m.hardware,
        "vehicle": {"kind": res.vehicle.kind, "evidence": res.vehicle.evidence},
        "detector": "multicopter",
        "profile": res.profile.name,
        "profile_reason": res.profile_reason,
        "rate_hz": res.clock.rate_hz,
        "rate_reason": res.clock.reason,
        "params": {p.name: {"value": p.value, "origin": p.origin} for p in res.param_origins},
        "start": {
            "ground_contact": st.ground_contact,
            "maybe_landed": st.maybe_landed,
            "landed": st.landed,
            "armed_since_s": None
            if st.armed_since_s is None
            else round(st.armed_since_s - res.start_us / 1e6, 6),
            "taken_off": st.taken_off,
            "how": res.start.description,
        },
        "substitutions": [
            {"input": s.input, "used": s.used, "assumed": s.assumed, "cost": s.cost}
            for s in res.log_topics.substitutions
        ],
        "reference": res.reference.source,
        "tolerance_s": res.tolerance_s,
        "agrees": res.agrees,
        "transitions": [
            {
                "stage": x.stage,
                "change": x.change,
                "logged_s": x.logged_s,
                "replay_s": x.replay_s,
                "diff_s": x.diff_s,
                "ok": x.ok,
                "note": x.note,
                "cause": x.cause,
            }
            for x in (*res.matches, *res.disarms)
        ],
        "topic_rates_hz": {k: round(v, 3) for k, v in sorted(m.topic_rates_hz.items())},
        "notes": list(res.notes),
    }
    return json.dumps(doc, indent=2) + "\n"


def plot_mc_replay(res: McReplayResult, fh: Any) -> None:
    """replay.png: thrust against the low- and minimal-thrust ceilings, the vertical and
    horizontal velocity checks, the rotation check, and the three stages logged vs replayed."""
    plt = pyplot("replay.png", " (or pass --no-plot)")
    inp, out, t = res.inputs, res.output, res.t_log_s
    thr = thresholds(res.params)
    wide = np.concatenate(([res.start.start.landed], np.asarray(out.landed)[:-1]))
    if res.profile.widening == "maybe_landed":
        wide = np.concatenate(([res.start.start.maybe_landed], np.asarray(out.maybe_landed)[:-1]))
    factor = np.where(wide, 2.5, 1.0) if res.profile.widening != "land_phase" else 1.0
    fig, axes = plt.subplots(5, 1, sharex=True, figsize=(11, 12))
    ax = axes[0]
    ax.plot(t, inp.thrust_norm, lw=0.8, label="thrust (held)")
    ax.plot(t, out.low_thrust_ceiling_norm, lw=1, ls="--", label="low-thrust ceiling")
    ax.plot(t, out.minimal_thrust_ceiling_norm, lw=1, ls=":", label="minimal-thrust ceiling")
    ax.set_ylabel("thrust [0..1]")
    ax = axes[1]
    ax.plot(t, np.abs(inp.vz_m_s), lw=0.8, label="|vz|")
    ax.plot(t, np.abs(inp.z_deriv_m_s), lw=0.8, label="|z_deriv|")
    ax.plot(
        t, float(thr.z_vel_m_s) * factor, color="r", ls="--", lw=1, label="LNDMC_Z_VEL_MAX (x2.5)"
    )
    ax.set_ylim(0, max(1.0, 4 * float(thr.z_vel_m_s)))
    ax.set_ylabel("vertical [m/s]")
    ax = axes[2]
    ax.plot(t, np.hypot(inp.vx_m_s, inp.vy_m_s), lw=0.8, label="|v_xy|")
    ax.axhline(float(thr.xy_vel_m_s), color="r", ls="--", lw=1, label="LNDMC_XY_VEL_MAX")
    ax.set_ylabel("horizontal [m/s]")
    ax = axes[3]
    ax.plot(t, np.degrees(np.hypot(inp.wx_rad_s, inp.wy_rad_s)), lw=0.6, label="|w_xy|")
    rot = math.degrees(float(F32(thr.rot_rad_s)))
    ax.plot(t, rot * factor, color="r", ls="--", lw=1, label="LNDMC_ROT_MAX (x2.5)")
    ax.set_ylim(0, 4 * rot)
    ax.set_ylabel("rotation [deg/s]")
    ax = axes[4]
    for i, stage in enumerate(("ground_contact", "maybe_landed", "landed")):
        off = 1.5 * (2 - i)
        ax.step(t, res.logged_at_cycles(stage) + off + 0.05, where="post", color="k", lw=1,
                label="logged" if i == 0 else None)  # fmt: skip
        ax.step(t, np.asarray(getattr(out, stage), float) + off, where="post", color="C1",
                label="replay" if i == 0 else None)  # fmt: skip
        ax.text(t[0], off + 0.5, stage, fontsize=7)
    ax.step(t, np.asarray(out.armed, float) * 0.5 - 0.75, where="post", color="g", label="armed")
    ax.set_yticks([])
    ax.set_xlabel(f"time since log start [s] ({res.profile.name}, {res.clock.rate_hz:g} Hz)")
    for a in axes:
        a.legend(loc="upper right", fontsize=7)
    for mt in (*res.matches, *res.disarms):
        for x, ls in ((mt.logged_s, ":"), (mt.replay_s, "-")):
            if x is not None:
                axes[-1].axvline(x, color="0.5", ls=ls, lw=0.6)
    axes[0].set_title(f"{Path(res.meta.path).name}: multicopter replay vs log")
    fig.tight_layout()
    fig.savefig(fh, format="png", dpi=80)
    plt.close(fig)


def summary_counts(res: McReplayResult) -> Mapping[str, int]:
    """Counts of the comparison: logged stage transitions, reproduced, extra (stage rows), and
    logged disarms / consistent ones (a many-logs summary, the tests)."""
    return {
        "logged": sum(1 for x in res.matches if x.logged_s is not None),
        "reproduced": sum(1 for x in res.matches if x.ok and x.logged_s is not None),
        "extra": sum(1 for x in (*res.matches, *res.disarms) if x.note == "extra"),
        "disarms": sum(1 for x in res.disarms if x.logged_s is not None),
        "disarms_ok": sum(1 for x in res.disarms if x.ok and x.logged_s is not None),
    }
