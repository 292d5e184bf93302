"""Property tests: the multicopter fast form equals the reference, exactly (DESIGN rule 6).

Traces are generated from a seed plus hypothesis-chosen knobs: every profile; NaN/inf values;
validity drop-outs (v_xy, v_z, z, xy) and stale or never-received local positions; arming
toggles; a range sensor absent, present and valid, present and invalid, or flickering; the
hover-thrust estimate absent, valid, invalid or stale; the descent setpoint off, on or
switching, climb-rate control toggling; jittered timing and 50/100 Hz rows; free-fall dips; a
VTOL switching between hover and fixed-wing flight; and a start state other than PX4's boot
(stages, armed before the first row, taken off or not: what a replay sets from a log).
They are built from "ground" and "air" blocks (or one whole flight) so that ground contact,
maybe landed, landed, takeoffs and auto-disarms actually happen. Parameter points are drawn from
the profile's parameters, including the commander's. The window length of the fast form is
drawn too, so its carries from window to window are exercised.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fwland.core.params import ParamSet, make_params
from fwland.core.profiles_mc import MC_PROFILES
from fwland.detector import mc_fast
from fwland.detector.commander import AutoDisarm
from fwland.detector.hysteresis import Hysteresis
from fwland.detector.mc_fast import run_mc_fast, run_mc_grid
from fwland.detector.mc_fast_parts import (
    CommanderCarry,
    Timing,
    auto_disarm,
    delays_us,
    last_index,
    latch_disarm,
    rise,
    run_start,
)
from fwland.detector.mc_inputs import MulticopterInputs
from fwland.detector.mc_model import MC_OUTPUT_COLUMNS, McStart
from fwland.detector.mc_reference import run_mc_reference, start_commander

PROFILE = st.sampled_from(list(MC_PROFILES))


@dataclass(frozen=True)
class Knobs:
    seed: int
    n: int
    rate_hz: float
    jitter: bool
    nan_rate: float
    invalid_rate: float
    arm_toggles: int
    stale: bool
    range_mode: str
    hte_mode: str
    descent_mode: str
    climb_toggles: int
    block_len: float
    flight: bool  # ground, air, ground: takeoff, landing and auto-disarm happen
    boot: bool  # start at t = 0 (PX4's zero timestamps)
    vtol: bool = False  # rotary_wing switches in blocks (a VTOL in fixed-wing flight)


knobs_st = st.builds(
    Knobs,
    seed=st.integers(0, 2**32 - 1),
    n=st.one_of(st.integers(1, 60), st.integers(200, 700)),
    rate_hz=st.sampled_from([100.0, 50.0]),
    jitter=st.booleans(),
    nan_rate=st.sampled_from([0.0, 0.0, 0.003, 0.02]),
    invalid_rate=st.sampled_from([0.0, 0.0, 0.05, 0.3]),
    arm_toggles=st.integers(0, 3),
    stale=st.booleans(),
    range_mode=st.sampled_from(["absent", "valid", "invalid", "flicker"]),
    hte_mode=st.sampled_from(["absent", "valid", "invalid", "stale"]),
    descent_mode=st.sampled_from(["off", "on", "switching"]),
    climb_toggles=st.integers(0, 3),
    block_len=st.sampled_from([20.0, 80.0, 250.0]),
    flight=st.booleans(),
    boot=st.booleans(),
    vtol=st.booleans(),
)


@st.composite
def start_st(draw: st.DrawFn, t0_s: float) -> McStart:
    """PX4's boot, or a state a replay could set from a log: any stage states, armed before the
    first row (at or before ``t0_s``) with or without a takeoff."""
    if draw(st.integers(0, 3)) == 0:
        return McStart()
    armed = draw(st.booleans())
    since = draw(st.floats(0.0, t0_s)) if armed else None
    return McStart(
        ground_contact=draw(st.booleans()),
        maybe_landed=draw(st.booleans()),
        landed=draw(st.booleans()),
        armed_since_s=since,
        taken_off=armed and draw(st.booleans()),
    )


def _blocks(g: np.random.Generator, n: int, mean_len: float) -> np.ndarray:
    """A 0/1 flag held over random-length blocks."""
    out = np.empty(n, dtype=bool)
    k, on = 0, bool(g.random() < 0.5)
    while k < n:
        length = int(g.geometric(1.0 / mean_len))
        out[k : k + length] = on
        k += length
        on = not on
    return out


def _toggled(g: np.random.Generator, n: int, count: int, start: bool = True) -> np.ndarray:
    out = np.full(n, start, dtype=bool)
    for pos in np.sort(g.integers(0, max(n, 1), count)):
        out[pos:] = ~out[pos:]
    return out


def make_trace(k: Knobs) -> MulticopterInputs:
    g = np.random.default_rng(k.seed)
    n = k.n
    dt = np.full(n, 1.0 / k.rate_hz)
    if k.jitter:
        dt *= g.uniform(0.3, 1.7, n)
    t = np.cumsum(dt) - dt[0] + (0.0 if k.boot else g.uniform(0, 10))
    air = _blocks(g, n, k.block_len)
    if k.flight:
        air = (np.arange(n) >= n // 5) & (np.arange(n) < n // 2)
        air ^= g.random(n) < 0.01  # a few odd cycles

    def level(ground: float, flying: float, noise: float, rate: float = 1.0) -> np.ndarray:
        base = np.where(air, flying, ground) * g.uniform(0.5, 1.5, n).round(1)
        v = base + g.normal(0, noise, n) * np.where(air, 1.0, 0.3)
        nan = g.random(n) < k.nan_rate * rate
        v[nan] = g.choice([np.nan, np.inf, -np.inf], nan.sum())
        return v

    def valid() -> np.ndarray:
        return np.asarray(g.random(n) >= k.invalid_rate)

    cols: dict[str, Any] = {
        "t_s": t,
        "armed": _toggled(g, n, k.arm_toggles),
        "thrust_norm": level(0.08, 0.5, 0.04),
        "vx_m_s": level(0.1, 2.0, 0.3),
        "vy_m_s": level(0.05, 1.0, 0.3),
        "vz_m_s": level(0.05, 0.8, 0.3) * g.choice([-1.0, 1.0]),
        "z_deriv_m_s": level(0.03, 0.8, 0.2),
        "v_xy_valid": valid(),
        "v_z_valid": valid(),
        "z_valid": valid(),
        "xy_valid": valid(),
        "wx_rad_s": level(0.05, 0.4, 0.1),
        "wy_rad_s": level(0.05, 0.4, 0.1),
        "wz_rad_s": level(0.05, 0.6, 0.2),
        "ax_m_s2": level(0.2, 2.0, 0.5),
        "ay_m_s2": level(0.2, 2.0, 0.5),
        "az_m_s2": np.where(g.random(n) < 0.002, -1.0, -9.81) + g.normal(0, 0.2, n),
        "climb_rate_control": _toggled(g, n, k.climb_toggles, bool(g.random() < 0.8)),
    }
    fall = _blocks(g, n, 40.0) & (g.random() < 0.3)  # free-fall dips
    cols["az_m_s2"] = np.where(fall, g.uniform(-1.9, 1.9, n), cols["az_m_s2"])
    if k.stale:
        age = np.where(_blocks(g, n, 30.0), g.choice([0.3, 0.49, 0.5, 0.99, 1.0, 1.5], n), 0.0)
        age[g.random(n) < 0.01] = np.nan
        cols["lpos_age_s"] = age
    if k.hte_mode != "absent":
        cols["hte_hover_thrust_norm"] = g.choice([0.3, 0.5, 0.7]) + g.normal(0, 0.01, n)
        cols["hte_valid"] = (
            np.ones(n, bool) if k.hte_mode != "invalid" else g.random(n) < 0.1
        ) & ~_blocks(g, n, 60.0) | (k.hte_mode == "valid")
        cols["hte_age_s"] = np.abs(g.normal(0.0, 0.8, n)) if k.hte_mode == "stale" else np.zeros(n)
    if k.descent_mode != "off":
        sp = np.where(air, g.normal(-0.5, 0.5, n), g.choice([0.2, 0.28, 0.5, 0.7, 1.0]))
        if k.descent_mode == "switching":
            sp = np.where(_blocks(g, n, 25.0), sp, np.nan)
        cols["vz_sp_m_s"] = sp
        cols["vz_sp_age_s"] = np.where(g.random(n) < 0.1, 0.6, 0.1)
    if k.range_mode != "absent":
        seen = np.ones(n, bool) if k.range_mode != "flicker" else g.random(n) < 0.05
        cols["range_sensor"] = seen
        cols["dist_bottom_valid"] = {
            "valid": np.ones(n, bool),
            "invalid": np.zeros(n, bool),
            "flicker": _blocks(g, n, 30.0),
        }[k.range_mode]
        cols["dist_bottom_m"] = np.where(air, g.uniform(1.5, 20.0, n), g.uniform(0.05, 1.2, n))
    if k.vtol:
        cols["rotary_wing"] = _blocks(g, n, k.block_len)
    return MulticopterInputs.from_columns(cols)


def _ranges(profile: str) -> dict[str, st.SearchStrategy[float]]:
    """Hypothesis strategies for each parameter of ``profile`` (bounded to useful values)."""
    useful = {
        "LNDMC_TRIG_TIME": st.floats(0.1, 3.0),
        "LNDMC_Z_VEL_MAX": st.floats(0.05, 1.0),
        "LNDMC_XY_VEL_MAX": st.floats(0.2, 3.0),
        "LNDMC_ROT_MAX": st.floats(2.0, 60.0),
        "LNDMC_THR_RANGE": st.floats(0.05, 0.5),
        "LNDMC_LOW_T_THR": st.floats(0.1, 0.9),
        "LNDMC_FFALL_THR": st.floats(0.1, 10.0),
        "LNDMC_FFALL_TTRI": st.floats(0.02, 1.0),
        "MPC_THR_MIN": st.floats(0.05, 0.3),
        "MPC_MANTHR_MIN": st.floats(0.0, 0.2),
        "MPC_USE_HTE": st.sampled_from([0.0, 1.0]),
        "MPC_LAND_CRWL": st.floats(0.1, 1.0),
        "COM_DISARM_LAND": st.sampled_from([-1.0, 0.0, 0.5, 2.0]),
        "COM_DISARM_PRFLT": st.sampled_from([-1.0, 0.3, 1.0, 10.0]),
    }
    specs = make_params(profile).values
    out = {k: v for k, v in useful.items() if k in specs}
    lo_hover = MC_PROFILES[profile].params["MPC_THR_HOVER"][1]
    out["MPC_THR_HOVER"] = st.floats(lo_hover, 0.8)
    if "MPC_LAND_SPEED" in specs:
        out["MPC_LAND_SPEED"] = st.floats(MC_PROFILES[profile].params["MPC_LAND_SPEED"][1], 1.5)
    return out


def _points(data: st.DataObject, profile: str, count: int) -> list[ParamSet]:
    base = make_params(profile)
    ranges = _ranges(profile)
    pts = [base]
    for _ in range(count - 1):
        names = data.draw(st.lists(st.sampled_from(sorted(ranges)), max_size=5, unique=True))
        pts.append(base.with_values({k: data.draw(ranges[k]) for k in names}))
    return pts


@contextmanager
def window_rows(rows: int) -> Iterator[None]:
    """The fast form with ``rows``-row windows, and its reference fallback disabled (a test that
    needed it fails instead of passing on the reference's result)."""
    old, fallback = mc_fast.WINDOW_ROWS, mc_fast.run_mc_reference

    def refuse(*_args: object) -> None:
        raise AssertionError("the fast form fell back to the reference")

    mc_fast.WINDOW_ROWS = rows
    mc_fast.run_mc_reference = refuse  # type: ignore[assignment]
    try:
        yield
    finally:
        mc_fast.WINDOW_ROWS, mc_fast.run_mc_reference = old, fallback


STAGES = ("ground_contact", "maybe_landed", "landed", "freefall", "armed", "disarm")


@settings(max_examples=200, deadline=None)
@given(
    data=st.data(),
    knobs=knobs_st,
    profile=PROFILE,
    rows=st.sampled_from([1, 7, 64, 256]),
)
def test_grid_equals_reference(data: st.DataObject, knobs: Knobs, profile: str, rows: int) -> None:
    inputs = make_trace(knobs)
    points = _points(data, profile, 4)
    start = data.draw(start_st(float(inputs.t_s[0])))
    with window_rows(rows):
        grid = run_mc_grid(inputs, points, start)
    assert grid.reference_points == 0
    for j, q in enumerate(points):
        ref = run_mc_reference(inputs, q, start)
        for name in STAGES:
            np.testing.assert_array_equal(getattr(grid, name)[:, j], getattr(ref, name), name)


@settings(max_examples=150, deadline=None)
@given(data=st.data(), knobs=knobs_st, profile=PROFILE, rows=st.sampled_from([5, 256]))
def test_fast_equals_reference_on_every_column(
    data: st.DataObject, knobs: Knobs, profile: str, rows: int
) -> None:
    inputs = make_trace(knobs)
    point = _points(data, profile, 2)[-1]
    start = data.draw(start_st(float(inputs.t_s[0])))
    with window_rows(rows):
        fast = run_mc_fast(inputs, point, start)
    ref = run_mc_reference(inputs, point, start)
    for name in MC_OUTPUT_COLUMNS:
        np.testing.assert_array_equal(getattr(fast, name), getattr(ref, name), name)


def test_generated_traces_exercise_the_stages() -> None:
    """The generator is not vacuous: over a fixed set of traces, every stage rises, auto-disarm
    fires and the grid needs more than one pass somewhere."""
    knobs = [
        Knobs(
            s,
            1200,
            100.0,
            s % 2 == 0,
            0.0,
            0.0,
            0,
            False,
            "absent",
            "valid",
            "on",
            0,
            80.0,
            True,
            False,
        )
        for s in range(8)
    ]
    rises = dict.fromkeys(STAGES[:4], 0)
    disarms, passes = 0, 0
    for k in knobs:
        inputs = make_trace(k)
        grid = run_mc_grid(inputs, [make_params("px4-mc-1.16")])
        passes = max(passes, grid.passes)
        for name in rises:
            x = getattr(grid, name)[:, 0]
            rises[name] += int(np.sum(x[1:] & ~x[:-1]))
        disarms += int(grid.disarm.sum())
    assert all(v > 0 for v in rises.values()), rises
    assert disarms > 0 and passes > 1


# --- the array forms of the building blocks ---------------------------------------------------


@settings(max_examples=200, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 300),
    init=st.booleans(),
    d1=st.integers(0, 80_000),
    d3=st.integers(0, 200_000),
    k0=st.integers(0, 300),
)
def test_rise_equals_the_scalar_hysteresis(
    seed: int, n: int, init: bool, d1: int, d3: int, k0: int
) -> None:
    g = np.random.default_rng(seed)
    t = np.cumsum(g.integers(1, 20_000, n)).astype(np.int64)
    cond = _blocks(g, n, 6.0)
    factor3 = _blocks(g, n, 10.0) & (g.random() < 0.5)
    h = Hysteresis(init)
    expected = []
    for c, f, now in zip(cond.tolist(), factor3.tolist(), t.tolist(), strict=True):
        h.set_hysteresis_time_from(False, d3 if f else d1)
        expected.append(h.set_state_and_update(c, now))
    timing = Timing(t, factor3)
    whole, _ = rise(cond, timing, d1, init, d3)
    np.testing.assert_array_equal(whole, expected)
    # the same, split into two windows at k0 with the carry
    k0 = min(k0, n)
    first, lf = rise(cond[:k0, None], timing, [d1], init, [d3])
    carry = lf[-1] if k0 else np.array([-1])
    second, _ = rise(cond[k0:, None], timing, [d1], init, [d3], k0, carry)
    np.testing.assert_array_equal(np.concatenate((first[:, 0], second[:, 0])), expected)


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 200), k0=st.integers(0, 200))
def test_run_start_equals_the_timer(seed: int, n: int, k0: int) -> None:
    """``if (!hit) start = 0; else if (start == 0) start = now;`` on active rows only."""
    g = np.random.default_rng(seed)
    t = np.cumsum(g.integers(1, 20_000, n)).astype(np.int64) - (0 if g.random() < 0.5 else 1)
    t -= t[0] if g.random() < 0.5 else 0  # sometimes t = 0 at row 0 (PX4's sentinel)
    active, hit = _blocks(g, n, 5.0), _blocks(g, n, 4.0)
    start, expected = 0, []
    for a, h, now in zip(active.tolist(), hit.tolist(), t.tolist(), strict=True):
        if a:
            start = (now if start == 0 else start) if h else 0
        expected.append(start if start > 0 else -1)
    got, *_ = run_start(active[:, None], hit[:, None], t)
    np.testing.assert_array_equal(got[:, 0], expected)
    k0 = min(k0, n)
    a1, *c = run_start(active[:k0, None], hit[:k0, None], t)
    a2, *_ = run_start(active[k0:, None], hit[k0:, None], t, k0, (c[0], c[1]))
    np.testing.assert_array_equal(np.concatenate((a1[:, 0], a2[:, 0])), expected)


