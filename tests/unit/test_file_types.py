"""What fwland reads and writes (issue 15, findings 1, 7, 14, 15): inputs are regular files,
outputs never replace anything but a regular file, an output is never an input, and only
fwland's own temporaries are cleaned up.

Devices: the tests never touch the machine's /dev. A character device is made with ``mknod``
inside the test's directory (major 1, minor 3: the null device), which needs root; else skipped.
"""

from __future__ import annotations

import os
import select
import socket
import stat
import subprocess
import sys
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from click.testing import CliRunner

from fwland.cli import cli
from fwland.io.atomic import atomic_open, atomic_write_text, remove_temporaries
from fwland.io.cyclecsv import write_inputs_csv
from tests.helpers import REPO, cycles

PARAMS_LINE = "1\t1\tLNDFW_AIRSPD_MAX\t7\t9\n"


def invoke(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, list(args))
    return result.exit_code, result.stdout, result.stderr


@contextmanager
def fifo_reader(path: Path) -> Iterator[list[bytes]]:
    """A FIFO at ``path`` with a reader draining it; yields the chunks read.

    The reader holds the FIFO open read-write (Linux), so a writer never blocks on open and
    the test never hangs, whatever the code under test does with the name.
    """
    os.mkfifo(path)
    fd = os.open(path, os.O_RDWR | os.O_NONBLOCK)
    chunks: list[bytes] = []
    stop = threading.Event()

    def drain() -> None:
        while not stop.is_set():
            ready, _, _ = select.select([fd], [], [], 0.02)
            if ready:
                chunks.append(os.read(fd, 1 << 16))

    t = threading.Thread(target=drain, daemon=True)
    t.start()
    try:
        yield chunks
    finally:
        stop.set()
        t.join()
        while select.select([fd], [], [], 0)[0]:
            chunks.append(os.read(fd, 1 << 16))
        os.close(fd)


def null_device(tmp_path: Path) -> Path:
    """A character device of the test's own (the null device's numbers), or skip."""
    node = tmp_path / "null"
    try:
        os.mknod(node, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    except (PermissionError, AttributeError, OSError):
        pytest.skip("cannot make a device node here (needs root)")
    return node


def csv_input(tmp_path: Path) -> Path:
    src = tmp_path / "in.csv"
    write_inputs_csv(src, cycles(300))
    return src


# --- finding 1: never rename over a non-regular file -----------------------------------------


def test_params_output_onto_a_fifo_writes_through(tmp_path: Path) -> None:
    fifo = tmp_path / "out.params"
    with fifo_reader(fifo) as chunks:
        code, _, stderr = invoke("params", "--set", "LNDFW_AIRSPD_MAX=7", "-o", str(fifo))
    assert code == 0, stderr
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)  # still the FIFO, not a file put in its place
    assert b"LNDFW_AIRSPD_MAX\t7\t9" in b"".join(chunks)
    assert sorted(os.listdir(tmp_path)) == ["out.params"]  # no temporaries


def test_detect_output_onto_a_fifo_writes_through(tmp_path: Path) -> None:
    src, fifo = csv_input(tmp_path), tmp_path / "out.csv"
    with fifo_reader(fifo) as chunks:
        code, _, stderr = invoke("detect", str(src), "-o", str(fifo))
    assert code == 0, stderr
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    lines = b"".join(chunks).decode().splitlines()
    assert lines[0].startswith("t_s,landed,") and len(lines) == 301


def test_output_onto_a_character_device_writes_through(tmp_path: Path) -> None:
    node = null_device(tmp_path)
    code, _, stderr = invoke("params", "--set", "LNDFW_AIRSPD_MAX=7", "-o", str(node))
    assert code == 0, stderr
    code, _, stderr = invoke("detect", str(csv_input(tmp_path)), "-o", str(node))
    assert code == 0, stderr
    st = os.lstat(node)
    assert stat.S_ISCHR(st.st_mode) and st.st_rdev == os.makedev(1, 3)
    assert sorted(os.listdir(tmp_path)) == ["in.csv", "null"]


def test_output_onto_a_directory_or_socket_is_refused(tmp_path: Path) -> None:
    (tmp_path / "adir").mkdir()
    code, _, stderr = invoke("params", "-o", str(tmp_path / "adir"))
    assert code == 2 and stderr.count("\n") == 1 and "is a directory" in stderr
    short = Path(tempfile.mkdtemp(prefix="fw", dir="/tmp"))  # AF_UNIX paths are short
    try:
        sock_path = short / "s"
        with socket.socket(socket.AF_UNIX) as sock:
            sock.bind(str(sock_path))
            code, _, stderr = invoke("detect", str(csv_input(short)), "-o", str(sock_path))
            assert code == 2 and "is a socket" in stderr, stderr
            assert stat.S_ISSOCK(os.lstat(sock_path).st_mode)
    finally:
        for p in short.iterdir():
            p.unlink()
        short.rmdir()


def test_a_symlink_to_a_file_stays_a_symlink(tmp_path: Path) -> None:
    real, link = tmp_path / "real.params", tmp_path / "link.params"
    real.write_text("old\n")
    link.symlink_to(real.name)
    code, _, stderr = invoke("params", "--set", "LNDFW_AIRSPD_MAX=7", "-o", str(link))
    assert code == 0, stderr
    assert link.is_symlink() and "LNDFW_AIRSPD_MAX\t7" in real.read_text()


