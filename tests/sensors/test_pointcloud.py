"""The RGB-D camera and the point-cloud perception pipeline (issue 17's Done-when).

Every percept here comes from the cloud: the pipeline reads no geometry id and no name;
the tests score its percepts against the simulator's ground truth afterwards.
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from sensors import Mark, Place, Room, SensorNoise, SimulatedRobot, World, WorldObject
from sensors.camera import cast
from sensors.errors import InvalidWorldError
from sensors.pointcloud import CloudPerception, PositionModel, robot_from_camera
from sensors.rgbd import RGBDNoise, capture

pytestmark = pytest.mark.open3d


def _robot(objects: list[WorldObject], seed: int = 0, **kw: object) -> SimulatedRobot:
    world = World([Room("r1", 0.0, 0.0, 6.0, 5.0)], [Place("r1_1", 0.5, 2.5, 0.0)], objects)
    return SimulatedRobot(world, np.random.default_rng(seed), SensorNoise(), **kw)  # type: ignore[arg-type]


def _names(robot: SimulatedRobot) -> list[str]:
    return [d.name for d in robot.last_detections]


def test_an_object_alone_is_one_percept_with_its_shape_colour_and_position() -> None:
    for kind, color in (("garbage-can", "green"), ("gas-bottle", "red"), ("ball", "blue"),
                        ("box", "brown"), ("cup", "yellow")):  # fmt: skip
        robot = _robot([WorldObject("o", kind, 2.3, 2.4, yaw=0.4, color=color)])
        (p,) = robot.look()
        assert p.properties["shape"] == {kind: 1.0}, kind
        assert p.properties["color"] == {color: 1.0}, kind
        assert np.linalg.norm(p.position - np.array([2.3, 2.4])) < 0.08, kind


def _touching(gap: float, marked: bool = False) -> list[WorldObject]:
    """Two red gas bottles ``gap`` m apart, the second 70 degrees off the line of sight:
    from r1_1 their near sides make one surface (with the gap a metre, two apart)."""
    a, d = math.radians(70), 2 * 0.12 + gap
    mark = Mark(math.pi) if marked else None  # facing r1_1
    return [
        WorldObject("first", "gas-bottle", 3.0, 2.5, color="red", mark=mark),
        WorldObject("second", "gas-bottle", 3.0 + d * math.cos(a), 2.5 + d * math.sin(a),
                    color="red"),
    ]  # fmt: skip


def test_two_touching_objects_of_one_colour_are_one_percept() -> None:
    for seed in range(5):
        robot = _robot(_touching(0.005), seed)
        assert len(robot.look()) == 1, seed
        assert robot.last_cloud_percepts[0].width > 0.4  # both bottles' width
        assert len(_robot(_touching(0.3), seed).look()) == 2, seed


def test_two_touching_objects_of_two_colours_are_two_percepts() -> None:
    # a red ball against a green can, both in view: the pipeline splits the cluster by hue
    robot = _robot([
        WorldObject("can", "garbage-can", 3.0, 2.5, color="green"),
        WorldObject("ball", "ball", 3.0, 2.5 + 0.2 + 0.1 + 0.01, color="red"),
    ])  # fmt: skip
    percepts = robot.look()
    assert sorted(_names(robot)) == ["ball", "can"]
    assert {next(iter(p.properties["shape"])) for p in percepts} == {"garbage-can", "ball"}


def test_a_recovery_over_two_touching_bottles_ends_right_or_with_a_clear_failure() -> None:
    """The marked red bottle stands against a second red bottle: the first look merges them
    into one percept. The recovery must end with the marked bottle anchored, or fail with a
    reason (no exception, and never the other bottle)."""
    from planning.recovery import Mode, Recovery, RecoveryConfig

    statuses = []
    for seed in range(4):
        world = World(
            [Room("r1", 0.0, 0.0, 6.0, 5.0)],
            [Place("r1_1", 0.5, 2.5, 0.0), Place("r1_2", 1.8, 0.8, 0.9),
             Place("r1_3", 1.8, 4.2, -0.9)],
            _touching(0.005, marked=True),
        )  # fmt: skip
        robot = SimulatedRobot(world, np.random.default_rng(seed), SensorNoise())
        rec = Recovery(robot, config=RecoveryConfig(Mode.PROBABILISTIC))
        rep = rec.find("g1", "(and (shape g1 = gas-bottle) (color g1 = red) (mark g1 = t))")
        if rep.status == "anchored":
            assert robot.truth(rep.detection).name == "first", rep.log
        else:
            assert rep.reason, rep.status
        statuses.append(rep.status)
    assert len(statuses) == 4


def test_an_occluded_object_gives_no_percept() -> None:
    # the ball is right behind the can from r1_1
    robot = _robot([
        WorldObject("can", "garbage-can", 3.0, 2.5, color="green"),
        WorldObject("ball", "ball", 3.4, 2.5, color="red"),
    ])  # fmt: skip
    robot.look()
    assert _names(robot) == ["can"]


def test_a_partly_occluded_object_is_where_its_covariance_says() -> None:
    """A can half hidden behind another: its centroid is off, and its covariance says so."""
    d2, fractions = [], []
    for seed in range(12):
        offset = 0.22 + 0.02 * seed  # how far the far can sticks out: 15% to 75% in view
        robot = _robot(
            [
                WorldObject("near", "garbage-can", 2.2, 2.5, color="green"),
                WorldObject("far", "garbage-can", 3.6, 2.5 + offset, color="blue"),
            ],
            seed,
        )
        percepts = {robot.truth(p.id).name: p for p in robot.look()}
        assert "far" in percepts, seed
        det = next(d for d in robot.last_detections if d.name == "far")
        fractions.append(det.visible_fraction)
        m = percepts["far"].measurement
        assert m is not None
        dx, dy = 3.6 - robot.true_pose()[0], 2.5 + offset - robot.true_pose()[1]
        e = np.array([math.remainder(m.bearing - math.atan2(dy, dx), 2 * math.pi),
                      m.range - math.hypot(dx, dy)])  # fmt: skip
        d2.append(float(e @ np.linalg.solve(m.covariance, e)))
    assert max(fractions) < 0.9  # partly hidden, every time
    # each within the 99.9% ellipse, and all together not overconfident
    assert max(d2) < stats.chi2.ppf(0.999, 2)
    assert sum(d2) < stats.chi2.ppf(0.999, 2 * len(d2))


@pytest.mark.parametrize("suffix", [".pcd", ".ply"])
def test_a_cloud_written_and_read_back_gives_the_same_percepts(tmp_path: Path, suffix: str) -> None:
    """The path a real sensor's recording takes: open3d writes the cloud, reads it back."""
    import open3d as o3d

    from sensors.scenarios import make_scenario

    s = make_scenario("c2", None, np.random.default_rng(3))
    s.robot.look()
    frame = s.robot.last_frame
    cam = s.robot.config.camera
    pipeline = CloudPerception(cam.focal, robot_from_camera(cam.mount_height, cam.tilt))
    path = tmp_path / f"look{suffix}"
    assert o3d.t.io.write_point_cloud(str(path), frame.cloud)
    back = o3d.t.io.read_point_cloud(str(path))
    before, after = pipeline.percepts(frame.cloud), pipeline.percepts(back)
    assert before
    assert [(p.shape, p.color, p.mark_seen, p.points) for p in before] == [
        (p.shape, p.color, p.mark_seen, p.points) for p in after
    ]
    for a, b in zip(before, after, strict=True):
        assert a.range == pytest.approx(b.range, abs=1e-6)
        assert a.bearing == pytest.approx(b.bearing, abs=1e-6)
    # an 8-bit colour cloud (what most drivers record) too, and a legacy cloud
    legacy = o3d.geometry.PointCloud(
        o3d.utility.Vector3dVector(frame.cloud.point.positions.numpy())
    )
    legacy.colors = o3d.utility.Vector3dVector(frame.cloud.point.colors.numpy().astype(float))
    assert [p.shape for p in pipeline.percepts(legacy)] == [p.shape for p in before]


