"""Fuzz the CLI shell: arbitrary inputs give exit 0 or 2 and never a traceback (issue 6)."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fwland.cli import cli
from tests.helpers import csv_text, grid_item, params_line


def _run(args: list[str]) -> tuple[int, str]:
    result = CliRunner().invoke(cli, args, catch_exceptions=True)
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception  # a traceback for the user
    return result.exit_code, result.output


@settings(max_examples=60, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    csv=csv_text(),
    params=st.lists(params_line(), max_size=4).map("\n".join),
    sets=st.lists(grid_item(), max_size=2),
)
def test_detect_never_tracebacks(tmp_path: Path, csv: str, params: str, sets: list[str]) -> None:
    src, pfile, out = tmp_path / "in.csv", tmp_path / "v.params", tmp_path / "out.csv"
    src.write_text(csv)
    pfile.write_text(params)
    out.unlink(missing_ok=True)
    args = ["detect", str(src), "-o", str(out), "--params", str(pfile)]
    for s in sets:
        args += ["--set", s]
    code, text = _run(args)
    assert code in (0, 2), text
    if code == 2:
        assert text.startswith("fwland: error: ") or "Usage:" in text, text
        assert not out.exists()
