"""The detector's open-loop landed condition along one parameter axis (for
:mod:`fwland.metrics.margins`).

Along an *axis* (one detector parameter varied, every other one at the point's setting) the
landed hysteresis without feedback is a threshold rule per cycle: with ``z`` the axis
coordinate,

    landed_k(z)  <=>  z > W_k

for a per-cycle, per-point *landed boundary* ``W`` ``(n, P)``. Every margin is then a question
about intervals of ``z`` built from ``W`` (see :mod:`fwland.metrics.margins`).

- **Threshold axes** (``LNDFW_AIRSPD_MAX``, ``LNDFW_XYACC_MAX``, ``LNDFW_VEL_XY_MAX``,
  ``LNDFW_VEL_Z_MAX``; ``z`` = the threshold). Raw landed at cycle k is ``G_k < z`` with
  ``G_k`` = the axis filter where the gate is open and every other condition holds, ``+inf``
  where another condition fails (or the filter is NaN), ``-inf`` where the gate is closed
  (disarmed, stale local position, clamp: raw is True whatever ``z``). The landed hysteresis
  holds at k iff raw held on ``[E_k, k]`` (``E_k`` = the cycle from which ``LNDFW_TRIG_TIME``
  has elapsed, :func:`fwland.detector.hysteresis.earliest_elapsed_index`), so
  ``W_k = max(G[E_k..k])``. For ``LNDFW_VEL_XY_MAX`` the filter is ``F_xy / 0.7`` on cycles with
  invalid airspeed (PX4 scales the threshold by 0.7 there).
- **Trigger-time axis** (``z = -LNDFW_TRIG_TIME`` in s, so that "landed" is again "z above a
  boundary"): raw is fixed at the point's thresholds; landed at k iff raw is True at k and the
  raw run containing k started at ``s`` with ``t_k - t_s >= T`` (or the run is the boot run).
  The hysteresis compares integer microseconds with ``>=``, so ``W_k = -(t_us[k] - t_us[s] +
  1) * 1e-6`` makes it the same strict rule (``-inf`` in the boot run, ``+inf`` where raw is
  False); margins on this axis are in whole microseconds.

Both axes give the range maximum of ``W`` over any cycle range cheaply (:meth:`Axis.range_max`):
the maximum of ``W`` over ``[lo, hi]`` is the maximum of ``G`` over ``[E_lo, hi]`` (a
parameter-free range maximum of the filter plus a per-point count of failing cycles), and on
the trigger axis ``W_lo`` unless raw is False somewhere in the range. That keeps every margin
``O(n P)``.

The filters are PX4's parameter-free ones run with the gate "armed input, fresh local
position, no clamp requested" (the fast form's first pass, :mod:`fwland.detector.fast`);
:mod:`fwland.metrics.margins` states when that open-loop view is the detector's.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fwland.core.params import ParamSet
from fwland.core.profiles import Profile, get_profile
from fwland.detector.fast_landed import filter_pass, prepare, thresholds
from fwland.detector.hysteresis import earliest_elapsed_index, seconds_to_us, seconds_to_us_array
from fwland.detector.inputs import DetectorInputs
from fwland.detector.model import TRIGGER_TIME, point_column, trigger_time_s

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]

#: Threshold axes: parameter name -> (filter key, unit suffix for column names).
THRESHOLD_AXES: dict[str, tuple[str, str]] = {
    "LNDFW_AIRSPD_MAX": ("as", "m_s"),
    "LNDFW_XYACC_MAX": ("acc", "m_s2"),
    "LNDFW_VEL_XY_MAX": ("xy", "m_s"),
    "LNDFW_VEL_Z_MAX": ("z", "m_s"),
}
TRIGGER_AXIS = "LNDFW_TRIG_TIME"
#: Every axis, in column order, with its unit suffix.
AXES: dict[str, str] = {**{k: v[1] for k, v in THRESHOLD_AXES.items()}, TRIGGER_AXIS: "s"}
_CONDITIONS = ("as", "acc", "xy", "z", "rot")


@dataclass(frozen=True)
class MarginSignals:
    """Parameter-free per-cycle signals of one run that every margin is computed from.

    Arrays have shape ``(n,)``. ``f_*`` are the detector's float32 filter states (as float32)
    with the gate ``gate`` (armed input, fresh local position, no clamp requested);
    ``as_invalid`` marks cycles where the airspeed is invalid (F_as reset, LNDFW_VEL_XY_MAX x
    0.7), ``rot_check`` cycles where LNDFW_ROT_MAX applies, ``clamp_in`` cycles where the
    launch / runway clamp is requested, ``armed`` the armed input, ``t_us`` the cycle time in
    integer microseconds. This is what a sweep must keep per run (about 32 bytes a cycle) if it
    wants margins without keeping the detector inputs.
    """

    profile: str
    t_us: IntArray
    armed: BoolArray
    gate: BoolArray
    clamp_in: BoolArray
    as_invalid: BoolArray
    rot_check: BoolArray
    f_as: npt.NDArray[np.float32]
    f_acc: npt.NDArray[np.float32]
    f_xy: npt.NDArray[np.float32]
    f_z: npt.NDArray[np.float32]
    f_rot: npt.NDArray[np.float32]

    @property
    def n(self) -> int:
        return int(self.t_us.shape[0])

    @property
    def profile_data(self) -> Profile:
        return get_profile(self.profile)


def margin_signals(inputs: DetectorInputs, profile: str | Profile) -> MarginSignals:
    """The open-loop signals of one run (filters run once, as the fast detector's first pass)."""
    prof = get_profile(profile) if isinstance(profile, str) else profile
    prep = prepare(inputs, prof)
    gate = np.asarray(prep.armed_in & prep.fresh & ~prep.clamp)
    fxy, fz, fas, facc, frot = filter_pass(prep, gate)
    return MarginSignals(
        profile=prof.name,
        t_us=prep.t_us,
        armed=np.asarray(prep.armed_raw),
        gate=gate,
        clamp_in=np.asarray(prep.clamp_in),
        as_invalid=np.asarray(prep.as_invalid),
        rot_check=np.asarray(prep.rot_check),
        f_as=fas,
        f_acc=facc,
        f_xy=fxy,
        f_z=fz,
        f_rot=frot,
    )


class RangeMax1D:
    """Sparse table: maximum of a ``(n,)`` array over inclusive index ranges in ``O(1)``."""

    def __init__(self, values: FloatArray) -> None:
        v = np.asarray(values, dtype=np.float64)
        self.levels = [v]
        span = 1
        while 2 * span <= v.size:
            prev = self.levels[-1]
            self.levels.append(np.maximum(prev[:-span], prev[span:]))
            span *= 2

    def query(self, lo: IntArray, hi: IntArray) -> FloatArray:
        """``max(values[lo[i]..hi[i]])`` per i; ``-inf`` where ``hi < lo``."""
        lo = np.asarray(lo, dtype=np.int64)
        hi = np.asarray(hi, dtype=np.int64)
        out = np.full(lo.shape, -np.inf)
        ok = hi >= lo
        if not ok.any():
            return out
        length = (hi - lo + 1)[ok]
        j = np.floor(np.log2(length)).astype(np.int64)
        j = np.minimum(j, len(self.levels) - 1)
        a, b = lo[ok], hi[ok] - (1 << j) + 1
        res = np.empty(length.size)
        for level in np.unique(j).tolist():
            sel = j == level
            arr = self.levels[level]
            res[sel] = np.maximum(arr[a[sel]], arr[b[sel]])
        out[ok] = res
        return out


def _conditions(
    sig: MarginSignals, points: Sequence[ParamSet]
) -> tuple[dict[str, BoolArray], dict[str, npt.NDArray[np.float32]]]:
    """Each raw-landed condition ``(n, P)`` (True: holds) on gate-open cycles, and the float32
    thresholds ``(P,)`` (docs/detector.md steps 5-6, exactly as the detector compares)."""
    thr = thresholds(points)
    with np.errstate(invalid="ignore"):
        xy_thr = np.where(sig.as_invalid[:, None], thr["xy_inv"][None, :], thr["xy"][None, :])
        cond = {
            "as": sig.f_as[:, None] < thr["as"][None, :],
            "acc": sig.f_acc[:, None] < thr["acc"][None, :],
            "xy": sig.f_xy[:, None] < xy_thr,
            "z": sig.f_z[:, None] < thr["z"][None, :],
            "rot": ~sig.rot_check[:, None] | (sig.f_rot[:, None] < thr["rot"][None, :]),
        }
    return cond, thr


def _axis_filter(sig: MarginSignals, key: str, factor: float) -> FloatArray:
    """The filter an axis thresholds, in the parameter's terms (NaN -> +inf: never below)."""
    f = {"as": sig.f_as, "acc": sig.f_acc, "xy": sig.f_xy, "z": sig.f_z}[key].astype(np.float64)
    if key == "xy":
        f = np.where(sig.as_invalid, f / factor, f)
    return np.where(np.isnan(f), np.inf, f)


@dataclass(frozen=True)
class Axis:
    """One axis for a group of points sharing the trigger time (see the module docstring).

    ``w``: the landed boundary ``(n, P)`` (landed iff ``z > W``); ``z0``: the points' own
    coordinate ``(P,)``; ``sign``: parameter = ``sign * z``.
    """

    name: str
    w: FloatArray
    z0: FloatArray
    sign: float
    _fail_cum: npt.NDArray[np.int32]  # (n + 1, P): cumulative count of "never landed" cycles
    _f_max: RangeMax1D | None  # threshold axes: range max of the gated filter
    _e: IntArray  # E_k of the group's trigger time (threshold axes), else arange
    _all_fail_cum: IntArray  # (n + 1,): cumulative count of cycles failing for every point

    def maybe_finite(self, lo: IntArray, hi: IntArray) -> BoolArray:
        """``(m,)``: ``max(W[lo..hi])`` may be finite for some point (no cycle of the range's
        windows fails for every point): a cheap filter before :meth:`range_max`."""
        lo_c = np.clip(lo, 0, self.w.shape[0] - 1)
        hi_c = np.clip(hi, 0, self.w.shape[0] - 1)
        return np.asarray(self._all_fail_cum[hi_c + 1] - self._all_fail_cum[self._e[lo_c]] == 0)

    def range_max(self, lo: IntArray, hi: IntArray) -> FloatArray:
        """``max(W[lo[i]..hi[i]])`` ``(m, P)``; ``-inf`` where ``hi < lo`` (empty range)."""
        lo = np.asarray(lo, dtype=np.int64)
        hi = np.asarray(hi, dtype=np.int64)
        empty = hi < lo
        lo_c = np.clip(lo, 0, self.w.shape[0] - 1)
        hi_c = np.clip(hi, 0, self.w.shape[0] - 1)
        start = self._e[lo_c]
        fails = (self._fail_cum[hi_c + 1] - self._fail_cum[start]) > 0
        if self._f_max is not None:
            base = np.broadcast_to(self._f_max.query(start, hi_c)[:, None], fails.shape)
        else:
            base = self.w[lo_c]
        out = np.where(fails, np.inf, base)
        out[empty] = -np.inf
        return np.asarray(out)


def threshold_axis(
    sig: MarginSignals,
    name: str,
    points: Sequence[ParamSet],
    cond: dict[str, BoolArray],
    thr: dict[str, npt.NDArray[np.float32]],
) -> Axis:
    """The threshold axis ``name`` for ``points`` (all with the same trigger time)."""
    key = THRESHOLD_AXES[name][0]
    factor = float(sig.profile_data.invalid_airspeed_vxy_factor)
    trig_us = seconds_to_us(trigger_time_s(points[0]))
    e = earliest_elapsed_index(sig.t_us, trig_us)
    others = np.ones_like(cond["as"])
    for c in _CONDITIONS:
        if c != key:
            others &= cond[c]
    f = _axis_filter(sig, key, factor)
    fail = sig.gate[:, None] & ~others
    fail_cum = np.zeros((sig.n + 1, len(points)), dtype=np.int32)
    np.cumsum(fail, axis=0, out=fail_cum[1:])
    f_gated = np.where(sig.gate, f, -np.inf)
    f_max = RangeMax1D(f_gated)
    all_fail = np.concatenate([[0], np.cumsum(fail.all(axis=1) | (f_gated == np.inf))])
    ks = np.arange(sig.n, dtype=np.int64)
    fails = (fail_cum[ks + 1] - fail_cum[e]) > 0
    w = np.where(fails, np.inf, f_max.query(e, ks)[:, None])
    z0 = thr[key].astype(np.float64)  # the float32 value the detector compares with
    return Axis(name, w, z0, 1.0, fail_cum, f_max, e, all_fail.astype(np.int64))


def trigger_axis(sig: MarginSignals, points: Sequence[ParamSet], raw: BoolArray) -> Axis:
    """The trigger-time axis (``z = -LNDFW_TRIG_TIME``) with raw landed ``raw`` ``(n, P)``.

    In integer microseconds (as the hysteresis compares), landed at k iff ``T_us <= D_us``
    with ``D_us = t_us[k] - t_us[run start]``, i.e. ``z > W`` with ``W = -(D_us + 1)`` µs:
    the strict form the margins use, exact on integer microseconds."""
    n, p = raw.shape
    idx = np.arange(n, dtype=np.int64)[:, None]
    last_false = np.maximum.accumulate(np.where(raw, -1, idx), axis=0)
    start = last_false + 1
    run_us = sig.t_us[:, None] - sig.t_us[np.minimum(start, n - 1)]
    w = np.where(raw, np.where(last_false < 0, -np.inf, -(run_us + 1) * 1e-6), np.inf)
    fail_cum = np.zeros((n + 1, p), dtype=np.int32)
    np.cumsum(~raw, axis=0, out=fail_cum[1:])
    z0 = -np.asarray(seconds_to_us_array(point_column(points, TRIGGER_TIME)) * 1e-6, np.float64)
    all_fail = np.concatenate([[0], np.cumsum(~raw.any(axis=1))]).astype(np.int64)
    ks = np.arange(n, dtype=np.int64)
    return Axis(TRIGGER_AXIS, w, z0, -1.0, fail_cum, None, ks, all_fail)


def raw_landed(cond: dict[str, BoolArray], gate: BoolArray) -> BoolArray:
    """Open-loop raw landed ``(n, P)``: gate closed, or every condition holds."""
    raw = cond["as"] & cond["acc"] & cond["xy"] & cond["z"] & cond["rot"]
    return np.asarray(raw | ~gate[:, None])


def axes_for(sig: MarginSignals, points: Sequence[ParamSet]) -> list[Axis]:
    """All axes (:data:`AXES` order) for ``points`` sharing one trigger time."""
    cond, thr = _conditions(sig, points)
    out = [threshold_axis(sig, name, points, cond, thr) for name in THRESHOLD_AXES]
    out.append(trigger_axis(sig, points, raw_landed(cond, sig.gate)))
    return out
