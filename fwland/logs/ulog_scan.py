"""Bounded structural pre-scan of a PX4 ULog, run before pyulog parses it (issue 15).

pyulog trusts the file: it expands every subscribed format into one Python object per field
(a nested array of arrays is a multiplication), re-synchronises byte by byte after a broken
header (reading up to 64 KiB per byte), silently stops reading at the first short message, and
takes every timestamp at face value. fwland then builds its detector clock over the whole span
of the logged timestamps, so one flipped high bit in one sample's timestamp (a jump of 2^57 us,
4567 years) asked numpy for 105 TiB, and a jump of 2^40 us (12.7 days) grew past 6 GB in 24 s
(``cycle_clock`` and ``held`` over 1.1e8 cycles; pyulog itself read both in 0.2 s). This module
walks every message of the file once, with work and memory linear in the file size, and refuses
(:class:`~fwland.core.errors.InputFileError`, one line naming the file, the byte offset and what
is wrong) anything pyulog would flag as corrupt, anything that would make it stop early without
saying so, and what no healthy log contains:

- header: the ULog magic; the start timestamp below :data:`MAX_TIMESTAMP_US` and not after the
  last data (+ :data:`MAX_AHEAD_US`).
- flag bits ('B'): only as the first message, 40 bytes or more, no unknown incompatible flag
  (pyulog refuses those too), appended-data offsets increasing, inside the file and after the
  definitions section (pyulog seeks there; the message cut off before an offset is skipped, as
  pyulog does; pyulog forgets its subscriptions at an offset, so data after one needs a
  subscription after it).
- every message header: its size fits in the file; a message that runs past the end is a cut-off
  (truncated) log when its header is plausible, corruption otherwise; type 0, size 0 or an
  unknown type above 10000 bytes (pyulog's own corruption test) is corruption; other unknown
  types are skipped and counted (the ULog spec: readers must ignore unknown messages), unless the
  sync sequence appears inside them (pyulog would re-synchronise there).
- sections: definitions hold only 'B', 'F', 'I', 'M', 'P', 'Q' (and unknown types); the data
  section starts at the first 'A', 'L' or 'C' (pyulog's rule) and holds no 'F' or 'B'.
- formats ('F'): ASCII ``name:type name;...``; types are the twelve ULog basic types or other
  format names; array sizes 1..65535; no duplicate field names; a name defined twice only with
  the same fields. At subscription the nested formats must exist, nest at most
  :data:`MAX_NESTING` deep without a cycle, give a record (without trailing padding) of at most
  65533 bytes (the largest data payload a uint16 size allows) and, over all subscriptions, at
  most :data:`MAX_TOTAL_FIELDS` fields (pyulog allocates one object per flattened field); the
  format has a top-level ``uint64_t timestamp`` (pyulog reads 8 bytes there, and aborts reading
  without one).
- subscriptions ('A'): an existing format, a msg_id used once (pyulog would drop the earlier
  subscription's data).
- data ('D'): after its subscription, payload exactly the record size pyulog expects (the format
  minus trailing ``_padding`` fields); timestamps: below :data:`MAX_TIMESTAMP_US`, none more
  than :data:`MAX_AHEAD_US` ahead of every earlier data timestamp and the header start; within
  one msg_id none more than :data:`MAX_BACKWARD_US` before the previous one (the ULog spec
  requires them monotonic; timestamp 0 is skipped, PX4 publishes some topics with it).
- info, parameters ('I', 'M', 'P', 'Q'): a key ``type name`` that fits the message; a value of
  exactly the type's size for basic types and arrays of them; parameters are int32_t or float
  (the ULog spec's only parameter types); ``ver_sw_release`` an integer.
- 'L'/'C' at least 9/11 bytes with a timestamp not ahead of the data by more than
  :data:`MAX_AHEAD_US`; 'O' 2 bytes, 'R' 2 bytes, 'S' 8 bytes.

What is NOT corruption here: timestamps of a topic's first samples far before the header start
(the logger writes the last value of every topic, published at boot or queued, when it
subscribes), older timestamps of other topics (vehicle_command is queued), dropouts, appended
data, unknown message types. Bit flips inside values cannot be detected (ULog has no checksum);
they can change results, not the resources a replay takes.

A structurally sound log can still be too big: :func:`replay_memory_bytes` estimates the peak
memory of a replay (pyulog's buffers and field objects, fwland's arrays, and per detector cycle
what ``fwland replay`` measured; :data:`BYTES_PER_CYCLE`) from the scan, before anything is
parsed, and :func:`check_replay_memory` refuses a log above the limit (:func:`memory_limit_bytes`,
``FWLAND_REPLAY_MAX_GB``, default :data:`DEFAULT_MAX_GB`).
"""

