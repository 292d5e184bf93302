"""Property tests: the fast grid form equals the reference, exactly (DESIGN rule 6).

Traces are generated from a seed plus a few hypothesis-chosen knobs (NaN/inf rates, validity
dropouts, arming toggles, stale local position, clamps, timing jitter), built from blocks of
"ground" and "air" levels so that takeoffs, landings and auto-disarms actually happen.

The attitude knob (read by px4-main, whose F_acc is the earth-frame horizontal specific force):
``none`` (no q columns: F_acc never steps), ``level`` (tilts up to 15 deg), ``tilted`` (any
roll/yaw, pitch up to +-90 deg, turning over the trace), ``late`` (q_received only from a
random row on, NaN quaternions before), ``nan`` (a few NaN / inf / zero / non-unit quaternions
once received). With an attitude, the body specific force is the earth-frame horizontal level
plus gravity rotated into the body, so the earth-frame F_acc really crosses the thresholds.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fwland.core.params import ParamSet, make_params
from fwland.core.profiles import PROFILES
from fwland.detector import fast as fast_grid
from fwland.detector.fast import run_fast, run_grid
from fwland.detector.hysteresis import hysteresis_reference, rise_delayed
from fwland.detector.inputs import DetectorInputs
from fwland.detector.reference import run_reference
from tests.helpers import ATTITUDES, Knobs, knobs_st, make_trace


def point_st(profile: str) -> st.SearchStrategy[ParamSet]:
    has_trig = "LNDFW_TRIG_TIME" in PROFILES[profile].params
    lo_as = PROFILES[profile].params["LNDFW_AIRSPD_MAX"][1]
    lo_z = PROFILES[profile].params["LNDFW_VEL_Z_MAX"][1]
    values = {
        "LNDFW_AIRSPD_MAX": st.floats(lo_as, 12.0),
        "LNDFW_VELI_MAX": st.floats(2.0, 10.0),
        "LNDFW_VEL_XY_MAX": st.floats(0.5, 8.0),
        "LNDFW_VEL_Z_MAX": st.floats(lo_z, lo_z + 3.0),
        "COM_DISARM_LAND": st.sampled_from([-1.0, 0.0, 0.05, 0.3, 0.3, 0.7, 1.0, 2.0]),
        "COM_DISARM_PRFLT": st.sampled_from([-1.0] * 7 + [0.2, 1.0]),
    }
    if has_trig:
        values["LNDFW_TRIG_TIME"] = st.floats(0.1, 1.0)
        values["LNDFW_ROT_MAX"] = st.floats(0.0, 2.0)
    return st.fixed_dictionaries(values).map(lambda v: make_params(profile, v))


def assert_grid_equals_reference(inputs: DetectorInputs, points: list[ParamSet]) -> None:
    """The fast form equals the reference point by point, and solved every point itself (a
    fallback to the reference would make the equality trivially true)."""
    grid = run_grid(inputs, points)
    assert grid.reference_points == 0, "the fast form fell back to the reference"
    for j, ps in enumerate(points):
        ref = run_reference(inputs, ps)
        for name, mine in (
            ("landed", grid.landed),
            ("landed_raw", grid.landed_raw),
            ("disarm", grid.disarm),
            ("armed", grid.armed),
        ):
            np.testing.assert_array_equal(mine[:, j], getattr(ref, name), err_msg=f"{name} p{j}")
    fast = run_fast(inputs, points[0])
    ref0 = run_reference(inputs, points[0])
    for name in ref0.columns():
        np.testing.assert_array_equal(getattr(fast, name), getattr(ref0, name), err_msg=name)


@pytest.mark.parametrize("profile", list(PROFILES))
@settings(max_examples=45)
@given(data=st.data(), knobs=knobs_st)
def test_grid_equals_reference(profile: str, data: st.DataObject, knobs: Knobs) -> None:
    inputs = make_trace(knobs)
    points = data.draw(st.lists(point_st(profile), min_size=1, max_size=6))
    assert_grid_equals_reference(inputs, points)


MAX_NAMES = ("LNDFW_AIRSPD_MAX", "LNDFW_VELI_MAX", "LNDFW_VEL_XY_MAX", "LNDFW_VEL_Z_MAX")


@pytest.mark.parametrize("profile", list(PROFILES))
@settings(max_examples=30)
@given(data=st.data(), knobs=knobs_st)
def test_raising_a_max_threshold_never_turns_landed_into_flying(
    profile: str, data: st.DataObject, knobs: Knobs
) -> None:
    """With auto-disarm off and no clamp (the clamp freezes filters only while landed, so a
    higher threshold can hold them at other values), landed is monotone in every *_MAX."""
    knobs = Knobs(**{**knobs.__dict__, "clamps": False})
    inputs = make_trace(knobs)
    low = data.draw(point_st(profile)).with_values(
        {"COM_DISARM_LAND": -1.0, "COM_DISARM_PRFLT": -1.0}
    )
    names = [*MAX_NAMES, "LNDFW_ROT_MAX"] if "LNDFW_ROT_MAX" in low else list(MAX_NAMES)
    name = data.draw(st.sampled_from(names))
    spec_max = min(PROFILES[profile].params[_canonical(name, profile)][2], 1e3)
    higher = data.draw(st.floats(low[name], spec_max))
    high = low.with_values({name: higher})
    grid = run_grid(inputs, [low, high])
    assert grid.reference_points == 0
    assert not np.any(grid.landed[:, 0] & ~grid.landed[:, 1])
    assert not np.any(grid.landed_raw[:, 0] & ~grid.landed_raw[:, 1])


def _canonical(name: str, profile: str) -> str:
    return PROFILES[profile].accel_param if name == "LNDFW_VELI_MAX" else name


@settings(max_examples=25)
@given(data=st.data(), knobs=knobs_st, profile=st.sampled_from(list(PROFILES)))
def test_splitting_the_grid_into_chunks_changes_nothing(
    data: st.DataObject, knobs: Knobs, profile: str
) -> None:
    inputs = make_trace(knobs)
    points = data.draw(st.lists(point_st(profile), min_size=2, max_size=8))
    cut = data.draw(st.integers(1, len(points) - 1))
    whole = run_grid(inputs, points)
    parts = [run_grid(inputs, points[:cut]), run_grid(inputs, points[cut:])]
    for name in ("landed", "landed_raw", "disarm", "armed"):
        joined = np.concatenate([getattr(p, name) for p in parts], axis=1)
        np.testing.assert_array_equal(getattr(whole, name), joined, err_msg=name)
    old = fast_grid.CHUNK_CELLS
    try:
        fast_grid.CHUNK_CELLS = max(1, inputs.n * 2)  # two points per internal chunk
        small = run_grid(inputs, points)
    finally:
        fast_grid.CHUNK_CELLS = old
    for name in ("landed", "landed_raw", "disarm", "armed"):
        np.testing.assert_array_equal(getattr(whole, name), getattr(small, name), err_msg=name)


flight_knobs_st = st.builds(
    Knobs,
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(400, 900),
    rate_hz=st.just(100.0),
    jitter=st.booleans(),
    nan_rate=st.sampled_from([0.0, 0.0, 0.002]),
    invalid_rate=st.sampled_from([0.0, 0.05]),
    arm_toggles=st.sampled_from([0, 0, 0, 2]),
    stale=st.booleans(),
    clamps=st.booleans(),
    block_len=st.just(60.0),
    flight=st.just(True),
    attitude=st.sampled_from(ATTITUDES),
)


def disarm_point_st(profile: str) -> st.SearchStrategy[ParamSet]:
    has_trig = "LNDFW_TRIG_TIME" in PROFILES[profile].params
    values: dict[str, st.SearchStrategy[float]] = {
        "LNDFW_AIRSPD_MAX": st.floats(5.0, 8.0),
        "LNDFW_VEL_XY_MAX": st.floats(2.0, 8.0),
        "LNDFW_VEL_Z_MAX": st.floats(PROFILES[profile].params["LNDFW_VEL_Z_MAX"][1], 5.0),
        "COM_DISARM_LAND": st.floats(0.01, 1.5),
    }
    if has_trig:
        values["LNDFW_TRIG_TIME"] = st.floats(0.1, 0.8)
    return st.fixed_dictionaries(values).map(lambda v: make_params(profile, v))


@pytest.mark.parametrize("profile", list(PROFILES))
@settings(max_examples=30)
@given(data=st.data(), knobs=flight_knobs_st)
def test_grid_equals_reference_through_auto_disarm(
    profile: str, data: st.DataObject, knobs: Knobs
) -> None:
    """Flights that land: the fast form's auto-disarm path (not the fallback) is exercised."""
    inputs = make_trace(knobs)
    points = data.draw(st.lists(disarm_point_st(profile), min_size=1, max_size=5))
    assert_grid_equals_reference(inputs, points)


