"""Seeds of a campaign's optimizations, derived from the campaign seed and each one's cell.

A seed depends only on the campaign seed, the cell's key and the repetition number, never on
which other cells the campaign has, in which order they run, or on how many workers run them.
"""

from __future__ import annotations

import hashlib

import numpy as np


def _key_words(key: str) -> tuple[int, ...]:
    """Four 32-bit words identifying ``key`` (a stable hash, unlike Python's ``hash``)."""
    digest = hashlib.sha256(key.encode("utf-8")).digest()
    return tuple(int(w) for w in np.frombuffer(digest[:16], dtype=np.uint32))


def derived_seed(campaign_seed: int, key: str, *index: int) -> int:
    """A seed in ``[0, 2**31)`` for the item ``(key, *index)`` of the campaign ``campaign_seed``.

    Built with :class:`numpy.random.SeedSequence` whose spawn key holds the key's hash words and
    the indices, so distinct items get independent streams.
    """
    if isinstance(campaign_seed, bool) or int(campaign_seed) != campaign_seed or campaign_seed < 0:
        raise ValueError(f"the campaign seed must be a non-negative integer, got {campaign_seed!r}")
    for value in index:
        if int(value) != value or value < 0:
            raise ValueError(f"seed indices must be non-negative integers, got {index}")
    sequence = np.random.SeedSequence(int(campaign_seed),
                                      spawn_key=(*_key_words(key), *map(int, index)))
    return int(sequence.generate_state(1, dtype=np.uint32)[0] >> 1)


def optimization_seed(campaign_seed: int, cell_key: str, rep: int) -> int:
    """Seed of repetition ``rep`` of the cell ``cell_key``."""
    return derived_seed(campaign_seed, f"cell:{cell_key}", rep)


def world_seed(campaign_seed: int, object_name: str) -> int:
    """Seed of the perturbed world of one object (shared by every optimization on it)."""
    return derived_seed(campaign_seed, f"world:{object_name}")