from __future__ import annotations

import itertools
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fwland.core.errors import FwlandError, InputFileError

#: ULog file header: 7 magic bytes, version byte, uint64 start timestamp (ULog spec).
HEADER_SIZE = 16
MAGIC = b"ULog\x01\x12\x35"
#: The sync message's payload (ULog spec 'S'); pyulog searches for it to recover.
SYNC_BYTES = b"\x2f\x73\x13\x20\x25\x0c\xbb\x12"
#: pyulog treats a message of unknown type larger than this as corruption (core.py,
#: ``_check_packet_corruption``).
MAX_UNKNOWN_SIZE = 10000
#: Largest D payload after the msg_id: msg_size is a uint16.
MAX_RECORD_BYTES = 0xFFFF - 2
#: pyulog 1.3's largest accepted array size (``MessageFormat._extract_type``).
MAX_ARRAY = 0xFFFF
#: Deepest nesting of formats accepted (PX4's deepest is 2: e.g. esc_status.esc[8].esc_report).
MAX_NESTING = 16
#: Flattened fields over all subscriptions (pyulog keeps one object per field per subscription;
#: the largest bundled log has about 18000).
MAX_TOTAL_FIELDS = 1 << 20
#: A data timestamp more than this ahead of every earlier one (and the header start) is corrupt:
#: the bundled logs stay within 0.05 s; PX4 dropouts are at most 65.5 s each (uint16 ms).
MAX_AHEAD_US = 600_000_000
#: Timestamps at or above this (2^53 us, 285 years) are corrupt: PX4 counts us since boot (SITL
#: lockstep: since 1970), and fwland's int64 / float64 arithmetic stays exact below it.
MAX_TIMESTAMP_US = 1 << 53
#: A timestamp of one msg_id more than this before the previous one is corrupt (spec: monotonic).
MAX_BACKWARD_US = 1_000_000
#: Measured peak memory of ``fwland replay`` per detector cycle, with margin: 1.25 GB for
#: 600 000 cycles (the bundled fixed-wing log stretched to 100 min, CLI, with and without plot).
BYTES_PER_CYCLE = 2500
#: Per flattened field of every subscription (a pyulog ``_FieldData`` and its name).
BYTES_PER_FIELD = 300
#: Per message other than data (pyulog keeps an object per logged string / changed parameter).
BYTES_PER_OTHER_MESSAGE = 400
#: Per sample of a topic fwland converts (timestamps, up to 8 float fields, sort copies).
BYTES_PER_USED_SAMPLE = 256
#: Default replay memory limit in GB (10^9 bytes); ``FWLAND_REPLAY_MAX_GB`` overrides it.
DEFAULT_MAX_GB = 4.0
MAX_GB_ENV = "FWLAND_REPLAY_MAX_GB"
#: Highest detector rate of any profile (fwland.core.profiles); the cycle count is bounded by it.
MAX_RATE_HZ = 100.0
#: Topics each detector input may come from (fwland.logs.ulog: local position, then the
#: firmware's topic or sensor_combined for acceleration and gyro), multi instance 0.
REPLAY_INPUTS: Mapping[str, tuple[str, ...]] = {
    "local position": ("vehicle_local_position",),
    "acceleration": ("vehicle_acceleration", "sensor_combined"),
    "gyro": ("vehicle_angular_velocity", "sensor_combined"),
}
#: Other topics fwland reads from a log (their samples are converted to float arrays).
REPLAY_TOPICS = (
    "vehicle_local_position", "vehicle_acceleration", "sensor_combined",
    "vehicle_angular_velocity", "airspeed_validated", "airspeed", "actuator_armed",
    "vehicle_status", "launch_detection_status", "vehicle_land_detected",
)  # fmt: skip

BASIC_TYPES: Mapping[str, int] = {
    "int8_t": 1, "uint8_t": 1, "int16_t": 2, "uint16_t": 2, "int32_t": 4, "uint32_t": 4,
    "int64_t": 8, "uint64_t": 8, "float": 4, "double": 8, "bool": 1, "char": 1,
}  # fmt: skip
PARAM_TYPES = ("int32_t", "float")
#: Info keys fwland interprets, and the types it can interpret.
INFO_TYPES: Mapping[str, tuple[str, ...]] = {
    "ver_sw_release": ("uint32_t", "int32_t", "uint64_t", "int64_t")
}
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_FIELD = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)(?:\[([0-9]{1,5})\])? ([A-Za-z_][A-Za-z0-9_]*)")
_TYPE = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)(?:\[([0-9]{1,5})\])?")
_DEFINITION_TYPES = frozenset(b"BFIMPQ")
_DATA_TYPES = frozenset(b"AIMPQLCDOSR")
_DATA_STARTS = frozenset(b"ALC")
_KNOWN = frozenset(b"BFIMPQALCDOSR")
_FIXED_SIZES = {ord("O"): 2, ord("R"): 2, ord("S"): 8}
_CHUNK = 1 << 16
_U64_MAX = (1 << 64) - 1
_NO_SUB = np.iinfo(np.int64).max


