"""Sensors: they turn the ground truth into measurement messages (noise, bias, quantisation).

Each sensor owns its random generator, spawned from the scenario seed, so that adding a
sensor or a cybercar never changes the draws of another.
"""

from __future__ import annotations

import zlib

import numpy as np

SENSOR_STREAMS = {"encoder": 1, "steering": 2, "pose": 3, "gyro": 4, "gps": 5, "ladar": 6,
                  "placement": 7, "proximity": 8, "poles": 9}
"""Fixed stream number of each sensor kind inside a cybercar's seed sequence."""


def sensor_rng(seed: int, cybercar_id: str, sensor: str) -> np.random.Generator:
    """The random generator of one sensor of one cybercar.

    The stream is keyed by the cybercar's id (not its position in the scenario) and by the
    sensor kind, so it stays the same when other cybercars or sensors are added.
    """
    key = (zlib.crc32(cybercar_id.encode("utf-8")), SENSOR_STREAMS[sensor])
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=key))
