"""Detector-CSV times within the microsecond clock, and the smaller reader findings (issue 15
findings 8 and 18): a .params BOM, a non-numeric unknown CSV column, a huge .params file."""

from __future__ import annotations

import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from fwland.cli import cli
from fwland.core.arrays import MAX_CLOCK_S
from fwland.core.errors import InputFileError
from fwland.io.cyclecsv import parse_inputs_csv, read_inputs_csv, write_inputs_csv
from fwland.io.paramsfile import MAX_LISTED_UNKNOWN, parse_params_text, read_params_file
from tests.helpers import cycles


def invoke(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, list(args))
    return result.exit_code, result.stdout, result.stderr


def shifted_csv(path: Path, offset_s: float, n: int = 600) -> Path:
    """A takeoff and a landing, the times shifted by ``offset_s`` (written as text: the library
    itself refuses such times)."""
    air = np.zeros(n)
    air[100:300] = 15.0
    write_inputs_csv(path, cycles(n, airspeed_m_s=air, vx_m_s=air))
    head, *rows = path.read_text().splitlines()
    shifted = [f"{float(r.split(',', 1)[0]) + offset_s!r},{r.split(',', 1)[1]}" for r in rows]
    path.write_text("\n".join([head, *shifted]) + "\n")
    return path


# --- finding 8 ------------------------------------------------------------------------------


@pytest.mark.parametrize("offset_s", [9.3e12, 1e13, -1e13, 2.0**33 + 10.0])
def test_times_beyond_the_microsecond_clock_are_refused(tmp_path: Path, offset_s: float) -> None:
    src = shifted_csv(tmp_path / "in.csv", offset_s)
    out = tmp_path / "out.csv"
    code, stdout, stderr = invoke("detect", str(src), "-o", str(out))
    assert code == 2 and stdout == "", stderr
    assert stderr.count("\n") == 1 and "data row 1, column t_s" in stderr
    assert "beyond the detector's clock" in stderr and not out.exists()


def test_epoch_times_are_within_the_clock(tmp_path: Path) -> None:
    src = shifted_csv(tmp_path / "in.csv", 1.7e9)  # Unix time, 2023
    code, stdout, stderr = invoke("detect", str(src), "-o", str(tmp_path / "out.csv"))
    assert code == 0, stderr
    assert "1 takeoff(s), 1 landing(s)" in stdout
    assert MAX_CLOCK_S == 2.0**33
    with pytest.raises(ValueError, match="integer microsecond clock"):
        cycles(3, t_s=np.array([0.0, 1.0, 1e13]))


# --- finding 18 -----------------------------------------------------------------------------


def test_a_params_file_with_a_bom_is_read(tmp_path: Path) -> None:
    path = tmp_path / "v.params"
    path.write_bytes("\ufeff1\t1\tLNDFW_AIRSPD_MAX\t7\t9\n".encode())
    assert read_params_file(path).values == {"LNDFW_AIRSPD_MAX": 7.0}
    code, _, stderr = invoke("params", "--params", str(path))
    assert code == 0, stderr
    assert parse_params_text("\ufeff1\t1\tLNDFW_VEL_Z_MAX\t2\t9\n").values == {
        "LNDFW_VEL_Z_MAX": 2.0
    }


def test_an_unknown_text_column_is_ignored_as_documented(tmp_path: Path) -> None:
    src = shifted_csv(tmp_path / "in.csv", 0.0, 50)
    lines = src.read_text().splitlines()
    noted = [lines[0] + ",note"] + [f"{line},flight {i} ok" for i, line in enumerate(lines[1:])]
    with_note = tmp_path / "noted.csv"
    with_note.write_text("\n".join(noted) + "\n")
    a, b = read_inputs_csv(src), read_inputs_csv(with_note)
    for name, col in a.columns().items():
        np.testing.assert_array_equal(col, b.columns()[name], err_msg=name)
    short = "\n".join([*noted[:5], noted[5].rsplit(",", 2)[0], *noted[6:]]) + "\n"
    with pytest.raises(InputFileError, match=r"line 6: \d+ values but the header has"):
        parse_inputs_csv(short, "short.csv")
    bad = "\n".join([*noted[:3], noted[3].replace(",", ",x", 1), *noted[4:]]) + "\n"
    with pytest.raises(InputFileError, match="line 4, column armed: cannot parse 'x1'"):
        parse_inputs_csv(bad, "bad.csv")


def test_a_huge_params_file_of_unknown_names_is_read_quickly(tmp_path: Path) -> None:
    """200 000 unknown names (the finding: 80 MB, millions, 265 s and 1.5 GB on main)."""
    n = 200_000
    text = "1\t1\tLNDFW_AIRSPED_MAX\t7\t9\n" + "".join(
        f"1\t1\tZZ_PARAM_{i:07d}\t{i % 7}.5\t9\n" for i in range(n)
    )
    text += "1\t1\tLNDFW_AIRSPD_MAX\t7\t9\n"
    tracemalloc.start()
    t0 = time.perf_counter()
    pf = parse_params_text(text, source="big.params")
    elapsed = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert pf.values == {"LNDFW_AIRSPD_MAX": 7.0} and pf.n_unknown == n + 1
    assert len(pf.unknown) == MAX_LISTED_UNKNOWN and len(pf.entries) == 1
    assert elapsed < 20.0  # main: one difflib search per name, minutes at this size
    assert peak < 20 * len(text)  # the text and its lines, not objects per unknown name
    note = pf.unknown_note()
    assert note.startswith(f"{n + 1} parameter(s) in big.params are not modelled")
    assert "LNDFW_AIRSPED_MAX (closest: LNDFW_AIRSPD_MAX)" in note
