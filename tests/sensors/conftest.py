from __future__ import annotations

import numpy as np
import pytest

from sensors import Mark, Place, Room, World, WorldObject


@pytest.fixture
def small_world() -> World:
    """From r1_1 (facing +x): a green can with a red ball hidden behind it, a green cup,
    a blue gas bottle whose mark faces +y (away from r1_1, towards r1_4)."""
    return World(
        [Room("r1", 0.0, 0.0, 6.0, 5.0)],
        [
            Place("r1_1", 0.5, 2.5, 0.0),
            Place("r1_2", 3.0, 0.5, np.pi / 2),
            Place("r1_3", 5.5, 2.5, np.pi),
            Place("r1_4", 3.2, 4.6, -np.pi / 2),
            Place("r1_5", 1.6, 1.65, np.pi / 2),
        ],
        [
            WorldObject("can", "garbage-can", 3.0, 2.5, color="green"),
            WorldObject("ball", "ball", 3.35, 2.5, color="red"),
            WorldObject("cup", "cup", 1.6, 2.0, yaw=np.pi, color="green", odor="ethanol"),
            WorldObject(
                "bottle", "gas-bottle", 3.2, 3.4, yaw=0.3, color="blue", mark=Mark(np.pi / 2 - 0.3)
            ),
        ],
    )