@settings(max_examples=200, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 300),
    land=st.sampled_from([-1.0, 0.0, 0.05, 0.3]),
    prflt=st.sampled_from([-1.0, 0.05, 0.5]),
)
def test_auto_disarm_equals_the_commander(seed: int, n: int, land: float, prflt: float) -> None:
    """With the feedback of fwland's model: after a disarm the detector sees disarmed until the
    armed input goes False (without it, PX4's hysteresis keeps firing, which a disarmed vehicle
    never sees)."""
    g = np.random.default_rng(seed)
    t = np.cumsum(g.integers(1, 20_000, n)).astype(np.int64)
    landed, armed_in = _blocks(g, n, 8.0), _blocks(g, n, 30.0)
    commander = AutoDisarm(land, prflt)
    armed, expected = [], []
    for a, ld, now in zip(armed_in.tolist(), landed.tolist(), t.tolist(), strict=True):
        eff = commander.effective_armed(a)
        armed.append(eff)
        expected.append(commander.update(eff, ld, now))
    eff_arr = np.array(armed)[:, None]
    timing = Timing(t, np.zeros(n, bool))
    got, _ = auto_disarm(landed[:, None], eff_arr, timing, delays_us([land]), delays_us([prflt]))
    np.testing.assert_array_equal(got[:, 0], expected)
    last_off = last_index(~armed_in)
    latched = latch_disarm(armed_in, got, last_off, 0, np.array([-1]))
    np.testing.assert_array_equal(latched[:, 0], armed)