def test_the_mark_is_seen_facing_the_camera_and_not_turned_away() -> None:
    seen = _robot([WorldObject("b", "gas-bottle", 2.5, 2.5, color="red", mark=Mark(math.pi))])
    (p,) = seen.look()
    assert p.properties.get("mark") == {"t": 1.0}
    away = _robot([WorldObject("b", "gas-bottle", 2.5, 2.5, color="red", mark=Mark(0.0))])
    (q,) = away.look()
    assert "mark" not in q.properties and "mark" in q.unobserved


def test_the_pipeline_reads_no_ground_truth() -> None:
    """sensors/pointcloud.py imports nothing of the simulated world, camera or scene."""
    import sensors.pointcloud as module

    tree = ast.parse(Path(module.__file__).read_text())
    imported = {
        n.module if isinstance(n, ast.ImportFrom) else a.name
        for n in ast.walk(tree)
        if isinstance(n, ast.Import | ast.ImportFrom)
        for a in (n.names if isinstance(n, ast.Import) else [n])
    }
    assert not imported & {"sensors.world", "sensors.geometry", "sensors.camera", "sensors.rgbd",
                           "sensors.robot"}  # fmt: skip


def test_same_seed_same_cloud_and_percepts() -> None:
    def run() -> list[tuple[str, float, float]]:
        from sensors.scenarios import make_scenario

        s = make_scenario("d", None, np.random.default_rng(5))
        return [(p.id, *p.position) for p in s.robot.look()]

    assert run() == run()


