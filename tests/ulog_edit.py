"""Edit ULog files for tests: drop topics, or start the log later (as if logging had begun then).

The ULog format (docs.px4.io "ULog File Format"): a 16-byte header (magic, version, uint64
start timestamp), then messages of ``uint16 size, uint8 type, payload``. ``A`` subscribes a
topic (``uint8 multi_id, uint16 msg_id, name``), ``D`` carries one sample (``uint16 msg_id``,
then the topic's fields, ``uint64 timestamp`` first), ``R`` unsubscribes, ``L``/``C`` are logged
messages with their timestamp. Files with appended data (flag bits) are refused: removing bytes
would move the appended offsets.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Iterator
from pathlib import Path

HEADER = 16


def _messages(data: bytes) -> Iterator[tuple[int, int, bytes]]:
    """(offset, type, whole message bytes) of every message after the header."""
    pos, n = HEADER, len(data)
    while pos + 3 <= n:
        (size,) = struct.unpack_from("<H", data, pos)
        end = pos + 3 + size
        yield pos, data[pos + 2], data[pos:end]
        pos = end


def _check_no_appended(msg: bytes) -> None:
    incompat = msg[3 + 8]
    offsets = struct.unpack_from("<3Q", msg, 3 + 16)
    if incompat & 1 or any(offsets):
        raise ValueError("ULog with appended data: offsets would move")


def _rewrite(src: Path, dst: Path, keep: Callable[[int, bytes, dict[int, str]], bool]) -> Path:
    data = src.read_bytes()
    out = bytearray(data[:HEADER])
    names: dict[int, str] = {}
    for _pos, kind, msg in _messages(data):
        if kind == ord("B"):
            _check_no_appended(msg)
        if kind == ord("A"):
            (msg_id,) = struct.unpack_from("<H", msg, 4)
            names[msg_id] = msg[6:].decode()
        if keep(kind, msg, names):
            out += msg
    dst.write_bytes(bytes(out))
    return dst


def drop_topics(src: Path, dst: Path, topics: set[str]) -> Path:
    """A copy of ``src`` without the topics ``topics`` (every instance)."""

    def keep(kind: int, msg: bytes, names: dict[int, str]) -> bool:
        if kind == ord("A"):
            return msg[6:].decode() not in topics
        if kind in (ord("D"), ord("R")):
            (msg_id,) = struct.unpack_from("<H", msg, 3)
            return names.get(msg_id) not in topics
        return True

    return _rewrite(src, dst, keep)


def start_later(src: Path, dst: Path, t_start_us: int) -> Path:
    """A copy of ``src`` whose logging began at ``t_start_us`` (us since boot): the header gets
    that timestamp, each topic keeps its last sample before it (the logger writes every topic's
    current value when it starts) and everything after; earlier logged messages are dropped."""
    data = src.read_bytes()
    last_before: dict[int, int] = {}
    for pos, kind, msg in _messages(data):
        if kind == ord("D"):
            msg_id, ts = struct.unpack_from("<HQ", msg, 3)
            if ts < t_start_us:
                last_before[msg_id] = pos
    offsets = {pos for pos in last_before.values()}
    out = bytearray(data[:8]) + struct.pack("<Q", t_start_us)
    for pos, kind, msg in _messages(data):
        if kind == ord("B"):
            _check_no_appended(msg)
        if kind == ord("D"):
            msg_id, ts = struct.unpack_from("<HQ", msg, 3)
            if ts < t_start_us and pos not in offsets:
                continue
        elif kind == ord("L"):
            (ts,) = struct.unpack_from("<Q", msg, 4)
            if ts < t_start_us:
                continue
        elif kind == ord("C"):
            (ts,) = struct.unpack_from("<Q", msg, 6)
            if ts < t_start_us:
                continue
        out += msg
    dst.write_bytes(bytes(out))
    return dst


def header_start_us(path: Path) -> int:
    """The start timestamp in the header (us since boot)."""
    return int(struct.unpack_from("<Q", path.read_bytes(), 8)[0])


_SIZES = {
    "int8_t": 1, "uint8_t": 1, "bool": 1, "char": 1, "int16_t": 2, "uint16_t": 2,
    "int32_t": 4, "uint32_t": 4, "float": 4, "int64_t": 8, "uint64_t": 8, "double": 8,
}  # fmt: skip
_PACK = {"uint8_t": "<B", "bool": "<B", "int8_t": "<b", "float": "<f", "uint64_t": "<Q"}


def _field_offset(fmt_text: str, field: str) -> tuple[int, str]:
    """Byte offset of ``field`` in a flat ULog format ``name:type a;type b;...`` and its type."""
    offset = 0
    for item in fmt_text.split(":", 1)[1].split(";"):
        if not item:
            continue
        typ, name = item.split(" ")
        base, count = (typ.split("[")[0], int(typ.split("[")[1][:-1])) if "[" in typ else (typ, 1)
        if base not in _SIZES:
            raise ValueError(f"nested type {base} not supported")
        if name == field:
            return offset, base
        offset += _SIZES[base] * count
    raise KeyError(field)


def set_field(
    src: Path, dst: Path, topic: str, values: dict[str, float], t_from_us: int, t_to_us: int
) -> Path:
    """A copy of ``src`` where every sample of ``topic`` with ``t_from_us <= timestamp <
    t_to_us`` has the fields ``values`` overwritten (uint8/bool/int8/float/uint64 fields)."""
    data = bytearray(src.read_bytes())
    fmt = None
    ids: set[int] = set()
    for pos, kind, msg in _messages(bytes(data)):
        if kind == ord("F") and msg[3:].decode().startswith(f"{topic}:"):
            fmt = msg[3:].decode()
        elif kind == ord("A") and msg[6:].decode() == topic:
            ids.add(struct.unpack_from("<H", msg, 4)[0])
        elif kind == ord("D") and fmt is not None:
            msg_id, ts = struct.unpack_from("<HQ", msg, 3)
            if msg_id in ids and t_from_us <= ts < t_to_us:
                for name, value in values.items():
                    off, typ = _field_offset(fmt, name)
                    struct.pack_into(_PACK[typ], data, pos + 5 + off, value)
    dst.write_bytes(bytes(data))
    return dst