@settings(max_examples=200, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 300),
    land=st.sampled_from([-1.0, 0.05, 0.3]),
    prflt=st.sampled_from([-1.0, 0.05, 0.5]),
    landed0=st.booleans(),
    taken_off=st.booleans(),
    before_us=st.integers(0, 600_000),
)
def test_auto_disarm_from_an_armed_start_equals_the_commander(
    seed: int, n: int, land: float, prflt: float, landed0: bool, taken_off: bool, before_us: int
) -> None:
    """Armed before the first row (a log that starts armed): the preflight disarm counts from
    that arming, a takeoff before it arms the landing disarm instead."""
    g = np.random.default_rng(seed)
    t = 1_000_000 + np.cumsum(g.integers(1, 20_000, n)).astype(np.int64)
    landed, armed_in = _blocks(g, n, 8.0), _blocks(g, n, 30.0) | (np.arange(n) < n // 3)
    start = McStart(
        landed=landed0, armed_since_s=(int(t[0]) - before_us) / 1e6, taken_off=taken_off
    )
    params = make_params("px4-mc-1.16").with_values(
        {"COM_DISARM_LAND": land, "COM_DISARM_PRFLT": prflt}
    )
    commander = start_commander(params, start)
    armed, expected = [], []
    for a, ld, now in zip(armed_in.tolist(), landed.tolist(), t.tolist(), strict=True):
        eff = commander.effective_armed(a)
        armed.append(eff)
        expected.append(commander.update(eff, ld, now))
    timing = Timing(t, np.zeros(n, bool))
    carry = CommanderCarry.start(1, start)
    got, _ = auto_disarm(
        landed[:, None], np.array(armed)[:, None], timing, delays_us([land]), delays_us([prflt]),
        0, carry,
    )  # fmt: skip
    np.testing.assert_array_equal(got[:, 0], expected)