def test_bad_input_is_refused_with_what_was_wrong() -> None:
    import open3d as o3d

    cam = robot_from_camera(0.6, 0.3)
    with pytest.raises(InvalidWorldError, match="4 x 4"):
        CloudPerception(100.0, np.eye(3))
    with pytest.raises(InvalidWorldError, match="focal"):
        CloudPerception(-1.0, cam)
    with pytest.raises(InvalidWorldError, match="palette"):
        CloudPerception(100.0, cam, mark_color="mauve")
    bare = o3d.t.geometry.PointCloud(o3d.core.Tensor(np.zeros((5, 3), np.float32)))
    with pytest.raises(InvalidWorldError, match="no colours"):
        CloudPerception(100.0, cam).percepts(bare)
    with pytest.raises(InvalidWorldError, match="not an open3d point cloud"):
        CloudPerception(100.0, cam).percepts(np.zeros((5, 3)))
    with pytest.raises(InvalidWorldError, match="increase"):
        PositionModel((1.0, 0.5), (0.1, 0.1), (0.1, 0.1))
    w = World([Room("r1", 0.0, 0.0, 6.0, 5.0)], [Place("r1_1", 0.5, 2.5, 0.0)],
              [WorldObject("o", "ball", 2.0, 2.5, color="mauve")])  # fmt: skip
    view = cast(w, w.place_pose("r1_1"))
    with pytest.raises(InvalidWorldError, match="cannot show"):
        capture(view, np.random.default_rng(0))
    with pytest.raises(InvalidWorldError, match="perception"):
        _robot([], perception="lidar").look()
    with pytest.raises(InvalidWorldError, match="RGBDNoise"):
        RGBDNoise(sd0=-1.0)


def test_an_empty_cloud_has_no_percepts() -> None:
    import open3d as o3d

    empty = o3d.t.geometry.PointCloud(o3d.core.Tensor(np.zeros((0, 3), np.float32)))
    empty.point.colors = o3d.core.Tensor(np.zeros((0, 3), np.float32))
    assert CloudPerception(100.0, robot_from_camera(0.6, 0.3)).percepts(empty) == []


def test_junk_returns_far_away_or_not_finite_are_ignored() -> None:
    import open3d as o3d

    from sensors.scenarios import make_scenario

    s = make_scenario("c2", None, np.random.default_rng(3))
    s.robot.look()
    cloud = s.robot.last_frame.cloud
    cam = s.robot.config.camera
    pipeline = CloudPerception(cam.focal, robot_from_camera(cam.mount_height, cam.tilt))
    pts, cols = pipeline.arrays(cloud)
    junk = np.array([[1e7, 1e7, 1e7], [np.nan, 0.0, 1.0], [0.0, np.inf, 2.0]])
    dirty = o3d.t.geometry.PointCloud(o3d.core.Tensor(np.vstack([pts, junk]).astype(np.float32)))
    dirty.point.colors = o3d.core.Tensor(np.vstack([cols, np.zeros((3, 3))]).astype(np.float32))
    assert [(p.shape, p.points) for p in pipeline.percepts(dirty)] == [
        (p.shape, p.points) for p in pipeline.percepts(cloud)
    ]
