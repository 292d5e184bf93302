"""What PX4 itself decided in a multicopter / VTOL flight: the stages of
``vehicle_land_detected`` (published on every change of a stage, and once a second), or, without
it, the commander's "Takeoff detected" / "Landing detected" messages; and the disarms, named by
the commander's message ("Disarmed by landing", "... auto preflight disarming", "... RC
switch"). :func:`mc_reference` reads them from a parsed log's tables. Pure numpy.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from fwland.logs.mc_topics import (
    FloatArray,
    IntArray,
    Series,
    Tables,
    floats,
    logged_table,
    times_us,
)
from fwland.logs.topics import LoggedDisarm, name_disarms

#: vehicle_land_detected stages compared with the replay, in order.
STAGES = ("ground_contact", "maybe_landed", "landed", "freefall")


@dataclass(frozen=True)
class McLogReference:
    """What PX4 decided in the flight: the stage series of ``vehicle_land_detected`` (or only
    landed, from the commander's messages), and the disarms."""

    source: str  # "vehicle_land_detected", "commander messages" or "none"
    t_us: IntArray
    stages: Mapping[str, FloatArray]  # STAGES present -> 0/1 per sample (changes only for
    # "commander messages": every sample is a transition)
    disarms: tuple[LoggedDisarm, ...] = ()
    flags: Mapping[str, FloatArray] = field(default_factory=dict)  # in_descend, ... snapshots


def mc_reference(
    tables: Tables, start_us: int, messages: Sequence[tuple[float, str]], armed: Series | None
) -> McLogReference:
    """The logged stages and disarms (``messages``: (t_s since log start, text))."""
    disarms = _disarms(messages, armed, start_us)
    data = logged_table(tables, "vehicle_land_detected", "landed")
    if data is not None:
        stages = {k: floats(data, k) for k in STAGES if k in data}
        flags = {
            k: floats(data, k)
            for k in ("in_descend", "has_low_throttle", "vertical_movement", "rotational_movement")
            if k in data
        }
        return McLogReference("vehicle_land_detected", times_us(data), stages, disarms, flags)
    t, landed = [], []
    for t_s, text in messages:
        for phrase, value in (("Takeoff detected", 0.0), ("Landing detected", 1.0)):
            if phrase in text:
                t.append(start_us + round(t_s * 1e6))
                landed.append(value)
    if t:
        return McLogReference(
            "commander messages",
            np.asarray(t, dtype=np.int64),
            {"landed": np.asarray(landed)},
            disarms,
        )
    return McLogReference("none", np.zeros(0, np.int64), {}, disarms)


def _disarms(
    messages: Sequence[tuple[float, str]], armed: Series | None, start_us: int
) -> tuple[LoggedDisarm, ...]:
    """Each armed -> disarmed change of the armed input, named by the commander's message."""
    if armed is None:
        return ()
    a = armed.values["armed"] > 0.5
    idx = np.flatnonzero(a[:-1] & ~a[1:]) + 1
    return name_disarms(messages, [(int(armed.t_us[i]) - start_us) / 1e6 for i in idx])