@dataclass(frozen=True)
class TopicScan:
    """One subscription ('A') and its data messages. Timestamps in us, zeros included."""

    name: str
    multi_id: int
    msg_id: int
    record_bytes: int
    fields: int
    count: int
    t_min_us: int
    t_max_us: int


@dataclass(frozen=True)
class ScanResult:
    """What the scan learnt about a structurally sound log (see the module docstring)."""

    path: str
    size_bytes: int
    start_us: int
    data_offset: int
    messages: int
    unknown_messages: int
    truncated_at: int | None
    last_us: int
    topics: tuple[TopicScan, ...]

    def topic(self, name: str, multi_id: int = 0) -> TopicScan | None:
        return next((t for t in self.topics if (t.name, t.multi_id) == (name, multi_id)), None)


class _CorruptError(Exception):
    def __init__(self, offset: int, what: str) -> None:
        super().__init__(offset, what)
        self.offset, self.what = offset, what


@dataclass(frozen=True)
class _Format:
    offset: int
    fields: tuple[tuple[str, int, str], ...]  # (type, array size or 0, name)


@dataclass(frozen=True)
class _Layout:
    bytes: int
    fields: int


def scan_ulog(path: str | Path) -> ScanResult:
    """Scan the ULog at ``path`` (see the module docstring); raise InputFileError if corrupt.

    The file's size is checked against the memory limit before it is read (a replay holds the
    whole file at least twice: here, and in pyulog's buffers).
    """
    p = Path(path)
    size = p.stat().st_size
    limit = memory_limit_bytes()
    if 2 * size > limit:
        raise InputFileError(
            f"{p}: the log is {size / 1e9:.1f} GB; replaying it needs more than the memory "
            f"limit of {limit / 1e9:.1f} GB (set {MAX_GB_ENV} to raise it)"
        )
    return scan_bytes(p.read_bytes(), str(p))


def scan_bytes(data: bytes, name: str = "<ulog>") -> ScanResult:
    """Scan ULog bytes; ``name`` is used in messages. Raises InputFileError if corrupt."""
    if len(data) < HEADER_SIZE or data[:7] != MAGIC:
        raise InputFileError(f"{name}: not a PX4 ULog file (no ULog header); pass a .ulg log")
    try:
        return _Scanner(data, name).run()
    except _CorruptError as exc:
        raise InputFileError(
            f"{name}: the ULog is corrupt at byte {exc.offset}: {exc.what}; the file is damaged "
            f"(re-download or re-copy the log)"
        ) from None


