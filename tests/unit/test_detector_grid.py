"""The grid form at realistic scale: a 21 x 21 grid on a 90 s noisy flight equals the reference."""

from __future__ import annotations

import numpy as np

from fwland.core.grid import grid_points, parse_grid
from fwland.core.params import make_params
from fwland.core.seeding import rng
from fwland.detector.fast import run_grid
from fwland.detector.model import TRIGGER_TIME, point_column
from fwland.detector.reference import run_reference
from tests.helpers import cycles


def noisy_flight(n: int = 9000) -> object:
    """30 s on the ground (hand handling), 40 s flying, landing and 20 s at rest, at 100 Hz."""
    g = rng(0, "test_detector_grid")
    t = np.arange(n) / 100.0
    speed = 16.0 * np.clip((t - 30.0) / 1.5, 0, 1) * np.clip((72.0 - t) / 4.0, 0, 1)
    flying = (t > 30.0) & (t < 70.0)
    return cycles(
        n,
        vx_m_s=speed + g.normal(0, 0.2, n),
        vy_m_s=g.normal(0, 0.2, n),
        vz_m_s=g.normal(0, 0.1, n) + np.where(flying, g.normal(0, 0.8, n), 0.0),
        airspeed_m_s=speed + g.normal(0, 1.3, n),
        airspeed_valid=g.random(n) > 0.01,
        ax_m_s2=g.normal(0, 0.5, n) + np.where(t < 30, g.normal(0, 4.0, n), 0.0),
        ay_m_s2=g.normal(0, 0.5, n),
        wz_rad_s=g.normal(0, 0.02, n),
    )


def test_21_by_21_grid_equals_reference_on_sampled_points() -> None:
    inputs = noisy_flight()
    grid = parse_grid(["LNDFW_AIRSPD_MAX=2:12:0.5", "LNDFW_VELI_MAX=2:12:0.5"])
    points = grid_points(make_params(), grid)
    assert len(points) == 441
    out = run_grid(inputs, points)
    assert out.landed.shape == (inputs.n, 441)
    assert out.disarm.sum() > 0 and out.landed.any() and not out.landed.all()
    for j in (0, 20, 110, 220, 333, 440):
        ref = run_reference(inputs, points[j])
        np.testing.assert_array_equal(out.landed[:, j], ref.landed)
        np.testing.assert_array_equal(out.landed_raw[:, j], ref.landed_raw)
        np.testing.assert_array_equal(out.disarm[:, j], ref.disarm)
        np.testing.assert_array_equal(out.armed[:, j], ref.armed)
    # first axis varies slowest
    assert points[1]["LNDFW_VELI_MAX"] == 2.5 and points[21]["LNDFW_AIRSPD_MAX"] == 2.5


def test_point_columns_follow_the_points_they_are_asked_for() -> None:
    """fwland.detector.model.point_column keeps the columns of the last tuple of points: another
    tuple (or a list) gets its own values, and the kept columns cannot be written to."""
    base = make_params("px4-1.18")
    a = tuple(base.with_values({"LNDFW_AIRSPD_MAX": v}) for v in (4.0, 6.0))
    b = tuple(base.with_values({"LNDFW_AIRSPD_MAX": v, "LNDFW_TRIG_TIME": 1.5}) for v in (9.0,))
    assert point_column(a, "LNDFW_AIRSPD_MAX").tolist() == [4.0, 6.0]
    assert point_column(a, "LNDFW_AIRSPD_MAX") is point_column(a, "LNDFW_AIRSPD_MAX")
    assert point_column(b, "LNDFW_AIRSPD_MAX").tolist() == [9.0]
    assert point_column(b, TRIGGER_TIME).tolist() == [1.5]
    assert point_column(a, TRIGGER_TIME).tolist() == [base["LNDFW_TRIG_TIME"]] * 2
    assert point_column(list(b), "LNDFW_AIRSPD_MAX").tolist() == [9.0]
    assert point_column(a, "NO_SUCH_PARAM", 7.0).tolist() == [7.0, 7.0]
    col = point_column(a, "LNDFW_VEL_Z_MAX")
    assert not col.flags.writeable
