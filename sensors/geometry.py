"""Meshes and the open3d ray-casting scene of a world (paper §5, the camera's world).

Each object becomes a triangle mesh in an :class:`open3d.t.geometry.RaycastingScene`;
a mark is its own thin box patch 2 mm off the surface, so it gets its own
geometry id and the camera can tell "the mark's pixels" from "the object's".
Floors, walls and obstacles are meshes too (they occlude) but are never
perceived.

open3d is imported lazily inside :func:`build_scene` (importing it costs about
1.4 s), so importing :mod:`sensors` stays cheap.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sensors.objects import Obstacle, Room, WorldObject

__all__ = ["MARK_OFFSET", "MARK_THICKNESS", "SceneGeometry", "build_scene"]

MARK_OFFSET = 0.002
"""Gap between a mark patch and its object's surface (m)."""
MARK_THICKNESS = 0.002
"""Thickness of a mark patch (m)."""

PART_OBJECT, PART_MARK, PART_FLOOR, PART_WALL, PART_OBSTACLE = 0, 1, 2, 3, 4


@dataclass(frozen=True, eq=False)
class SceneGeometry:
    """A built ray-casting scene and the meaning of its geometry ids.

    Attributes
    ----------
    scene : open3d.t.geometry.RaycastingScene
        The scene (not picklable; rebuild it from the world).
    object_of : numpy.ndarray of int, shape (n_geometries + 1,)
        For each geometry id, the index of the object it belongs to (its body
        or its mark), ``-1`` for floors, walls and obstacles. The last entry is
        ``-1`` too, so a ray that hits nothing (id ``-1``) indexes it.
    mark_of : numpy.ndarray of int
        For each geometry id, the index of the object whose mark it is, or ``-1``.
    part : numpy.ndarray of int
        0 object body, 1 mark, 2 floor, 3 wall, 4 obstacle (last entry: 2, unused).
    """

    scene: Any
    object_of: np.ndarray
    mark_of: np.ndarray
    part: np.ndarray

    @property
    def n_geometries(self) -> int:
        """Number of meshes in the scene."""
        return int(self.part.size - 1)


def _rot_z(mesh: Any, yaw: float) -> Any:
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return mesh.rotate(rot, center=np.zeros(3))


def _box(
    o3d: Any, lx: float, ly: float, lz: float, x: float, y: float, z0: float, yaw: float
) -> Any:
    m = o3d.geometry.TriangleMesh.create_box(lx, ly, lz)
    m.translate(np.array([-lx / 2, -ly / 2, 0.0]))
    _rot_z(m, yaw)
    m.translate(np.array([x, y, z0]))
    return m


def object_mesh(o3d: Any, obj: WorldObject) -> Any:
    """The legacy triangle mesh of an object's body."""
    k = obj.kind
    if k.primitive == "box":
        return _box(o3d, *k.size, obj.x, obj.y, 0.0, obj.yaw)
    if k.primitive == "sphere":
        m = o3d.geometry.TriangleMesh.create_sphere(k.radius, resolution=12)
        m.translate(np.array([obj.x, obj.y, k.radius]))
        return m
    m = o3d.geometry.TriangleMesh.create_cylinder(k.radius, k.height, resolution=24, split=1)
    m.translate(np.array([obj.x, obj.y, k.height / 2]))
    if k.primitive == "cup":
        hl, hw, hh = 0.35 * k.radius, 0.25 * k.radius, 0.6 * k.height
        d = k.radius + hl / 2 - 0.002
        handle = _box(
            o3d,
            hl,
            hw,
            hh,
            obj.x + d * math.cos(obj.yaw),
            obj.y + d * math.sin(obj.yaw),
            0.2 * k.height,
            obj.yaw,
        )
        m = m + handle
    return m


def mark_mesh(o3d: Any, obj: WorldObject) -> Any | None:
    """The thin patch of an object's mark, or ``None`` without a mark."""
    direction = obj.mark_direction()
    if direction is None:
        return None
    w, h = obj.mark_size()
    p = obj.surface_point(direction)
    m = o3d.geometry.TriangleMesh.create_box(MARK_THICKNESS, w, h)
    m.translate(np.array([MARK_OFFSET, -w / 2, -h / 2]))
    _rot_z(m, direction)
    m.translate(p)
    return m


def build_scene(
    rooms: Sequence[Room], objects: Sequence[WorldObject], obstacles: Sequence[Obstacle]
) -> SceneGeometry:
    """Build the ray-casting scene of a world (floors, walls, obstacles, objects, marks)."""
    import open3d as o3d

    scene = o3d.t.geometry.RaycastingScene()
    object_of: list[int] = []
    mark_of: list[int] = []
    part: list[int] = []

    def add(mesh: Any, obj: int, mark: int, kind: int) -> None:
        gid = scene.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(mesh))
        assert gid == len(part), "open3d geometry ids are expected in insertion order"
        object_of.append(obj)
        mark_of.append(mark)
        part.append(kind)

    for i, obj in enumerate(objects):
        add(object_mesh(o3d, obj), i, -1, PART_OBJECT)
        mm = mark_mesh(o3d, obj)
        if mm is not None:
            add(mm, i, i, PART_MARK)
    for ob in obstacles:
        add(_box(o3d, *ob.size, ob.x, ob.y, 0.0, ob.yaw), -1, -1, PART_OBSTACLE)
    for room in rooms:
        lx, ly = room.xmax - room.xmin, room.ymax - room.ymin
        cx, cy = room.center
        add(_box(o3d, lx, ly, 0.01, cx, cy, -0.01, 0.0), -1, -1, PART_FLOOR)
        if room.walls:
            t, hgt = 0.05, room.wall_height
            add(_box(o3d, lx + 2 * t, t, hgt, cx, room.ymin - t / 2, 0.0, 0.0), -1, -1, PART_WALL)
            add(_box(o3d, lx + 2 * t, t, hgt, cx, room.ymax + t / 2, 0.0, 0.0), -1, -1, PART_WALL)
            add(_box(o3d, t, ly, hgt, room.xmin - t / 2, cy, 0.0, 0.0), -1, -1, PART_WALL)
            add(_box(o3d, t, ly, hgt, room.xmax + t / 2, cy, 0.0, 0.0), -1, -1, PART_WALL)
    return SceneGeometry(
        scene,
        np.array([*object_of, -1], dtype=np.int64),
        np.array([*mark_of, -1], dtype=np.int64),
        np.array([*part, PART_FLOOR], dtype=np.int64),
    )


def cast(geometry: SceneGeometry, rays: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cast float rays of shape (..., 6); return geometry ids (-1 for misses), t_hit, normals.

    The normals (shape (..., 3), world frame) are the hit triangles' (zero on a miss).
    """
    import open3d as o3d

    shape = rays.shape[:-1]
    t_rays = o3d.core.Tensor.from_numpy(np.ascontiguousarray(rays.reshape(-1, 6), dtype=np.float32))
    ans = geometry.scene.cast_rays(t_rays)
    ids = ans["geometry_ids"].numpy().astype(np.int64)
    ids[ids == o3d.t.geometry.RaycastingScene.INVALID_ID] = -1
    t = ans["t_hit"].numpy().astype(np.float64)
    normals = ans["primitive_normals"].numpy().astype(np.float64)
    return ids.reshape(shape), t.reshape(shape), normals.reshape(*shape, 3)
