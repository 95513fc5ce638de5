"""World building and its clear errors (no ray casting needed)."""

from __future__ import annotations

import itertools
import subprocess
import sys

import numpy as np
import pytest

from sensors import (
    InvalidWorldError,
    Mark,
    ObjectKind,
    ObjectOverlapError,
    Obstacle,
    Place,
    PlaceInsideObjectError,
    Room,
    SensorNoise,
    UnknownKindError,
    UnknownObjectError,
    UnknownPlaceError,
    World,
    WorldObject,
    register_kind,
)
from sensors.objects import get_kind

ROOM = Room("r1", 0.0, 0.0, 6.0, 5.0)


def test_import_sensors_does_not_import_open3d() -> None:
    code = (
        "import sys, sensors, sensors.scenarios, sensors.robot, sensors.plotting;"
        "print(sorted({'open3d', 'matplotlib', 'gtsam', 'filterpy', 'planning'} & set(sys.modules)))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_overlapping_objects_are_rejected() -> None:
    w = World([ROOM], objects=[WorldObject("a", "garbage-can", 2.0, 2.0)])
    with pytest.raises(ObjectOverlapError, match="overlaps 'a'"):
        w.add_object(WorldObject("b", "ball", 2.2, 2.0))
    with pytest.raises(ObjectOverlapError):
        World([ROOM], objects=[WorldObject("a", "box", 2, 2), WorldObject("b", "box", 2.1, 2)])


def test_object_overlapping_obstacle_or_outside_room() -> None:
    with pytest.raises(ObjectOverlapError, match="obstacle"):
        World(
            [ROOM],
            objects=[WorldObject("a", "cup", 2.0, 2.0)],
            obstacles=[Obstacle("table", 2.0, 2.0)],
        )
    with pytest.raises(InvalidWorldError, match="not inside any room"):
        World([ROOM], objects=[WorldObject("a", "cup", 7.0, 2.0)])


def test_place_inside_object_is_rejected() -> None:
    with pytest.raises(PlaceInsideObjectError, match="inside object 'a'"):
        World([ROOM], [Place("r1_1", 2.1, 2.0)], [WorldObject("a", "garbage-can", 2.0, 2.0)])
    with pytest.raises(PlaceInsideObjectError, match="outside every room"):
        World([ROOM], [Place("r1_1", -1.0, 2.0)])
    w = World([ROOM], [Place("r1_1", 1.0, 1.0)], [WorldObject("a", "cup", 3.0, 3.0)])
    with pytest.raises(PlaceInsideObjectError):
        w.set_pose("a", 1.1, 1.0)  # moving an object onto a place
    assert w.object("a").x == 3.0


def test_unknown_kind_place_object() -> None:
    with pytest.raises(UnknownKindError, match="unknown object kind 'teapot'"):
        WorldObject("t", "teapot", 1.0, 1.0)
    w = World([ROOM], [Place("r1_1", 1.0, 1.0)])
    with pytest.raises(UnknownPlaceError, match="r1_9"):
        w.place("r1_9")
    with pytest.raises(UnknownObjectError):
        w.object("nothing")


def test_user_defined_kind() -> None:
    kind = register_kind(ObjectKind("crate", "box", size=(0.5, 0.5, 0.4)))
    assert get_kind("crate") is kind
    obj = WorldObject("c", "crate", 2.0, 2.0, color="brown")
    assert obj.kind.height == pytest.approx(0.4)


def test_bad_values() -> None:
    with pytest.raises(InvalidWorldError):
        WorldObject("a b", "cup", 1.0, 1.0)
    with pytest.raises(InvalidWorldError):
        WorldObject("a", "cup", float("nan"), 1.0)
    with pytest.raises(InvalidWorldError):
        Room("r", 1.0, 0.0, 0.0, 1.0)
    with pytest.raises(InvalidWorldError):
        SensorNoise(miss_rate=1.5)
    with pytest.raises(InvalidWorldError):
        SensorNoise(position_sd=-0.1)
    with pytest.raises(InvalidWorldError):
        ObjectKind("x", "pyramid")


def test_place_pose_faces_room_centre_and_mark_geometry() -> None:
    w = World(
        [ROOM],
        [Place("r1_1", 0.5, 2.5)],
        [WorldObject("b", "gas-bottle", 3.0, 2.5, yaw=0.5, mark=Mark(np.pi / 2 - 0.5))],
    )
    _, _, th = w.place_pose("r1_1")
    assert th == pytest.approx(0.0)
    b = w.object("b")
    assert b.mark_direction() == pytest.approx(np.pi / 2)
    c = b.mark_center()
    assert c is not None
    assert c[:2] == pytest.approx([3.0, 2.5 + 0.12])


def test_paths_go_around_objects() -> None:
    w = World(
        [ROOM],
        [Place("r1_1", 0.5, 2.5), Place("r1_2", 5.5, 2.5)],
        [WorldObject("can", "garbage-can", 3.0, 2.5)],
    )
    path = w.path(w.place("r1_1").xy, w.place("r1_2").xy)
    assert path is not None
    length = sum(np.linalg.norm(b - a) for a, b in itertools.pairwise(path))
    assert 5.0 < length < 6.0
    assert min(w.clearance(p) for p in path) >= w.robot_radius - 1e-6
    free = World([ROOM], [Place("r1_1", 0.5, 2.5), Place("r1_2", 5.5, 2.5)])
    assert len(free.path((0.5, 2.5), (5.5, 2.5)) or []) == 2


def test_grid_path_takes_the_same_one_of_equally_short_routes() -> None:
    from sensors.scenarios import make_scenario

    # the grid route between two places of this layout has a twin of the same grid length;
    # the 8-neighbour walk back from the goal (sensors.paths) keeps the heapq Dijkstra's
    # choice of before, 4.326 m with the exact end points, where scipy's own predecessors
    # give the twin, 4.301 m: move costs and trials do not depend on scipy's heap
    w = make_scenario("c1", None, np.random.default_rng(2)).robot.world
    path = w.path(w.place("r1_2").xy, w.place("r1_3").xy, radius=0.0)
    assert path is not None and len(path) == 42
    length = sum(float(np.linalg.norm(b - a)) for a, b in itertools.pairwise(path))
    assert length == pytest.approx(4.326011922547846, abs=1e-12)
    steps = {round(float(np.linalg.norm(b - a)), 6) for a, b in itertools.pairwise(path[1:-1])}
    assert steps <= {0.1, round(0.1 * np.sqrt(2), 6)}  # 8-connected cells of 0.1 m
    walled = World([ROOM], [], [WorldObject("can", "garbage-can", 3.0, 2.5)])
    assert walled.path((0.5, 2.5), (9.0, 2.5)) is None  # a goal outside the rooms
