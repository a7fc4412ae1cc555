"""Sessions shared by the blind generator's tests (each is generated once per test run)."""

from __future__ import annotations

import functools

import pytest

from moladis_bench.sessions.blind import generate_session


@functools.lru_cache(maxsize=None)
def cached_session(seed: int, minutes: float, throws: int, hand: str, standing: int | None = None,
                   mag: bool = False, sensor: str = "LSM9DS1"):
    return generate_session(seed=seed, minutes=minutes, throws=throws, hand=hand,
                            standing_throws=standing, mag=mag, sensor=sensor)


# Four short sessions that between them hold rotational and standing throws, both hands, both
# sensors: the physics tests run over every throw in them.
PHYSICS_CASES = [
    (11, 2.0, 2, "right", 0, False, "LSM9DS1"),
    (12, 2.0, 2, "left", 0, True, "BMI270_BMM150"),
    (13, 2.0, 2, "right", 2, False, "LSM9DS1"),
    (14, 2.0, 2, "left", 1, False, "LSM9DS1"),
]


@pytest.fixture(scope="session", params=PHYSICS_CASES, ids=lambda c: f"seed{c[0]}-{c[3]}")
def physics_session(request):
    return cached_session(*request.param)