@pytest.mark.parametrize("attitude", ATTITUDES)
@settings(max_examples=20)
@given(data=st.data(), knobs=knobs_st)
def test_px4_main_grid_equals_reference_for_every_attitude_case(
    attitude: str, data: st.DataObject, knobs: Knobs
) -> None:
    """px4-main's earth-frame F_acc: every attitude case (none, level, large tilts, attitude
    appearing late, NaN / zero / non-unit quaternions), fast == reference, no fallback."""
    inputs = make_trace(Knobs(**{**knobs.__dict__, "attitude": attitude}))
    points = data.draw(st.lists(point_st("px4-main"), min_size=1, max_size=6))
    assert_grid_equals_reference(inputs, points)


def test_px4_main_generated_attitudes_reach_the_thresholds() -> None:
    """The generator is not vacuous for px4-main: with an attitude, F_acc crosses 8 m/s^2 in
    the air and stays near the earth-frame level on the ground, at large tilts too; without
    one it never moves."""
    base = {f.name: f.default for f in Knobs.__dataclass_fields__.values()}
    knobs = Knobs(**{**base, "seed": 3, "n": 900, "rate_hz": 100.0, "jitter": False,
                     "nan_rate": 0.0, "invalid_rate": 0.0, "arm_toggles": 0, "stale": False,
                     "clamps": False, "block_len": 60.0, "flight": True})  # fmt: skip
    ps = make_params("px4-main")
    for attitude in ("level", "tilted"):
        out = run_reference(make_trace(Knobs(**{**knobs.__dict__, "attitude": attitude})), ps)
        air = (np.arange(900) >= 180) & (np.arange(900) < 450)
        assert np.nanmax(out.f_accel_m_s2[air]) > 8.0
        assert np.nanmedian(out.f_accel_m_s2[600:]) < 3.0  # ground level 1 m/s^2 x 0.3..1.5
    none = run_reference(make_trace(Knobs(**{**knobs.__dict__, "attitude": "none"})), ps)
    assert not none.f_accel_m_s2.any()  # never received: F_acc never steps from 0