def test_a_target_swapped_for_a_fifo_mid_write_is_not_replaced(tmp_path: Path) -> None:
    target = tmp_path / "out.csv"
    with pytest.raises(Exception, match="became a FIFO"), atomic_open(target) as f:
        f.write("data")
        os.mkfifo(target)
    assert stat.S_ISFIFO(os.lstat(target).st_mode) and os.listdir(tmp_path) == ["out.csv"]


# --- finding 7: only fwland's own temporaries are removed -----------------------------------


def test_remove_temporaries_deletes_only_fwland_temporaries(tmp_path: Path) -> None:
    user = [".env.tmpl", ".notes.tmp", ".zagi.csv.abc123.tmp", ".x.tmp.png", "a.tmp"]
    for name in user:
        (tmp_path / name).write_text("the user's")
    (tmp_path / ".link.csv.abcd1234.fwland-tmp").symlink_to(".env.tmpl")
    with pytest.raises(KeyboardInterrupt), atomic_open(tmp_path / "zagi.csv") as f:
        f.write("half")
        (temp,) = set(os.listdir(tmp_path)) - {*user, ".link.csv.abcd1234.fwland-tmp"}
        os.link(tmp_path / temp, tmp_path / "saved")
        raise KeyboardInterrupt  # the writer fails and removes its temporary ...
    os.rename(tmp_path / "saved", tmp_path / temp)  # ... which a SIGKILL would have left
    assert remove_temporaries(tmp_path) == [tmp_path / temp]
    assert all((tmp_path / n).read_text() == "the user's" for n in user)
    assert (tmp_path / ".link.csv.abcd1234.fwland-tmp").is_symlink()


# --- finding 14: an output is never one of the inputs ---------------------------------------


def test_detect_refuses_to_write_over_its_input(tmp_path: Path) -> None:
    src = csv_input(tmp_path)
    before = src.read_bytes()
    (tmp_path / "sym.csv").symlink_to(src.name)
    os.link(src, tmp_path / "hard.csv")
    for out in (src, tmp_path / "sym.csv", tmp_path / "hard.csv"):
        code, _, stderr = invoke("detect", str(src), "-o", str(out))
        assert code == 2 and stderr.count("\n") == 1, stderr
        assert "is the input file" in stderr and "choose another output name" in stderr
    params = tmp_path / "v.params"
    params.write_text(PARAMS_LINE)
    code, _, stderr = invoke("detect", str(src), "--params", str(params), "-o", str(params))
    assert code == 2 and "--params" in stderr
    assert src.read_bytes() == before and params.read_text() == PARAMS_LINE


def test_params_refuses_to_write_over_its_input(tmp_path: Path) -> None:
    params = tmp_path / "v.params"
    params.write_text(PARAMS_LINE)
    code, _, stderr = invoke(
        "params", "--params", str(params), "--set", "LNDFW_AIRSPD_MAX=9", "-o", str(params)
    )
    assert code == 2 and "is the input file --params" in stderr, stderr
    assert params.read_text() == PARAMS_LINE


# --- finding 15: inputs are regular files ---------------------------------------------------


def test_a_directory_as_input_is_refused(tmp_path: Path) -> None:
    code, _, stderr = invoke("params", "--params", str(tmp_path))
    assert code == 2 and "is a directory, not a regular file" in stderr, stderr
    code, _, stderr = invoke("detect", str(tmp_path), "-o", str(tmp_path / "o.csv"))
    assert code == 2 and "is a directory, not a regular file" in stderr, stderr


NOT_FILES_SCRIPT = """
import os, resource, signal, sys
resource.setrlimit(resource.RLIMIT_AS, (1 << 31, 1 << 31))  # 2 GiB: a MemoryError, not the box
signal.alarm(30)  # a reader blocked on the FIFO dies instead of hanging the test
from click.testing import CliRunner
from fwland.cli import cli
tmp, src = sys.argv[1], sys.argv[2]
os.mkfifo(tmp + "/fifo.csv")  # no writer: opening it for reading would block for ever
for args in (["detect", "/dev/zero", "-o", tmp + "/o.csv"],
             ["detect", src, "-o", tmp + "/o.csv", "--params", "/dev/zero"],
             ["params", "--params", "/dev/zero"],
             ["detect", tmp + "/fifo.csv", "-o", tmp + "/o.csv"]):
    r = CliRunner().invoke(cli, args)
    print(r.exit_code, r.stderr.strip().replace("\\n", " | "))
"""


def test_devices_and_fifos_as_input_are_refused_without_reading(tmp_path: Path) -> None:
    """Read-only use of the machine's /dev/zero, in a child capped at 2 GiB and 30 s."""
    src = csv_input(tmp_path)
    proc = subprocess.run(
        [sys.executable, "-c", NOT_FILES_SCRIPT, str(tmp_path), str(src)],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=REPO,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    lines = proc.stdout.splitlines()
    assert len(lines) == 4, proc.stdout
    for line in lines:
        assert line.startswith("2 fwland: error: ") and "|" not in line, line
    assert all("is a character device, not a regular file" in line for line in lines[:3])
    assert "is a FIFO (named pipe), not a regular file" in lines[3]
    assert not (tmp_path / "o.csv").exists()


def test_atomic_write_through_leaves_no_temporaries(tmp_path: Path) -> None:
    node = null_device(tmp_path)
    atomic_write_text(node, "x" * 100_000)
    assert os.listdir(tmp_path) == ["null"] and stat.S_ISCHR(os.lstat(node).st_mode)
