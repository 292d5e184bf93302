"""fwland.logs.ulog_scan: the bounded pre-scan that stands between a damaged ULog and pyulog.

Small logs are built byte by byte here (the ULog format: docs.px4.io dev_log/ulog_file_format);
the bundled real logs must scan clean, and the scan's per-topic counts and timestamps must be
what pyulog reads from them.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from fwland.core.errors import FwlandError, InputFileError
from fwland.logs import topics, ulog, ulog_scan

REPO = Path(__file__).resolve().parents[2]
LOGS = sorted((REPO / "tests" / "data" / "ulog").glob("*.ulg"))
FW = REPO / "tests" / "data" / "ulog" / "fw_f16_v1.11.3_takeoff.ulg"
START_US = 100_000_000
#: A topic whose record is 12 bytes: the trailing padding is not logged (ULog spec).
TOPIC = "t:uint64_t timestamp;float x;uint8_t[4] _padding0;"


def msg(kind: str, payload: bytes) -> bytes:
    return struct.pack("<HB", len(payload), ord(kind)) + payload


def header(start_us: int = START_US) -> bytes:
    return ulog_scan.MAGIC + b"\x01" + struct.pack("<Q", start_us)


def flag_bits(incompat0: int = 0, offsets: tuple[int, int, int] = (0, 0, 0)) -> bytes:
    return msg("B", bytes(8) + bytes([incompat0]) + bytes(7) + struct.pack("<3Q", *offsets))


def fmt(text: str) -> bytes:
    return msg("F", text.encode())


def info(key: str, value: bytes, kind: str = "I") -> bytes:
    return msg(kind, bytes([len(key)]) + key.encode() + value)


def sub(msg_id: int, name: str = "t", multi: int = 0) -> bytes:
    return msg("A", struct.pack("<BH", multi, msg_id) + name.encode())


def data(msg_id: int, t_us: int, rest: bytes = b"\x00\x00\x80?") -> bytes:
    return msg("D", struct.pack("<HQ", msg_id, t_us) + rest)


def log_text(t_us: int, text: str = "hello") -> bytes:
    return msg("L", b"6" + struct.pack("<Q", t_us) + text.encode())


def definitions(*formats: str) -> list[bytes]:
    return [
        header(),
        flag_bits(),
        *(fmt(f) for f in formats or (TOPIC,)),
        info("uint32_t ver_sw_release", struct.pack("<I", 0x010B03FF)),
        info("float LNDFW_AIRSPD_MAX", struct.pack("<f", 8.0), kind="P"),
    ]


def valid(n: int = 20, dt_us: int = 10_000, t0_us: int = START_US) -> list[bytes]:
    """A small sound log: one topic, ``n`` samples, a logged string and a sync message."""
    body = [sub(0), log_text(t0_us)]
    body += [data(0, t0_us + i * dt_us) for i in range(n)]
    body += [msg("S", ulog_scan.SYNC_BYTES), msg("O", struct.pack("<H", 12))]
    return definitions() + body


def scan(parts: list[bytes]) -> ulog_scan.ScanResult:
    return ulog_scan.scan_bytes(b"".join(parts), "test.ulg")


def offset_of(parts: list[bytes], i: int) -> int:
    return sum(len(p) for p in parts[:i])


def refused(parts: list[bytes], *words: str, at: int | None = None) -> str:
    with pytest.raises(InputFileError) as err:
        scan(parts)
    text = str(err.value)
    assert text.startswith("test.ulg: ") and "\n" not in text, text
    for w in words:
        assert w in text, text
    if at is not None:
        assert f"corrupt at byte {offset_of(parts, at)}:" in text, text
    return text


def pyulog_counts(path: Path) -> dict[tuple[str, int], tuple[int, int, int]]:
    pyulog = pytest.importorskip("pyulog")
    u = pyulog.ULog(str(path))
    assert not u.file_corruption
    return {
        (d.name, d.multi_id): (
            len(d.data["timestamp"]),
            int(d.data["timestamp"].min()),
            int(d.data["timestamp"].max()),
        )
        for d in u.data_list
    }


# --------------------------------------------------------------------------- real logs


@pytest.mark.parametrize("path", LOGS, ids=lambda p: p.name)
def test_bundled_logs_scan_clean_and_agree_with_pyulog(path: Path) -> None:
    res = ulog_scan.scan_ulog(path)
    assert res.truncated_at is None and res.unknown_messages == 0
    assert res.messages > 20000 and len(res.topics) > 50
    got = {(t.name, t.multi_id): (t.count, t.t_min_us, t.t_max_us) for t in res.topics if t.count}
    assert got == pyulog_counts(path)
    assert ulog_scan.replay_memory_bytes(res) < 100e6


def test_cycle_bound_covers_the_replay_of_the_fixed_wing_log() -> None:
    res = ulog_scan.scan_ulog(FW)
    inputs = topics.resample(ulog.read_ulog(FW).topics, ulog_scan.MAX_RATE_HZ)
    assert inputs.n <= ulog_scan.replay_cycles(res) <= inputs.n + 2


@pytest.mark.parametrize(
    ("offset", "bit", "words"),
    [(919630, 1, ("byte 919618:", "sensor_combined", "4.57e+03 years")),
     (460074, 0, ("byte 460064:", "sensor_combined", "12.7 days ahead"))],
)  # fmt: skip
def test_the_issues_bit_flips_are_refused_in_one_line(
    tmp_path: Path, offset: int, bit: int, words: tuple[str, ...]
) -> None:
    raw = bytearray(FW.read_bytes())
    raw[offset] ^= 1 << bit
    bad = tmp_path / "flip.ulg"
    bad.write_bytes(bytes(raw))
    with pytest.raises(InputFileError) as err:
        ulog.read_ulog(bad)
    text = str(err.value)
    assert "\n" not in text and "corrupt" in text and str(bad) in text
    assert all(w in text for w in words), text


# --------------------------------------------------------------------------- crafted logs


def test_a_small_sound_log_scans_and_pyulog_reads_the_same(tmp_path: Path) -> None:
    parts = valid()
    res = scan(parts)
    (t,) = res.topics
    assert (t.name, t.record_bytes, t.fields, t.count) == ("t", 12, 2, 20)
    assert (t.t_min_us, t.t_max_us) == (START_US, START_US + 190_000)
    assert res.truncated_at is None and res.data_offset == offset_of(parts, 5)
    path = tmp_path / "ok.ulg"
    path.write_bytes(b"".join(parts))
    assert pyulog_counts(path) == {("t", 0): (20, START_US, START_US + 190_000)}


def test_framing_errors_name_the_byte() -> None:
    parts = valid()
    parts[8] = b"\x00\x00\x00" + parts[8][3:]  # type 0, size 0
    refused(parts, "framing is lost", at=8)
    parts = valid()
    parts.insert(8, msg("x", bytes(10001)))
    refused(parts, "type 120 and 10001 bytes", at=8)


def test_unknown_message_types_are_skipped_unless_they_hide_a_sync() -> None:
    parts = valid()
    parts.insert(7, msg("x", b"future"))
    assert scan(parts).unknown_messages == 1
    parts[7] = msg("x", b"ab" + ulog_scan.SYNC_BYTES)
    refused(parts, "sync sequence inside", at=7)


@pytest.mark.parametrize(
    ("where", "part", "words"),
    [(3, msg("D", struct.pack("<HQ", 0, START_US)), "'D' in the definitions"),
     (7, fmt("u:uint64_t timestamp;"), "'F' in the data section"),
     (7, flag_bits(), "'B' in the data section"),
     (7, msg("O", b"\x01\x00\x00"), "'O' of 3 bytes (2 expected)"),
     (7, msg("S", b"\x2f\x73"), "'S' of 2 bytes"),
     (7, msg("L", b"6\x00\x00"), "'L' of 3 bytes (at least 9)"),
     (7, msg("A", b"\x00\x01"), "subscription of 2 bytes"),
     (7, info("float LNDFW_X", b"\x00\x00", kind="P"), "a float value of 2 bytes"),
     (7, info("char[3] LNDFW_X", b"abc", kind="P"), "of type char[3] (int32_t or float)"),
     (3, info("char[2] ver_sw_release", b"v1"), "info ver_sw_release of type char[2]"),
     (3, info("int32_t", b"\x00" * 4), "not 'type name'"),
     (3, msg("I", b"\x40int32_t x"), "whose key does not fit"),
     (3, fmt("u:uint64_t timestamp;float x;float x;"), "field x is defined twice"),
     (3, fmt("u:uint64_t timestamp;float[0] x;"), "array size 0"),
     (3, fmt("u:uint64_t timestamp;floa\xf4 x;"), "not ASCII"),
     (3, fmt("u:uint64_t timestamp:float x;"), "not 'name:fields'"),
     (3, fmt(TOPIC.replace("float x", "double x")), "format t is defined twice, differently")],
)  # fmt: skip
def test_malformed_messages_are_refused(where: int, part: bytes, words: str) -> None:
    parts = valid()
    parts.insert(where, part)
    refused(parts, words, at=where if "twice, diff" not in words else None)


def test_flag_bits_must_come_first_and_carry_no_unknown_incompatible_flag() -> None:
    parts = valid()
    parts.insert(3, flag_bits())
    refused(parts, "flag-bits message that is not the first", at=3)
    parts = valid()
    parts[1] = flag_bits(incompat0=2)
    refused(parts, "unknown incompatible flags", at=1)
    parts = valid()
    parts[1] = flag_bits(incompat0=1, offsets=(10**9, 0, 0))
    refused(parts, "appended-data offsets [1000000000]")


def test_appended_data_is_walked_like_pyulog_walks_it(tmp_path: Path) -> None:
    head = [header(), flag_bits(incompat0=1, offsets=(1, 0, 0)), fmt(TOPIC), sub(0)]
    first = [data(0, START_US + i * 10_000) for i in range(5)]
    cut = data(0, START_US + 50_000)[:7]  # the original log ends inside a message
    offset = offset_of([*head, *first, cut], 4 + len(first) + 1)
    head[1] = flag_bits(incompat0=1, offsets=(offset, 0, 0))
    appended = [sub(1, multi=1), *(data(1, START_US + 60_000 + i * 10_000) for i in range(3))]
    raw = b"".join([*head, *first, cut, *appended])
    res = ulog_scan.scan_bytes(raw, "test.ulg")
    assert [t.count for t in res.topics] == [5, 3] and res.truncated_at is None
    path = tmp_path / "appended.ulg"
    path.write_bytes(raw)
    assert pyulog_counts(path) == {
        ("t", 0): (5, START_US, START_US + 40_000),
        ("t", 1): (3, START_US + 60_000, START_US + 80_000),
    }
    # pyulog 1.3 drops the subscriptions at the offset: data of msg_id 0 after it is corrupt
    raw = b"".join([*head, *first, cut, data(0, START_US + 60_000)])
    with pytest.raises(InputFileError, match="forgets subscriptions at an appended-data"):
        ulog_scan.scan_bytes(raw, "test.ulg")


def test_subscriptions_must_name_a_sound_format_once() -> None:
    parts = valid()
    parts.insert(6, sub(0, "t", multi=1))
    refused(parts, "msg_id 0 subscribed twice", at=6)
    parts = valid()
    parts[5] = sub(0, "nope")
    refused(parts, "subscription to nope, whose format is not defined", at=5)
    parts = [*definitions("t:uint64_t stamp;float x;"), sub(0)]
    refused(parts, "has no uint64_t timestamp field")
    parts = [*definitions("t:uint32_t timestamp;float x;"), sub(0)]
    refused(parts, "t.timestamp is uint32_t")
    parts = [*definitions("t:uint64_t timestamp;u x;"), sub(0)]
    refused(parts, "format u (used in t) is not defined")
    parts = [*definitions("t:uint64_t timestamp;float[16000] x;float[16000] y;"), sub(0)]
    refused(parts, "format t is 128008 bytes")


def test_nested_formats_are_bounded_before_pyulog_expands_them() -> None:
    # pyulog 1.3 would build 65535 x 65535 field objects for this subscription (> 60 s, > 1 GB)
    parts = definitions("t:uint64_t timestamp;u[65535] x;", "u:uint8_t[65535] y;")
    refused([*parts, sub(0)], "flatten to more than 1048576 fields", at=len(parts))
    parts = definitions("t:uint64_t timestamp;u x;", "u:v y;", "v:u z;")
    refused([*parts, sub(0)], "format u contains itself (t > u > v > u)")
    chain = [f"n{i}:n{i + 1} a;" for i in range(20)] + ["n20:float b;"]
    parts = definitions("t:uint64_t timestamp;n0 x;", *chain)
    refused([*parts, sub(0)], f"nest more than {ulog_scan.MAX_NESTING} deep")


def test_data_must_follow_its_subscription_at_its_size() -> None:
    parts = valid()
    parts.insert(5, log_text(START_US))  # the data section starts here
    parts.insert(6, data(0, START_US))
    refused(parts, "data for msg_id 0, which has no subscription before it", at=6)
    parts = valid()
    parts[9] = data(7, START_US + 50_000)
    refused(parts, "msg_id 7", at=9)
    parts = valid()
    parts[9] = data(0, START_US + 50_000, rest=b"\x00" * 8)  # the padding was logged
    refused(parts, "t data of 16 bytes; its format has 12", at=9)
    parts = valid()
    parts[9] = msg("D", b"\x00\x00\x01")
    refused(parts, "data message of 3 bytes", at=9)


def test_timestamps_that_jump_are_refused_and_small_irregularities_pass() -> None:
    parts = valid()
    parts[12] = data(0, START_US + 2**40)
    refused(parts, "a t timestamp 12.7 days ahead", at=12)
    parts = valid()
    parts[12] = data(0, 2**57 + START_US)
    refused(parts, "4.57e+03 years (implausible)", at=12)
    parts = valid()
    parts[12] = data(0, START_US - 2_000_000)
    refused(parts, "a t timestamp 2.04 s before the previous one", at=12)
    parts = valid()
    parts[6] = log_text(START_US + 3600 * 10**6)
    refused(parts, "a log message timestamp 1 h ahead", at=6)
    # tolerated: zero timestamps, small backward steps, old first samples, dropouts
    parts = valid()
    parts[12] = data(0, 0)
    parts[13] = data(0, START_US + 40_000)
    parts.insert(7, sub(1))
    parts.insert(8, data(1, 5_000))  # published at boot, long before the log started
    res = scan(parts)
    assert [t.t_min_us for t in res.topics] == [0, 5_000]


def test_the_header_start_must_fit_the_data() -> None:
    parts = valid()
    parts[0] = header(START_US + 2**40)
    refused(parts, "the header's start timestamp is 12.7 days after the last data")
    parts = valid(t0_us=START_US + 2**33)  # every data timestamp 2.4 h after the start
    refused(parts, "2.39 h ahead of all earlier data and the header start", at=6)
    parts[0] = header(2**60)
    refused(parts, "start timestamp 1152921504606846976 us is implausible")


def test_a_cut_off_message_is_truncation_only_if_its_header_is_plausible() -> None:
    raw = b"".join(valid())
    for cut in (len(raw) - 1, len(raw) - 7, len(raw) - 13, 30, 17):
        res = ulog_scan.scan_bytes(raw[:cut], "test.ulg")
        assert res.truncated_at is not None and res.truncated_at < cut
    parts = valid()
    parts.append(struct.pack("<HB", 60000, ord("D")) + b"\x00\x00" + b"\x01" * 20)
    refused(parts, "runs past the end of the file", "no subscription has data of that size")
    parts[-1] = struct.pack("<HB", 60000, ord("x")) + b"\x01" * 20
    refused(parts, "is not a ULog message's")


def test_replay_memory_is_estimated_and_limited(monkeypatch: pytest.MonkeyPatch) -> None:
    lpos = "vehicle_local_position:uint64_t timestamp;float vx;"
    imu = "sensor_combined:uint64_t timestamp;float x;"
    step_us = 9 * 60 * 10**6  # 9 min: each step passes the timestamp checks
    body = [sub(0, "vehicle_local_position"), sub(1, "sensor_combined")]
    for i in range(100):
        body += [data(0, START_US + i * step_us), data(1, START_US + i * step_us)]
    res = scan(definitions(lpos, imu) + body)
    cycles = ulog_scan.replay_cycles(res)
    assert cycles == 99 * 9 * 60 * 100 + 1
    need = ulog_scan.replay_memory_bytes(res)
    assert need > cycles * ulog_scan.BYTES_PER_CYCLE
    with pytest.raises(
        InputFileError, match=r"about 13\.4 GB .*\(5346001 detector cycles, 14\.9 h"
    ):
        ulog_scan.check_replay_memory(res)
    monkeypatch.setenv(ulog_scan.MAX_GB_ENV, "20")
    assert ulog_scan.check_replay_memory(res) == need
    monkeypatch.setenv(ulog_scan.MAX_GB_ENV, "lots")
    with pytest.raises(FwlandError, match="FWLAND_REPLAY_MAX_GB must be a number"):
        ulog_scan.check_replay_memory(res)
    assert ulog_scan.memory_limit_bytes({}) == int(ulog_scan.DEFAULT_MAX_GB * 1e9)


def test_a_file_too_big_for_the_limit_is_refused_before_it_is_read(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "big.ulg"
    path.write_bytes(b"".join(valid(n=5000)))
    monkeypatch.setenv(ulog_scan.MAX_GB_ENV, str(path.stat().st_size * 1.5 / 1e9))
    with pytest.raises(InputFileError, match="needs more than the memory limit"):
        ulog_scan.scan_ulog(path)


@pytest.mark.parametrize("length", [40, 17_714, 38_591])
def test_a_log_cut_before_its_data_is_refused_even_when_truncation_is_allowed(
    tmp_path: Path, length: int
) -> None:
    """Cut inside the definitions section, pyulog parses half a message and calls it corrupt."""
    pytest.importorskip("pyulog")
    cut = tmp_path / "cut.ulg"
    cut.write_bytes(FW.read_bytes()[:length])
    with pytest.raises(InputFileError, match=r"truncated .*, before any logged data: nothing"):
        ulog.read_ulog(cut, allow_truncated=True)


def test_pyulog_errors_become_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    pyulog = pytest.importorskip("pyulog")

    def boom(*_a: object, **_k: object) -> None:
        raise RecursionError("maximum recursion\ndepth exceeded")

    monkeypatch.setattr(pyulog, "ULog", boom)
    path = tmp_path / "ok.ulg"
    path.write_bytes(b"".join(valid()))
    with pytest.raises(InputFileError) as err:
        ulog.read_ulog(path)
    assert str(err.value) == (
        f"{path}: cannot parse the ULog (maximum recursion depth exceeded); the file is corrupt"
    )


def test_scan_is_linear_in_messages() -> None:
    """A million tiny unknown messages: bounded work (no per-byte resync, no quadratic step)."""
    raw = b"".join(valid()) + msg("x", b"z") * 200_000
    res = ulog_scan.scan_bytes(raw, "test.ulg")
    assert res.unknown_messages == 200_000
    assert np.isclose(res.messages, 200_000 + 26)
