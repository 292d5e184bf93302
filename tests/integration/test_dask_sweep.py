"""A sweep on a 2-worker dask LocalCluster writes byte-identical reports to ``--jobs 2``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytest.importorskip("distributed")

from fwland.sweep import SweepConfig, run_sweep

pytestmark = pytest.mark.jsbsim

CONFIG = SweepConfig(
    airframes=("zagi",),
    scenarios=("approach", "hand_launch"),
    runs=2,
    grid=("LNDFW_AIRSPD_MAX=6,8,10", "LNDFW_VELI_MAX=4,8"),
    seed=5,
    jobs=2,
)


def _files(out: Path) -> dict[str, bytes]:
    """Report files; JSON sidecars without the fields that differ between sessions by design."""
    files = {}
    for p in sorted(out.iterdir()):
        if p.is_file():
            data = p.read_bytes()
            if p.suffix == ".json":
                meta = json.loads(data)
                for volatile in ("time_utc", "command_line"):
                    meta.pop(volatile, None)
                data = json.dumps(meta, sort_keys=True).encode()
            files[p.name] = data
    return files


def test_dask_local_cluster_matches_the_process_pool(tmp_path: Path) -> None:
    from dataclasses import replace

    local = run_sweep(replace(CONFIG, output_dir=str(tmp_path / "local")))
    dask = run_sweep(replace(CONFIG, output_dir=str(tmp_path / "dask"), executor="dask"))
    assert local.n_failed == dask.n_failed == 0
    a, b = _files(tmp_path / "local"), _files(tmp_path / "dask")
    assert set(a) == set(b)
    for name in a:
        assert a[name] == b[name], name
    assert any(n.endswith("_runs.csv") for n in a)
