"""px4-main in ``fwland replay``: vehicle_attitude from the log, the version rule, the refusal.

The real log: tests/data/ulog/fw_f16_v1.11.3_takeoff.ulg (vehicle_attitude at 20 Hz).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fwland.core.errors import FwlandError
from fwland.logs import replay, ulog
from fwland.logs import topics as tp
from tests.helpers import real_log

LOG = real_log()


def test_the_attitude_is_read_at_20_hz_and_held_at_the_detector_cycles() -> None:
    data = ulog.read_ulog(LOG)
    att = data.topics.attitude
    assert att is not None and att.source == "vehicle_attitude.q"
    assert att.rate_hz == pytest.approx(20.0, abs=0.1)
    norm = np.sqrt(sum(att.values[f"q{i}"] ** 2 for i in range(4)))
    np.testing.assert_allclose(norm, 1.0, atol=1e-6)
    inp = tp.resample(data.topics, 100.0)
    first = float(att.t_s[0])
    assert not inp.q_received[inp.t_s < first].any() and inp.q_received[inp.t_s >= first].all()
    k = int(np.searchsorted(inp.t_s, 30.0))  # held: the last logged sample at or before
    j = int(np.searchsorted(att.t_s, inp.t_s[k], side="right")) - 1
    assert inp.q0[k] == att.values["q0"][j] and inp.q3[k] == att.values["q3"][j]


def test_px4_main_replays_the_f16_log_and_its_f_acc_at_rest_is_near_zero() -> None:
    """Measured on the log: F_acc over the first 40 s (armed at rest, attitude 1.2 deg roll)
    has median 0.25 m/s^2 body-frame (px4-1.18) and 0.05 earth-frame (px4-main); in the
    roll-out and climb (48-60 s) the earth frame reads more (centripetal and climb
    accelerations): median 2.44 vs 2.65, p95 5.72 vs 6.96 m/s^2. The one logged takeoff is
    reproduced the same way (ground speed decides it)."""
    old = replay.replay(LOG, profile="px4-1.18")
    new = replay.replay(LOG, profile="px4-main")
    t = new.inputs.t_s
    rest, climb = t < 40.0, (t > 48.0) & (t < 60.0)
    f_old, f_new = old.output.f_accel_m_s2, new.output.f_accel_m_s2
    assert np.median(f_old[rest]) == pytest.approx(0.25, abs=0.02)
    assert np.median(f_new[rest]) == pytest.approx(0.05, abs=0.01)
    assert np.median(f_new[climb]) > np.median(f_old[climb])
    assert np.percentile(f_new[climb], 95) == pytest.approx(6.96, abs=0.1)
    assert new.agrees and new.matches[0].diff_s == pytest.approx(old.matches[0].diff_s)


def test_px4_main_without_vehicle_attitude_uses_the_estimators_acceleration(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """px4-main's F_acc is the earth-frame, gravity-compensated horizontal acceleration: without
    the attitude, the estimator's own NED acceleration stands in (identity attitude: rotate
    nothing), named as a substitution; without that as well the log is refused."""
    data = ulog.read_ulog(LOG)
    no_att = dataclasses.replace(data, topics=dataclasses.replace(data.topics, attitude=None))
    monkeypatch.setattr(replay.ulog, "read_ulog", lambda *a, **k: no_att)
    res = replay.replay(LOG, profile="px4-main")
    assert res.agrees
    assert res.log.topics.accel.source == "vehicle_local_position.ax/ay/az"
    assert [s.input for s in res.substitutions] == ["attitude (px4-main's earth-frame F_acc)"]
    assert (res.inputs.q0 == 1.0).all() and res.inputs.q_received.all()
    assert replay.replay(LOG, profile="px4-1.18").agrees  # the older profiles do not need it
    bare = dataclasses.replace(no_att, topics=dataclasses.replace(no_att.topics, lpos_accel=None))
    monkeypatch.setattr(replay.ulog, "read_ulog", lambda *a, **k: bare)
    with pytest.raises(FwlandError, match=r"px4-main needs the attitude.*--profile px4-1\.18"):
        replay.replay(LOG, profile="px4-main")


def meta(
    version: tuple[int, int, int] | None, kind: int | None, branch: str = "", trig: bool = True
) -> tp.LogMeta:
    params = {"LNDFW_TRIG_TIME": 2.0} if trig else {}
    return tp.LogMeta(
        "x.ulg", version, "v?", "hw", "fixed wing", 1.0, params, release_type=kind, branch=branch
    )


@pytest.mark.parametrize(
    ("version", "kind", "branch", "profile", "ambiguous"),
    [
        ((1, 18, 0), 64, "main", "px4-main", True),  # main after the 1.18 branch point
        ((1, 19, 0), 64, "main", "px4-main", True),
        ((1, 17, 0), 64, "main", "px4-1.18", False),  # main before 1.18: before PR #28216
        ((1, 18, 0), 64, "release/1.18", "px4-1.18", False),
        ((1, 18, 0), 64, "", "px4-main", True),  # v1.18.0-alpha1-N-g...: main, or a 1.18 alpha
        ((1, 18, 0), 0, "", "px4-1.18", True),  # dev: release/1.18 work or a -dirty main build
        ((1, 18, 0), 128, "", "px4-1.18", False),
        ((1, 18, 1), 255, "", "px4-1.18", False),
        ((1, 19, 0), 0, "", "px4-main", False),  # newer than any release profile
        ((1, 16, 1), 192, "", "px4-1.18", False),
    ],
)
def test_the_version_rule_picks_px4_main_for_main_builds(
    version: tuple[int, int, int], kind: int, branch: str, profile: str, ambiguous: bool
) -> None:
    for trig in (True, False):  # by LNDFW_TRIG_TIME, or by the version alone
        prof, why = replay.choose_profile(meta(version, kind, branch, trig))
        assert prof.name == profile, why
        assert ("ambiguous" in why) == ambiguous, why


def test_the_release_type_and_branch_come_from_the_log_info() -> None:
    assert ulog._release_type({"ver_sw_release": 0x01120040}) == 64
    assert ulog._release_type({}) is None
    m = ulog.read_ulog(LOG).meta
    assert (m.release_type, m.branch) == (255, "")  # v1.11.3 release, no ver_sw_branch
    assert replay.choose_profile(m)[0].name == "px4-1.11"  # unchanged for old logs


def test_holding_the_20_hz_attitude_costs_little_against_interpolating_it() -> None:
    """Measured on the log (docs/replay.md): the earth-frame horizontal specific force at the
    200 Hz accelerometer samples with the 20 Hz attitude held (what the replay does) vs
    interpolated differs by p95 0.05 m/s^2 at rest (< 40 s) and 0.25 m/s^2 in the roll-out and
    climb (48-60 s), small against LNDFW_XYACC_MAX (>= 2)."""
    data = ulog.read_ulog(LOG)
    acc, att = data.topics.accel, data.topics.attitude
    assert att is not None
    t = acc.t_s
    keep = (t >= att.t_s[0]) & (t <= att.t_s[-1])
    t = t[keep]
    a = np.array([acc.values[k][keep] for k in "xyz"])
    q_att = np.array([att.values[f"q{i}"] for i in range(4)])
    idx = np.searchsorted(att.t_s, t, side="right") - 1
    held = q_att[:, idx]
    interp = np.array([np.interp(t, att.t_s, q) for q in q_att])
    interp /= np.linalg.norm(interp, axis=0)

    def horizontal(q: np.ndarray) -> np.ndarray:
        w, x, y, z = q
        north = (1 - 2 * (y * y + z * z)) * a[0] + 2 * (x * y - w * z) * a[1]
        north += 2 * (x * z + w * y) * a[2]
        east = 2 * (x * y + w * z) * a[0] + (1 - 2 * (x * x + z * z)) * a[1]
        east += 2 * (y * z - w * x) * a[2]
        return np.hypot(north, east)

    diff = np.abs(horizontal(held) - horizontal(interp))
    assert np.percentile(diff[t < 40.0], 95) == pytest.approx(0.051, abs=0.005)
    assert np.percentile(diff[(t > 48.0) & (t < 60.0)], 95) == pytest.approx(0.250, abs=0.02)
