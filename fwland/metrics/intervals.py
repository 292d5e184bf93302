"""Unions of half-open intervals ``(lo, hi]`` per grid point, stored sparsely (for
:mod:`fwland.metrics.margins`).

A :class:`Intervals` holds entries ``(row, col, lo, hi)``: for point ``col`` the event happens
for every axis value ``z`` with ``lo < z <= hi`` because of what happens at cycle ``row``.
Only non-empty intervals are stored, so a run where little happens costs little. Every
operation is vectorised over the entries and reduced per point with ``ufunc.at`` / bincount.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]

#: Where a boundary is probed for the exactness checks, relative to max(1, |boundary|).
PROBE = 1e-9


@dataclass(frozen=True)
class Intervals:
    """Entries ``(row, col, lo, hi)`` with ``lo < hi``, for ``p`` points (arrays ``(e,)``)."""

    row: IntArray
    col: IntArray
    lo: FloatArray
    hi: FloatArray
    p: int

    @staticmethod
    def empty(p: int) -> Intervals:
        z = np.zeros(0, dtype=np.int64)
        return Intervals(z, z, np.zeros(0), np.zeros(0), p)

    @staticmethod
    def dense(rows: IntArray, lo: FloatArray, hi: FloatArray) -> Intervals:
        """From ``(m, P)`` bounds for cycles ``rows`` ``(m,)``; empty intervals dropped."""
        p = lo.shape[1] if lo.ndim == 2 else 0
        r, c = np.nonzero(lo < hi)
        return Intervals(rows[r].astype(np.int64), c.astype(np.int64), lo[r, c], hi[r, c], p)

    @property
    def size(self) -> int:
        return int(self.row.shape[0])

    def select(self, mask: BoolArray) -> Intervals:
        """The entries where ``mask`` ``(e,)`` is True."""
        return Intervals(self.row[mask], self.col[mask], self.lo[mask], self.hi[mask], self.p)

    def rows_in(self, cycle_mask: BoolArray) -> Intervals:
        """The entries whose cycle is in ``cycle_mask`` ``(n,)``."""
        return self.select(cycle_mask[self.row])

    @staticmethod
    def join(p: int, *parts: Intervals) -> Intervals:
        parts = tuple(x for x in parts if x.size)
        if not parts:
            return Intervals.empty(p)
        return Intervals(
            np.concatenate([x.row for x in parts]),
            np.concatenate([x.col for x in parts]),
            np.concatenate([x.lo for x in parts]),
            np.concatenate([x.hi for x in parts]),
            p,
        )

    def contains(self, z: FloatArray) -> BoolArray:
        """``(e,)``: the entry's interval contains its point's ``z[col]``."""
        zc = z[self.col]
        return np.asarray((self.lo < zc) & (zc <= self.hi))

    def meets(self, seg_lo: FloatArray, seg_hi: FloatArray) -> BoolArray:
        """``(e,)``: the entry's interval meets its point's closed segment [seg_lo, seg_hi]."""
        return np.asarray((self.lo < seg_hi[self.col]) & (self.hi >= seg_lo[self.col]))

    def any(self, mask: BoolArray) -> BoolArray:
        """Per point ``(p,)``: some entry with ``mask``."""
        return np.bincount(self.col[mask], minlength=self.p) > 0

    def min_of(self, values: npt.ArrayLike, mask: BoolArray, empty: float = np.inf) -> FloatArray:
        """Per point ``(p,)``: the minimum of ``values`` ``(e,)`` over masked entries."""
        out = np.full(self.p, empty)
        np.minimum.at(out, self.col[mask], np.asarray(values, dtype=np.float64)[mask])
        return out

    def max_of(self, values: npt.ArrayLike, mask: BoolArray, empty: float = -np.inf) -> FloatArray:
        """Per point ``(p,)``: the maximum of ``values`` ``(e,)`` over masked entries."""
        out = np.full(self.p, empty)
        np.maximum.at(out, self.col[mask], np.asarray(values, dtype=np.float64)[mask])
        return out

    def first_row(self, mask: BoolArray, none: int) -> IntArray:
        """Per point: the smallest ``row`` among masked entries (``none`` if there is none)."""
        return self.min_of(self.row, mask, float(none)).astype(np.int64)

    def last_row(self, mask: BoolArray) -> IntArray:
        """Per point: the largest ``row`` among masked entries (-1 if there is none)."""
        return self.max_of(self.row, mask, -1.0).astype(np.int64)

    def grow_up(self, b: FloatArray, cols: BoolArray | None = None) -> FloatArray:
        """The end of the stretch above ``b`` ``(p,)`` covered by the union: the largest
        ``b' >= b`` with every z in (b, b'] inside some interval."""
        b = b.copy()
        for _ in range(self.size + 1):
            bc = b[self.col]
            step = (self.lo <= bc) & (self.hi > bc)
            if cols is not None:
                step &= cols[self.col]
            if not step.any():
                break
            b = np.maximum(b, self.max_of(self.hi, step))
        return b

    def grow_down(self, a: FloatArray, cols: BoolArray) -> FloatArray:
        """The lower end of the stretch below ``a`` covered by the union (for columns
        ``cols`` whose ``a`` is covered): the smallest ``a'`` with (a', a] covered."""
        a = a.copy()
        for _ in range(self.size + 1):
            ac = a[self.col]
            step = (self.lo < ac) & (self.hi >= ac) & cols[self.col]
            if not step.any():
                break
            a = np.minimum(a, self.min_of(self.lo, step))
        return a


def signed_distance(
    z0: FloatArray, iv: Intervals
) -> tuple[FloatArray, npt.NDArray[np.int8], FloatArray]:
    """Signed distance from ``z0`` ``(p,)`` to the union of ``iv`` (positive outside,
    negative inside: distance to the complement), the direction of the nearest boundary (+1
    up, -1 down, 0 none: infinite) and a probe point just across that boundary."""
    p = z0.shape[0]
    if iv.size == 0:
        return np.full(p, np.inf), np.zeros(p, np.int8), z0.copy()
    zc = z0[iv.col]
    inside = iv.any(iv.contains(z0))
    up_edge = iv.min_of(iv.lo, iv.lo >= zc)
    dn_edge = iv.max_of(iv.hi, iv.hi < zc)
    b = iv.grow_up(z0, inside)
    a = iv.grow_down(z0, inside)
    with np.errstate(invalid="ignore"):
        d_up = np.where(inside, b - z0, up_edge - z0)
        d_dn = np.where(inside, z0 - a, z0 - dn_edge)
    up = d_up <= d_dn
    dist = np.where(up, d_up, d_dn)
    toward = np.where(up, 1, -1).astype(np.int8)
    toward[np.isinf(dist)] = 0
    margin = np.where(inside, -dist, dist)
    edge = np.where(up, np.where(inside, b, up_edge), np.where(inside, a, dn_edge))
    eps = PROBE * np.maximum(1.0, np.abs(np.where(np.isfinite(edge), edge, 0.0)))
    probe = np.where(up, edge + eps, edge - eps)  # just across the boundary, either way
    probe = np.where(np.isfinite(probe), probe, z0)
    return margin, toward, probe
