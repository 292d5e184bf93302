"""A modest, seeded run of the fuzz campaign (``scripts/fuzz_inputs.py``, issue 15): every reader
turns mutated inputs into a result or a one-line FwlandError, in bounded time and memory. The
campaign itself runs many more inputs (``python scripts/fuzz_inputs.py --n 20000``)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from fwland.core.params import make_params
from fwland.detector.fast import run_fast
from fwland.detector.reference import run_reference
from tests.helpers import REPO, cycles


def _campaign_module() -> ModuleType:
    spec = importlib.util.spec_from_file_location(
        "fuzz_inputs", REPO / "scripts" / "fuzz_inputs.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


FUZZ = _campaign_module()


@pytest.mark.parametrize("reader", FUZZ.READERS)
def test_no_reader_crashes_on_mutated_inputs(reader: str, tmp_path: Path) -> None:
    report = FUZZ.campaign(reader, 150, seed=15, work=tmp_path, cli_every=10, limit_s=10.0)
    assert report.tried == 150
    assert report.accepted > 0 and report.refused > 0  # the mutations reach both outcomes
    assert not report.tracebacks, report.tracebacks
    assert not report.warnings, report.warnings
    assert report.hangs == 0
    assert report.slowest_s < 5.0 and report.peak_bytes < 64 * 2**20


def test_the_mutations_are_seeded() -> None:
    import random

    data = b"t_s,armed\n0,1\n0.01,1\n"
    a = [FUZZ.mutate(data, random.Random(3)) for _ in range(5)]
    b = [FUZZ.mutate(data, random.Random(3)) for _ in range(5)]
    assert a == b and any(x != data for x in a)


def test_found_by_the_campaign_a_huge_position_age() -> None:
    """lpos_age_s = 1e308 s is finite, its microseconds are not: the reference detector (which
    replays run) overflowed converting them to an integer."""
    age = np.zeros(50)
    age[10:] = 1e308
    inputs = cycles(50, lpos_age_s=age)
    params = make_params()
    ref, fast = run_reference(inputs, params), run_fast(inputs, params)
    np.testing.assert_array_equal(ref.landed, fast.landed)
