import numpy as np

from fwland.core.seeding import int_seed, rng


def test_streams_are_reproducible_and_independent() -> None:
    a1 = rng(7, "zagi", "approach", 3, "pitot").normal(size=5)
    a2 = rng(7, "zagi", "approach", 3, "pitot").normal(size=5)
    b = rng(7, "zagi", "approach", 3, "imu").normal(size=5)
    c = rng(8, "zagi", "approach", 3, "pitot").normal(size=5)
    np.testing.assert_array_equal(a1, a2)
    assert not np.allclose(a1, b)
    assert not np.allclose(a1, c)


def test_int_seed_is_stable_and_in_range() -> None:
    s = int_seed(1, "x")
    assert s == int_seed(1, "x")
    assert 0 <= s < 2**31
    assert s != int_seed(1, "y")