class _Scanner:
    def __init__(self, data: bytes, name: str) -> None:
        self.data, self.name, self.n = data, name, len(data)
        self.u8 = np.frombuffer(data, dtype=np.uint8)
        self.start_us = int.from_bytes(data[8:16], "little")
        self.formats: dict[str, _Format] = {}
        self.layouts: dict[str, _Layout] = {}
        self.subs: dict[int, tuple[str, int, int, int, int]] = {}  # msg_id -> name, multi, ...
        self.sub_offset = np.full(65536, _NO_SUB, dtype=np.int64)
        self.record = np.full(65536, -1, dtype=np.int64)
        self.ts_offset = np.zeros(65536, dtype=np.int64)
        self.count = np.zeros(65536, dtype=np.int64)
        self.t_min = np.full(65536, _U64_MAX, dtype=np.uint64)
        self.t_max = np.zeros(65536, dtype=np.uint64)
        self.t_last = np.zeros(65536, dtype=np.uint64)  # last nonzero timestamp per msg_id
        self.clock = self.start_us  # max of the header start and all data timestamps so far
        self.last_us = 0
        self.total_fields = 0
        self.events: list[int] = []  # D offsets (>= 0) and -(offset + 1) of 'L'/'C'
        self.appended: list[int] = []
        self.messages = self.unknown = 0

    # ------------------------------------------------------------------ walk

    def run(self) -> ScanResult:
        if self.start_us >= MAX_TIMESTAMP_US:
            raise _CorruptError(
                8, f"the header's start timestamp {self.start_us} us is implausible"
            )
        pos = self._definitions(HEADER_SIZE)
        data_offset = pos
        for off in self.appended:
            if off < data_offset:
                raise _CorruptError(
                    HEADER_SIZE,
                    f"appended-data offset {off} is inside the "
                    f"definitions section (which ends at byte {data_offset})",
                )
        truncated = None
        bounds = [*self.appended, self.n]
        for i, end in enumerate(bounds):
            pos, cut = self._data(pos, end, last=i == len(bounds) - 1)
            if cut is not None:
                truncated = cut
            if i < len(bounds) - 1:
                # pyulog 1.3 turns its subscriptions into data at each appended-data offset:
                # data after it needs a subscription after it
                self._flush()
                self.sub_offset[:] = _NO_SUB
                pos = end
        self._flush()
        if self.last_us and self.start_us > self.last_us + MAX_AHEAD_US:
            raise _CorruptError(
                8,
                f"the header's start timestamp is {_span(self.start_us - self.last_us)}"
                f" after the last data timestamp",
            )
        topics = tuple(
            TopicScan(
                name,
                multi,
                mid,
                int(self.record[mid]),
                fields,
                int(self.count[mid]),
                int(self.t_min[mid]) if self.count[mid] else 0,
                int(self.t_max[mid]),
            )
            for mid, (name, multi, _off, _rec, fields) in sorted(self.subs.items())
        )
        return ScanResult(
            self.name,
            self.n,
            self.start_us,
            data_offset,
            self.messages,
            self.unknown,
            truncated,
            self.last_us,
            topics,
        )

    def _definitions(self, pos: int) -> int:
        """Walk the definitions section; return the offset of the first data-section message."""
        n, data = self.n, self.data
        while pos + 3 <= n:
            size = data[pos] | (data[pos + 1] << 8)
            typ = data[pos + 2]
            if typ in _DATA_STARTS:
                return pos
            nxt = pos + 3 + size
            if nxt > n:
                self._check_cut(pos, size, typ)
                return pos  # truncated in the definitions: _data reports the cut
            self.messages += 1
            payload = data[pos + 3 : nxt]
            if typ == 0x46:  # 'F'
                self._format(pos, payload)
            elif typ in _DEFINITION_TYPES:
                self._info_like(pos, typ, payload)
            elif typ in _KNOWN:
                raise _CorruptError(
                    pos, f"a message of type '{chr(typ)}' in the definitions section"
                )
            else:
                self._unknown(pos, size, typ, payload, in_data=False)
            pos = nxt
        return pos

    def _data(self, pos: int, end: int, *, last: bool) -> tuple[int, int | None]:
        """Walk data-section messages from ``pos`` up to ``end``; return (pos, truncated_at).

        Before an appended-data offset (``last`` False) a message running past ``end`` is the
        cut-off end of the original log and is skipped, as pyulog does; at the file's end it
        is a truncation (or corruption, if its header is implausible).
        """
        data, events = self.data, self.events
        while pos + 3 <= end:
            size = data[pos] | (data[pos + 1] << 8)
            typ = data[pos + 2]
            nxt = pos + 3 + size
            if nxt > end:
                break
            self.messages += 1
            if typ == 0x44:  # 'D': checked in bulk by _flush
                if size < 10:
                    self._fail(
                        pos, f"a data message of {size} bytes (at least 10: msg_id and timestamp)"
                    )
                events.append(pos)
                if len(events) >= _CHUNK:
                    self._flush()
            else:
                self._other(pos, size, typ)
            pos = nxt
        if pos >= end or not last:
            return pos, None
        if pos + 3 <= end:
            size = data[pos] | (data[pos + 1] << 8)
            self._flush()
            self._check_cut(pos, size, data[pos + 2])
        return pos, pos

    def _fail(self, pos: int, what: str) -> None:
        """Raise for the message at ``pos``, after reporting any earlier bad data message."""
        self._flush()
        raise _CorruptError(pos, what)

    def _check_cut(self, pos: int, size: int, typ: int) -> None:
        """A message at ``pos`` runs past the end of the file: a cut-off log, unless implausible."""
        beyond = (
            f"a message of {size} bytes at byte {pos} runs past the end of the file "
            f"({self.n} bytes)"
        )
        if typ == 0 or size == 0 or (typ not in _KNOWN and size > MAX_UNKNOWN_SIZE):
            raise _CorruptError(
                pos, f"{beyond}, and its header (type {typ}) is not a ULog message's"
            )
        if typ == 0x44 and pos + 5 <= self.n:
            mid = self.data[pos + 3] | (self.data[pos + 4] << 8)
            if mid not in self.subs or size - 2 != self.record[mid]:
                raise _CorruptError(pos, f"{beyond}, and no subscription has data of that size")
        if typ in _FIXED_SIZES and size != _FIXED_SIZES[typ]:
            raise _CorruptError(
                pos, f"{beyond}, and a message of type '{chr(typ)}' has {_FIXED_SIZES[typ]}"
            )

    # ------------------------------------------------------------------ message kinds

    def _other(self, pos: int, size: int, typ: int) -> None:
        payload = self.data[pos + 3 : pos + 3 + size]
        try:
            if typ == 0x41:  # 'A'
                self._subscribe(pos, payload)
            elif typ in (0x4C, 0x43):  # 'L', 'C'
                need = 9 if typ == 0x4C else 11
                if size < need:
                    raise _CorruptError(
                        pos, f"a message of type '{chr(typ)}' of {size} bytes (at least {need})"
                    )
                self.events.append(-(pos + 1))
            elif typ in _FIXED_SIZES:
                if size != _FIXED_SIZES[typ]:
                    raise _CorruptError(
                        pos,
                        f"a message of type '{chr(typ)}' of {size} bytes "
                        f"({_FIXED_SIZES[typ]} expected)",
                    )
            elif typ in _DATA_TYPES:
                self._info_like(pos, typ, payload)
            elif typ in _KNOWN:
                raise _CorruptError(pos, f"a message of type '{chr(typ)}' in the data section")
            else:
                self._unknown(pos, size, typ, payload, in_data=True)
        except _CorruptError as exc:
            self._fail(exc.offset, exc.what)

    def _unknown(self, pos: int, size: int, typ: int, payload: bytes, *, in_data: bool) -> None:
        if typ == 0 or size == 0 or size > MAX_UNKNOWN_SIZE:
            raise _CorruptError(
                pos,
                f"a message header of type {typ} and {size} bytes (not a ULog "
                f"message: the framing is lost)",
            )
        if in_data and SYNC_BYTES in payload:
            raise _CorruptError(pos, f"a sync sequence inside a message of unknown type {typ}")
        self.unknown += 1

    def _format(self, pos: int, payload: bytes) -> None:
        text = _ascii(pos, payload, "format definition")
        name, sep, rest = text.partition(":")
        if not sep or ":" in rest or not _NAME.fullmatch(name):
            raise _CorruptError(
                pos, f"a format definition that is not 'name:fields' ({text[:40]!r})"
            )
        fields = []
        for item in rest.split(";"):
            if not item:
                continue
            m = _FIELD.fullmatch(item)
            if m is None:
                raise _CorruptError(pos, f"format {name}: field {item[:40]!r} is not 'type name'")
            array = int(m.group(2)) if m.group(2) is not None else 0
            if m.group(2) is not None and not 1 <= array <= MAX_ARRAY:
                raise _CorruptError(pos, f"format {name}: array size {array} of {m.group(3)}")
            fields.append((m.group(1), array, m.group(3)))
        seen: set[str] = set()
        for _t, _a, fname in fields:
            if fname in seen:
                raise _CorruptError(pos, f"format {name}: field {fname} is defined twice")
            seen.add(fname)
        old = self.formats.get(name)
        if old is not None and old.fields != tuple(fields):
            raise _CorruptError(pos, f"format {name} is defined twice, differently")
        self.formats[name] = _Format(pos, tuple(fields))

    def _layout(self, pos: int, name: str, stack: tuple[str, ...] = ()) -> _Layout:
        """Flattened size and field count of format ``name`` (memoised; bounded depth)."""
        done = self.layouts.get(name)
        if done is not None:
            return done
        if name in stack:
            raise _CorruptError(
                pos, f"format {name} contains itself ({' > '.join((*stack, name))})"
            )
        if len(stack) >= MAX_NESTING:
            raise _CorruptError(pos, f"formats nest more than {MAX_NESTING} deep ({name})")
        fmt = self.formats.get(name)
        if fmt is None:
            where = f" (used in {stack[-1]})" if stack else ""
            raise _CorruptError(pos, f"format {name}{where} is not defined")
        size = fields = 0
        for typ, array, _fname in fmt.fields:
            k = max(array, 1)
            if typ in BASIC_TYPES:
                size, fields = size + BASIC_TYPES[typ] * k, fields + k
            else:
                sub = self._layout(pos, typ, (*stack, name))
                size, fields = size + sub.bytes * k, fields + sub.fields * k
        out = _Layout(size, fields)
        self.layouts[name] = out
        return out

    def _subscribe(self, pos: int, payload: bytes) -> None:
        if len(payload) < 4:
            raise _CorruptError(pos, f"a subscription of {len(payload)} bytes (at least 4)")
        multi, mid = payload[0], payload[1] | (payload[2] << 8)
        name = _ascii(pos, payload[3:], "subscription name")
        if not _NAME.fullmatch(name):
            raise _CorruptError(pos, f"a subscription to {name[:40]!r}, not a message name")
        if mid in self.subs:
            raise _CorruptError(pos, f"msg_id {mid} subscribed twice ({self.subs[mid][0]}, {name})")
        if name not in self.formats:
            raise _CorruptError(pos, f"a subscription to {name}, whose format is not defined")
        layout = self._layout(pos, name)  # pyulog flattens all of it, then drops padding
        self.total_fields += layout.fields
        if self.total_fields > MAX_TOTAL_FIELDS:
            raise _CorruptError(
                pos,
                f"the subscriptions flatten to more than {MAX_TOTAL_FIELDS} "
                f"fields (pyulog keeps an object per field)",
            )
        fields = list(self.formats[name].fields)
        while fields and fields[-1][2].startswith("_padding"):  # pyulog drops trailing padding
            fields.pop()
        record = nfields = 0
        ts_off = -1
        for typ, array, fname in fields:
            if fname == "timestamp" and ts_off < 0 and array == 0 and typ in BASIC_TYPES:
                if typ != "uint64_t":
                    raise _CorruptError(pos, f"{name}.timestamp is {typ} (pyulog reads uint64_t)")
                ts_off = record
            sub = _Layout(BASIC_TYPES[typ], 1) if typ in BASIC_TYPES else self.layouts[typ]
            record += sub.bytes * max(array, 1)
            nfields += sub.fields * max(array, 1)
        if ts_off < 0:
            raise _CorruptError(pos, f"format {name} has no uint64_t timestamp field")
        if record > MAX_RECORD_BYTES:
            raise _CorruptError(
                pos, f"format {name} is {record} bytes (at most {MAX_RECORD_BYTES} can be logged)"
            )
        self.subs[mid] = (name, multi, pos, record, nfields)
        self.sub_offset[mid], self.record[mid], self.ts_offset[mid] = pos, record, ts_off

    def _info_like(self, pos: int, typ: int, payload: bytes) -> None:
        """'B', 'I', 'M', 'P', 'Q' (pyulog's _MessageInfo and _MessageFlagBits)."""
        kind = chr(typ)
        if typ == 0x42:  # 'B'
            self._flag_bits(pos, payload)
            return
        body = payload[1:] if kind in "MQ" else payload
        if not body or body[0] == 0 or 1 + body[0] > len(body):
            raise _CorruptError(pos, f"a message of type '{kind}' whose key does not fit in it")
        key = _ascii(pos, body[1 : 1 + body[0]], f"'{kind}' key")
        parts = key.split(" ")
        m = _TYPE.fullmatch(parts[0]) if len(parts) == 2 else None
        if m is None or not _NAME.fullmatch(parts[1]):
            raise _CorruptError(
                pos, f"a key of a '{kind}' message that is not 'type name' ({key[:40]!r})"
            )
        vtype, vname = parts
        value = body[1 + body[0] :]
        base, array = m.group(1), int(m.group(2) or 0)
        if kind in "PQ" and vtype not in PARAM_TYPES:
            raise _CorruptError(pos, f"parameter {vname} of type {vtype} (int32_t or float)")
        if vname in INFO_TYPES and kind == "I" and vtype not in INFO_TYPES[vname]:
            raise _CorruptError(pos, f"info {vname} of type {vtype}")
        if base in BASIC_TYPES and base != "char":
            need = BASIC_TYPES[base] * max(array, 1)
            if len(value) != need:
                raise _CorruptError(pos, f"'{kind}' {vname}: a {vtype} value of {len(value)} bytes")

    def _flag_bits(self, pos: int, payload: bytes) -> None:
        if pos != HEADER_SIZE:
            raise _CorruptError(pos, "a flag-bits message that is not the first message")
        if len(payload) < 40:
            raise _CorruptError(pos, f"a flag-bits message of {len(payload)} bytes (at least 40)")
        incompat = payload[8:16]
        if incompat[0] & ~1 or any(incompat[1:]):
            raise _CorruptError(
                pos, f"unknown incompatible flags {incompat.hex()} (pyulog refuses such a log too)"
            )
        offsets = [int.from_bytes(payload[16 + 8 * i : 24 + 8 * i], "little") for i in range(3)]
        while offsets and offsets[-1] == 0:
            offsets.pop()
        if not incompat[0] & 1 or not offsets:
            return
        if any(b <= a for a, b in itertools.pairwise(offsets)) or offsets[-1] > self.n:
            raise _CorruptError(
                pos,
                f"appended-data offsets {offsets} are not increasing offsets "
                f"inside the file ({self.n} bytes)",
            )
        self.appended = offsets

    # ------------------------------------------------------------------ data, in bulk

    def _flush(self) -> None:
        """Check the pending data and logged-string messages; update per-topic statistics."""
        if not self.events:
            return
        ev = np.asarray(self.events, dtype=np.int64)
        self.events.clear()
        u8, bad = self.u8, []
        is_d = ev >= 0
        off = np.where(is_d, ev, -ev - 1)
        d_idx = np.flatnonzero(is_d)
        d_off = off[d_idx]
        mid = u8[d_off + 3].astype(np.int64) | (u8[d_off + 4].astype(np.int64) << 8)
        size = u8[d_off].astype(np.int64) | (u8[d_off + 1].astype(np.int64) << 8)
        unsub = self.sub_offset[mid] > d_off
        if unsub.any():
            i = int(np.argmax(unsub))
            what = f"data for msg_id {int(mid[i])}, which has no subscription before it"
            if int(mid[i]) in self.subs:
                what += " (pyulog forgets subscriptions at an appended-data offset)"
            bad.append((int(d_off[i]), what))
        wrong = ~unsub & (size - 2 != self.record[mid])
        if wrong.any():
            i = int(np.argmax(wrong))
            bad.append(
                (
                    int(d_off[i]),
                    f"{self._topic(mid[i])} data of {int(size[i]) - 2} bytes; "
                    f"its format has {int(self.record[mid[i]])}",
                )
            )
        ok = ~unsub & ~wrong
        # timestamp positions: D at its format's timestamp field (bad ones at the payload start,
        # which has 8 bytes: size >= 10), 'L' after log_level, 'C' after log_level and tag
        ts_pos = np.zeros(ev.size, dtype=np.int64)
        ts_pos[d_idx] = d_off + 5 + np.where(ok, self.ts_offset[mid], 0)
        lc = np.flatnonzero(~is_d)
        ts_pos[lc] = off[lc] + np.where(u8[off[lc] + 2] == 0x4C, 4, 6)
        ts = u8[ts_pos[:, None] + np.arange(8)].copy().view("<u8").ravel()
        ts[d_idx[~ok]] = 0  # reported above; not a timestamp
        # ahead of the clock (the max of the header start and all earlier data timestamps)
        d_ts = np.where(is_d, ts, np.uint64(0))
        clock = np.maximum.accumulate(np.concatenate([[np.uint64(self.clock)], d_ts]))[:-1]
        huge = ts >= np.uint64(MAX_TIMESTAMP_US)
        if huge.any():
            i = int(np.argmax(huge))
            bad.append(
                (
                    int(off[i]),
                    f"{self._what(i, is_d, d_idx, mid)} timestamp of "
                    f"{_span(int(ts[i]))} (implausible)",
                )
            )
        ahead = ~huge & (
            ts > np.minimum(clock, np.uint64(MAX_TIMESTAMP_US)) + np.uint64(MAX_AHEAD_US)
        )
        if ahead.any():
            i = int(np.argmax(ahead))
            bad.append(
                (
                    int(off[i]),
                    f"{self._what(i, is_d, d_idx, mid)} timestamp "
                    f"{_span(int(ts[i]) - int(clock[i]))} ahead of all earlier data and the "
                    f"header start",
                )
            )
        # backwards within one msg_id (timestamp 0 skipped)
        t_d = ts[d_idx]
        nz = np.flatnonzero(t_d != 0)
        order = nz[np.argsort(mid[nz], kind="stable")]
        m_s, t_s = mid[order], t_d[order]
        first = np.ones(m_s.size, dtype=bool)
        first[1:] = m_s[1:] != m_s[:-1]
        prev = np.where(first, self.t_last[m_s], np.concatenate([[np.uint64(0)], t_s[:-1]]))
        back = (prev > t_s) & (prev - t_s > np.uint64(MAX_BACKWARD_US))
        if back.any():
            k = int(np.argmin(np.where(back, order, np.iinfo(np.int64).max)))
            bad.append(
                (
                    int(d_off[order[k]]),
                    f"a {self._topic(m_s[k])} timestamp "
                    f"{_span(int(prev[k]) - int(t_s[k]))} before the previous one",
                )
            )
        if bad:
            raise _CorruptError(*min(bad))
        last = np.ones(m_s.size, dtype=bool)
        last[:-1] = ~first[1:]
        self.t_last[m_s[last]] = t_s[last]
        self.count += np.bincount(mid, minlength=65536)
        np.minimum.at(self.t_min, mid, t_d)
        np.maximum.at(self.t_max, mid, t_d)
        if t_d.size:
            self.last_us = max(self.last_us, int(t_d.max()))
        self.clock = max(self.clock, self.last_us)

    def _what(self, i: int, is_d: Any, d_idx: Any, mid: Any) -> str:
        """'a <topic>' for event ``i`` of a flush, or 'a log message'."""
        if not is_d[i]:
            return "a log message"
        return f"a {self._topic(mid[np.searchsorted(d_idx, i)])}"

    def _topic(self, mid: object) -> str:
        return self.subs[int(mid)][0]  # type: ignore[call-overload]


