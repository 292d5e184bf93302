"""Validation helpers: one clear line naming the value, the option and the fix; no files left."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from fwland.core.errors import FwlandError, InputFileError
from fwland.study.checks import (
    check_choice,
    check_choices,
    check_count,
    check_grid,
    check_input_file,
    check_output_dir,
    check_scheduler_address,
    check_seed,
    closest,
)

AIRFRAMES = ("x8", "zagi", "aerosonde")


def test_choices_with_closest_names_and_the_listing_command() -> None:
    assert check_choice("zagi", AIRFRAMES, what="airframe", option="--airframe") == "zagi"
    assert check_choice("ZAGI", AIRFRAMES, what="airframe", option="--airframe") == "zagi"
    with pytest.raises(
        FwlandError,
        match=r"^--airframe 'zagii': unknown airframe; did you mean 'zagi'\? "
        r"valid: x8, zagi, aerosonde \(list them with `fwland airframes`\)$",
    ):
        check_choice(
            "zagii",
            AIRFRAMES,
            what="airframe",
            option="--airframe",
            list_command="fwland airframes",
        )
    with pytest.raises(FwlandError, match=r"^--sensor 'qqq': unknown sensor valid: ms4525"):
        check_choice("qqq", ("ms4525", "sdp33"), what="sensor", option="--sensor")
    assert check_choices(["zagi", "x8", "zagi"], AIRFRAMES, what="a", option="-a") == ("zagi", "x8")
    assert closest("aerosond", AIRFRAMES) == ["aerosonde"]


def test_counts_seeds_grids() -> None:
    assert check_count(3, option="--runs") == 3
    with pytest.raises(FwlandError, match=r"^--runs 0: must be at least 1$"):
        check_count(0, option="--runs")
    with pytest.raises(FwlandError, match=r"^--jobs 999: must be at least 1 and at most 64$"):
        check_count(999, option="--jobs", maximum=64)
    with pytest.raises(FwlandError, match=r"^--seed -1: must be between 0"):
        check_seed(-1)
    assert check_grid({"LNDFW_AIRSPD_MAX": (6.0, 7.0), "LNDFW_VELI_MAX": (4.0,)}) == 2
    with pytest.raises(FwlandError, match=r"^--grid LNDFW_VELI_MAX: the range gives no values"):
        check_grid({"LNDFW_AIRSPD_MAX": (6.0,), "LNDFW_VELI_MAX": ()})
    with pytest.raises(FwlandError, match=r"1000 A x 1000 B = 1000000 grid points, more than"):
        check_grid({"A": tuple(range(1000)), "B": tuple(range(1000))})


def test_output_dir_checks_leave_no_files(tmp_path: Path) -> None:
    assert check_output_dir(tmp_path / "new" / "deeper") == tmp_path / "new" / "deeper"
    assert not (tmp_path / "new").exists()
    assert check_output_dir(tmp_path) == tmp_path
    assert os.listdir(tmp_path) == []
    (tmp_path / "file").write_text("x")
    with pytest.raises(FwlandError, match=r"^-o .*file: exists and is not a directory"):
        check_output_dir(tmp_path / "file")
    with pytest.raises(FwlandError, match=r"^-o .*file/out: cannot create it, .*file is a file"):
        check_output_dir(tmp_path / "file" / "out")
    if Path("/proc/self").is_dir():  # unwritable even for root
        with pytest.raises(FwlandError, match=r"^-o /proc/fwland: cannot write there"):
            check_output_dir("/proc/fwland")
    assert os.listdir(tmp_path) == ["file"]


def test_input_files(tmp_path: Path) -> None:
    with pytest.raises(InputFileError, match=r"^--params .*nope.params: no such file$"):
        check_input_file(tmp_path / "nope.params", option="--params")
    with pytest.raises(
        InputFileError, match=r"it is a directory, not a regular file; give a file$"
    ):
        check_input_file(tmp_path, option="--params")


@pytest.mark.parametrize(
    "address", ["tcp://10.0.0.5:8786", "tcp://host.example.org:8786", "10.0.0.5:8786", "tls://h"]
)
def test_good_scheduler_addresses(address: str) -> None:
    assert check_scheduler_address(address) == address


@pytest.mark.parametrize("address", ["", "tcp://", "tcp://host:port", "http//x", "a b:1"])
def test_bad_scheduler_addresses(address: str) -> None:
    with pytest.raises(FwlandError, match=r"not a scheduler address; use tcp://HOST:PORT"):
        check_scheduler_address(address)
