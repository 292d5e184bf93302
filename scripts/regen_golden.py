"""Regenerate the golden tiny sweep (tests/golden/sweep_tiny/): the only way to change it.

Runs the sweep described by ``tests/golden/sweep_tiny/config.json`` and copies its CSVs next
to the config. Review the diff (``git diff tests/golden``) before committing: a change means
the simulation, sensors, detector or metrics changed behaviour.

    python scripts/regen_golden.py
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
from pathlib import Path

from fwland.core.grid import parse_grid
from fwland.core.profiles import DEFAULT_PROFILE
from fwland.study.plan import SweepConfig
from fwland.study.sweep import run_sweep

GOLDEN_DIR = Path(__file__).resolve().parents[1] / "tests" / "golden" / "sweep_tiny"


def golden_config(output_dir: str) -> SweepConfig:
    """The golden sweep's configuration: the JSON holds CLI-style strings, parsed like the CLI
    parses them (tuples for the lists, ``--grid`` text through fwland.core.grid)."""
    raw = json.loads((GOLDEN_DIR / "config.json").read_text())
    return SweepConfig(
        airframes=tuple(raw["airframes"]),
        scenarios=tuple(raw["scenarios"]),
        runs=int(raw["runs"]),
        grid=parse_grid(raw["grid"], raw.get("profile", DEFAULT_PROFILE)),
        seed=int(raw["seed"]),
        jobs=int(raw["jobs"]),
        output_dir=output_dir,
    )


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        result = run_sweep(golden_config(tmp))
        for f in result.files:
            if f.suffix == ".csv":
                shutil.copyfile(f, GOLDEN_DIR / f.name)
                print(f"wrote {GOLDEN_DIR / f.name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
