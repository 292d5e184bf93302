"""The world near the ground without JSBSim: the log law, the surface-layer turbulence."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fwland.core.trace import RunKey
from fwland.sim.draws import Wind
from fwland.sim.world import (
    SurfaceTurbulence,
    friction_velocity_m_s,
    log_law_factor,
    log_law_factors,
    mean_wind_ned_m_s,
    scale_lengths_m,
    turbulence_weights,
)

KEY = RunKey("zagi", "ground_wind", 0, 0)


def _wind(u10: float = 8.0, frm: float = 90.0) -> Wind:
    return Wind(u10, math.nan, frm, 0.0, 4.0, True)


def test_log_law_numbers_of_the_docs() -> None:
    # z0 = 0.03 m: a pitot at 0.15 m sees 0.28 of the 10 m wind, 0.08 of its dynamic pressure
    f = log_law_factor(0.15, 0.03)
    assert f == pytest.approx(0.277, abs=0.001)
    assert f * f == pytest.approx(0.077, abs=0.001)
    assert log_law_factor(10.0, 0.03) == pytest.approx(1.0)
    assert log_law_factor(0.02, 0.03) == 0.0  # below z0: no mean wind
    z = np.array([0.02, 0.15, 10.0, 60.0])
    assert log_law_factors(z, 0.03) == pytest.approx([log_law_factor(x, 0.03) for x in z])
    # smoother ground, more wind low down
    assert log_law_factor(0.15, 0.0005) > log_law_factor(0.15, 0.01) > f


def test_mean_wind_blows_from_its_direction_and_follows_the_height() -> None:
    w = mean_wind_ned_m_s(_wind(8.0, 90.0), 0.03, 10.0)  # from the east: air moves west
    assert w == pytest.approx([0.0, -8.0, 0.0], abs=1e-12)
    low = mean_wind_ned_m_s(_wind(8.0, 90.0), 0.03, 1.0)
    assert np.linalg.norm(low) == pytest.approx(8.0 * log_law_factor(1.0, 0.03))


def test_turbulence_intensity_and_scales() -> None:
    u_star = friction_velocity_m_s(8.0, 0.03)
    assert u_star == pytest.approx(0.4 * 8.0 / math.log(10 / 0.03))
    assert turbulence_weights(1.0) == (0.0, 1.0)
    assert turbulence_weights(10.0) == (1.0, 0.0)
    a, b = turbulence_weights(4.5)
    assert a * a + b * b == pytest.approx(1.0) and 0 < a < 1
    l_u, l_w = scale_lengths_m(1.0)
    assert l_w == pytest.approx(1.0) and 6.0 < l_u < 9.0  # MIL-F-8785C: about 8 z low down
    assert scale_lengths_m(0.01) == scale_lengths_m(0.1)  # floored


def test_surface_turbulence_has_the_surface_layer_intensities_and_no_bias() -> None:
    n, dt = 200 * 600, 0.005
    turb = SurfaceTurbulence(_wind(8.0, 0.0), 0.03, KEY, n, dt)  # from the north
    samples = np.array([turb.step(i, 0.3, 2.5) for i in range(n)])
    u_star = friction_velocity_m_s(8.0, 0.03)
    # air moves south: u along -north, lateral v along +west... = -east
    along, lateral, vertical = -samples[:, 0], -samples[:, 1], samples[:, 2]
    for x, k in ((along, 2.5), (lateral, 1.9), (vertical, 1.25)):
        assert np.std(x) == pytest.approx(k * u_star, rel=0.1)
        assert abs(np.mean(x)) < 0.1 * k * u_star
    # gusts close to the ground are short: the along-wind correlation time is L_u / V
    l_u, _ = scale_lengths_m(0.3)
    lag = round(l_u / 2.5 / dt)
    rho = np.corrcoef(along[:-lag], along[lag:])[0, 1]
    assert rho == pytest.approx(math.exp(-1.0), abs=0.1)


def test_surface_turbulence_is_seeded_per_run() -> None:
    a = SurfaceTurbulence(_wind(), 0.03, KEY, 100, 0.005)
    b = SurfaceTurbulence(_wind(), 0.03, KEY, 50, 0.005)
    c = SurfaceTurbulence(_wind(), 0.03, RunKey("zagi", "ground_wind", 0, 1), 100, 0.005)
    xa = [a.step(i, 0.3, 2.0) for i in range(50)]
    assert xa == [b.step(i, 0.3, 2.0) for i in range(50)]  # the count does not matter
    assert xa != [c.step(i, 0.3, 2.0) for i in range(50)]
