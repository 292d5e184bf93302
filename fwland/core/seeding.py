"""Seeded random streams keyed by name (DESIGN rule 3).

Every random stream comes from a :class:`numpy.random.SeedSequence` keyed by the user's seed and
a tuple of keys such as ``(airframe, scenario, draw, stream)``, so a result does not depend on how
many workers ran or in which order. Keys are hashed with SHA-256 (stable across processes and
Python versions, unlike ``hash()``).
"""

from __future__ import annotations

import hashlib

import numpy as np


def _key_words(key: str | int) -> list[int]:
    digest = hashlib.sha256(repr(key).encode()).digest()
    return [int.from_bytes(digest[i : i + 4], "little") for i in range(0, 16, 4)]


def seed_sequence(seed: int, *keys: str | int) -> np.random.SeedSequence:
    """The SeedSequence for ``seed`` and the stream named by ``keys``."""
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")
    spawn_key: list[int] = []
    for k in keys:
        spawn_key.extend(_key_words(k))
    return np.random.SeedSequence(entropy=seed, spawn_key=tuple(spawn_key))


def rng(seed: int, *keys: str | int) -> np.random.Generator:
    """A fresh Generator for ``seed`` and the stream named by ``keys``."""
    return np.random.default_rng(seed_sequence(seed, *keys))


def int_seed(seed: int, *keys: str | int) -> int:
    """A 31-bit integer seed for consumers that take an int (e.g. JSBSim's randomseed)."""
    return int(seed_sequence(seed, *keys).generate_state(1, dtype=np.uint32)[0] >> 1)