def _ascii(pos: int, raw: bytes, what: str) -> str:
    try:
        return raw.decode("ascii")
    except UnicodeDecodeError:
        raise _CorruptError(pos, f"a {what} that is not ASCII text") from None


def _span(us: int) -> str:
    """A duration in us, readably."""
    s = us / 1e6
    for unit, size in (("years", 365.25 * 86400), ("days", 86400), ("h", 3600), ("min", 60)):
        if s >= size:
            return f"{s / size:.3g} {unit}"
    return f"{s:.3g} s"


# ------------------------------------------------------------------ memory


def memory_limit_bytes(environ: Mapping[str, str] | None = None) -> int:
    """The replay memory limit: ``FWLAND_REPLAY_MAX_GB`` (GB, 10^9 bytes) or the default."""
    env = os.environ if environ is None else environ
    raw = env.get(MAX_GB_ENV, "").strip()
    if not raw:
        return int(DEFAULT_MAX_GB * 1e9)
    try:
        gb = float(raw)
    except ValueError:
        gb = float("nan")
    if not 0 < gb < 1e6:
        raise FwlandError(f"{MAX_GB_ENV} must be a number of GB between 0 and 1e6, got {raw!r}")
    return int(gb * 1e9)


def replay_cycles(scan: ScanResult, rate_hz: float = MAX_RATE_HZ) -> int:
    """Upper bound of the detector cycles a replay of the scanned log steps (0: cannot replay).

    The cycle clock runs from when local position, acceleration and gyro have all been logged
    to the last sample of any of them (fwland.logs.ulog.cycle_clock).
    """
    firsts: list[int] = []
    lasts: list[int] = []
    for names in REPLAY_INPUTS.values():
        tops = [t for t in (scan.topic(n) for n in names) if t is not None and t.count]
        if not tops:
            return 0
        firsts.append(min(t.t_min_us for t in tops))
        lasts.extend(t.t_max_us for t in tops)
    span_us = max(lasts) - max(firsts)
    return max(0, int(span_us * rate_hz / 1e6) + 1)


