"""The ray-casting camera: segmentation, occlusion, marks, positions (paper §5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sensors import (
    CameraModel,
    EmptyViewError,
    Place,
    RobotConfig,
    Room,
    SensorNoise,
    SimulatedRobot,
    World,
    WorldObject,
)
from sensors.camera import cast, detect

pytestmark = pytest.mark.open3d

PERFECT = SensorNoise.perfect()


def _seen(robot: SimulatedRobot) -> dict[str, object]:
    return {robot.truth(p.id).name: p for p in robot.look()}


def test_hidden_ball_is_not_seen_from_the_front(
    small_world: World, rng: np.random.Generator
) -> None:
    robot = SimulatedRobot(small_world, rng, PERFECT)
    seen = _seen(robot)
    assert set(seen) == {"can", "cup", "bottle"}
    view = robot.last_view
    assert view is not None
    assert view.pixels()[small_world.index_of("ball")] == 0
    assert not small_world.visible_from("ball", "r1_1")
    assert small_world.visible_from("ball", "r1_3")
    assert small_world.visible_from("ball", "r1_2")
    robot.move_to("r1_3")
    assert "ball" in _seen(robot)


def test_percept_fields(small_world: World, rng: np.random.Generator) -> None:
    robot = SimulatedRobot(small_world, rng, PERFECT)
    percepts = robot.look()
    can = next(p for p in percepts if robot.truth(p.id).name == "can")
    assert can.id.startswith("d")
    assert can.modality == "vision"
    assert dict(can.properties["shape"]) == {"garbage-can": 1.0}
    assert dict(can.properties["color"]) == {"green": 1.0}
    assert "mark" in can.unobserved
    assert "mark" not in can.properties
    assert can.viewpoint == "r1_1"
    assert can.time == pytest.approx(robot.clock)
    assert can.position is not None
    assert can.position.shape == (2,)
    assert can.covariance is not None
    assert can.covariance.shape == (2, 2)
    # ids are fresh every look, as a real detector's
    ids = {robot.truth(p.id).name: p.id for p in percepts}
    assert sorted(ids.values()) == sorted(f"d{i}" for i in range(1, len(ids) + 1))
    robot.move_to("r1_3")
    again = {robot.truth(p.id).name: p.id for p in robot.look()}
    assert again["can"] != ids["can"] and set(again.values()).isdisjoint(ids.values())
    assert robot.percept_id("can") == again["can"]  # the newest id of the object


def test_stable_ids_are_the_oracle_ablation(small_world: World, rng: np.random.Generator) -> None:
    robot = SimulatedRobot(small_world, rng, PERFECT, stable_ids=True)
    ids = {robot.truth(p.id).name: p.id for p in robot.look()}
    assert sorted(ids.values()) == [f"s{i}" for i in range(1, len(ids) + 1)]
    robot.move_to("r1_3")
    again = {robot.truth(p.id).name: p.id for p in robot.look()}
    assert again["can"] == ids["can"]
    assert again["ball"] == f"s{len(ids) + 1}"


def test_surface_bias_is_corrected(small_world: World) -> None:
    pose = small_world.place_pose("r1_1")
    view = cast(small_world, pose)
    i = small_world.index_of("can")
    raw = view.points[view.objects == i][:, :2].mean(axis=0)
    axis = small_world.object("can").xy
    # the raw mean of the visible points sits about (π/4)·r in front of the axis
    assert np.linalg.norm(raw - axis) == pytest.approx(math.pi / 4 * 0.2, abs=0.025)
    (can,) = [
        d for d in detect(small_world, view, PERFECT, np.random.default_rng(0)) if d.name == "can"
    ]
    assert np.linalg.norm(can.position - axis) < 0.02


def test_mark_seen_only_from_its_side(small_world: World, rng: np.random.Generator) -> None:
    robot = SimulatedRobot(small_world, rng, PERFECT)
    assert "mark" not in _seen(robot)["bottle"].properties  # type: ignore[attr-defined]
    robot.move_to("r1_4")
    bottle = _seen(robot)["bottle"]
    assert dict(bottle.properties["mark"]) == {"t": 1.0}  # type: ignore[attr-defined]
    assert small_world.mark_visible_from("bottle", "r1_4")
    assert not small_world.mark_visible_from("bottle", "r1_1")
    assert not small_world.mark_visible_from("bottle", "r1_2")
    assert not small_world.mark_visible_from("can", "r1_4")  # no mark at all


def test_side_visibility_table_from_an_estimated_position(small_world: World) -> None:
    b = small_world.object("bottle")
    table = {
        (round(math.degrees(a)), p): small_world.side_visible_from(
            b.xy, a, p, radius=0.12, height=0.38
        )
        for a in np.linspace(0, 2 * math.pi, 8, endpoint=False)
        for p in small_world.places
    }
    assert table[(90, "r1_4")]
    assert not table[(90, "r1_1")]
    assert table[(180, "r1_1")]
    assert not table[(0, "r1_1")]  # the back side


def test_camera_looking_at_nothing() -> None:
    w = World([Room("r", 0.0, 0.0, 4.0, 4.0, walls=False)], [Place("p", 2.0, 2.0, 0.0)])
    with pytest.raises(EmptyViewError, match="sees no geometry"):
        cast(w, (2.0, 2.0, 0.0), CameraModel(tilt=-1.2))
    robot = SimulatedRobot(
        w, np.random.default_rng(0), config=RobotConfig(camera=CameraModel(tilt=-1.2))
    )
    with pytest.raises(EmptyViewError):
        robot.look()


def test_same_seed_same_percepts(small_world: World) -> None:
    def run(seed: int) -> list[object]:
        r = SimulatedRobot(small_world, np.random.default_rng(seed))
        out = list(r.look())
        r.move_to("r1_3")
        out += r.look()
        r.move_to("r1_4")
        out += r.look(target=out[0].id)
        return out

    assert run(3) == run(3)
    assert run(3) != run(4)


def test_covariance_grows_with_range() -> None:
    w = World(
        [Room("r", 0.0, 0.0, 10.0, 4.0)],
        [Place("p", 0.5, 2.0, 0.0)],
        [WorldObject("near", "garbage-can", 2.0, 2.6), WorldObject("far", "garbage-can", 7.0, 1.4)],
    )
    view = cast(w, w.place_pose("p"))
    dets = {d.name: d for d in detect(w, view, SensorNoise(), np.random.default_rng(0))}
    assert np.trace(dets["far"].covariance) > 2 * np.trace(dets["near"].covariance)


def test_look_at_target_turns_the_robot(small_world: World, rng: np.random.Generator) -> None:
    robot = SimulatedRobot(small_world, rng, PERFECT)
    ids = {robot.truth(p.id).name: p.id for p in robot.look()}
    robot.move_to("r1_2")  # faces +y; the cup is behind-left
    t0 = robot.clock
    seen = {robot.truth(p.id).name for p in robot.look(target=ids["cup"])}
    assert "cup" in seen
    assert robot.clock > t0 + robot.config.look_time  # turning took time
    x, y, th = robot.true_pose()
    cup = small_world.object("cup")
    assert th == pytest.approx(math.atan2(cup.y - y, cup.x - x), abs=0.05)


def test_planner_tables(small_world: World) -> None:
    b = small_world.object("bottle")
    sides = small_world.side_table(b.xy, radius=0.12, height=0.38, n_sides=4)
    assert set(sides) == set(small_world.places)
    assert sides["r1_4"][1]  # side 1 faces +y, towards r1_4
    assert not sides["r1_1"][1]
    marks = small_world.mark_table()
    assert set(marks) == {("bottle", p) for p in small_world.places}
    assert marks[("bottle", "r1_4")]
    vis = small_world.visibility_table()
    assert not vis[("ball", "r1_1")]
    assert vis[("ball", "r1_3")]


def test_rays_are_open3d_pinhole_rays() -> None:
    import open3d as o3d

    from sensors.camera import camera_directions

    rng = np.random.default_rng(5)
    for cam in (CameraModel(), CameraModel(width=64, height=48, hfov_deg=90.0, tilt=0.0)):
        for _ in range(5):
            pose = (rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-math.pi, math.pi))
            ext, _ = cam.extrinsic(pose)
            theirs = o3d.t.geometry.RaycastingScene.create_rays_pinhole(
                o3d.core.Tensor(cam.intrinsic()), o3d.core.Tensor(ext), cam.width, cam.height
            ).numpy()
            ours = cam.rays(pose)
            assert ours.shape == theirs.shape == (cam.height, cam.width, 6)
            np.testing.assert_allclose(ours[..., :3], theirs[..., :3], rtol=0, atol=1e-6)
            np.testing.assert_allclose(ours[..., 3:], theirs[..., 3:], rtol=0, atol=1e-6)
        in_camera = o3d.t.geometry.RaycastingScene.create_rays_pinhole(
            o3d.core.Tensor(cam.intrinsic()), o3d.core.Tensor(np.eye(4)), cam.width, cam.height
        ).numpy()[..., 3:]
        d = camera_directions(cam)
        np.testing.assert_allclose(d, in_camera, rtol=0, atol=1e-6)
        assert np.all(d[..., 2] == 1.0)  # z_cam = 1: a ray's t_hit is the pixel's depth