@settings(max_examples=60)
@given(
    values=st.lists(st.booleans(), min_size=0, max_size=200),
    steps=st.lists(st.integers(0, 30_000), min_size=200, max_size=200),
    delays=st.lists(st.one_of(st.just(0), st.integers(0, 300_000)), min_size=1, max_size=4),
)
def test_array_hysteresis_equals_px4_hysteresis(
    values: list[bool], steps: list[int], delays: list[int]
) -> None:
    """``rise_delayed`` (landed hysteresis over a grid) equals the scalar PX4 Hysteresis,
    including repeated timestamps (zero steps)."""
    v = np.array(values, dtype=bool)
    t = np.cumsum(np.array(steps[: v.size], dtype=np.int64))
    grid = rise_delayed(np.repeat(v[:, None], len(delays), axis=1), t, np.array(delays))
    for j, d in enumerate(delays):
        np.testing.assert_array_equal(grid[:, j], hysteresis_reference(v, t, True, 0, d))


def test_regression_clamp_pass_does_not_keep_a_stale_disarm_latch() -> None:
    """Found by test_grid_equals_reference: a pass that assumed an earlier auto-disarm had
    to be re-checked once a corrected clamp assumption made that disarm disappear."""
    knobs = Knobs(
        seed=1,
        n=384,
        rate_hz=50.0,
        jitter=False,
        nan_rate=0.0,
        invalid_rate=0.05,
        arm_toggles=2,
        stale=False,
        clamps=True,
        block_len=15.0,
        flight=True,
    )
    values = {"LNDFW_AIRSPD_MAX": 2.0, "LNDFW_VELI_MAX": 2.0, "LNDFW_VEL_XY_MAX": 1.0}
    values |= {"LNDFW_VEL_Z_MAX": 1.0, "COM_DISARM_LAND": 0.05, "LNDFW_TRIG_TIME": 1.0}
    assert_grid_equals_reference(make_trace(knobs), [make_params("px4-1.18", values)])


def test_regression_a_clamp_requested_while_flying_is_solved_in_a_few_passes() -> None:
    """Found by asserting ``reference_points == 0``: a long launch clamp requested while flying
    (landed False before it) took 17 passes when each pass re-assumed the clamp wherever its
    own, clamp-shaped landed output was True, and fell back to the reference."""
    # fmt: off
    knobs = Knobs(seed=0, n=612, rate_hz=50.0, jitter=False, nan_rate=0.0, invalid_rate=0.0,
                  arm_toggles=0, stale=False, clamps=True, block_len=60.0, flight=False)
    # fmt: on
    values = {"LNDFW_AIRSPD_MAX": 2.0, "LNDFW_VELI_MAX": 2.0, "LNDFW_VEL_XY_MAX": 1.0}
    values |= {"LNDFW_VEL_Z_MAX": 1.0, "COM_DISARM_LAND": -1.0, "LNDFW_TRIG_TIME": 0.125}
    inputs = make_trace(knobs)
    assert (inputs.launch_waiting | inputs.runway_clamp).sum() > 100
    assert_grid_equals_reference(inputs, [make_params("px4-1.18", values)])