def replay_memory_bytes(scan: ScanResult, rate_hz: float = MAX_RATE_HZ) -> int:
    """Estimated peak memory of replaying the scanned log, in bytes (module docstring)."""
    data = sum(t.count * t.record_bytes for t in scan.topics)
    fields = sum(t.fields for t in scan.topics)
    data_msgs = sum(t.count for t in scan.topics)
    used = sum(t.count for t in scan.topics if t.name in REPLAY_TOPICS and t.multi_id == 0)
    return (
        2 * scan.size_bytes
        + data
        + BYTES_PER_FIELD * fields
        + BYTES_PER_OTHER_MESSAGE * (scan.messages - data_msgs)
        + BYTES_PER_USED_SAMPLE * used
        + BYTES_PER_CYCLE * replay_cycles(scan, rate_hz)
    )


def check_replay_memory(scan: ScanResult, limit_bytes: int | None = None) -> int:
    """Raise InputFileError if a replay of the scanned log would exceed the memory limit;
    return the estimate in bytes."""
    limit = memory_limit_bytes() if limit_bytes is None else limit_bytes
    need = replay_memory_bytes(scan)
    if need > limit:
        cycles = replay_cycles(scan)
        raise InputFileError(
            f"{scan.path}: replaying this log would need about {need / 1e9:.1f} GB of memory "
            f"({cycles} detector cycles, {_span(int(cycles / MAX_RATE_HZ * 1e6))} of log at "
            f"{MAX_RATE_HZ:g} Hz), more than the limit of {limit / 1e9:.1f} GB (set {MAX_GB_ENV} "
            f"to raise it)"
        )
    return need
