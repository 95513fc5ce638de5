"""Percepts from an RGB-D point cloud: what a real robot's vision does, on open3d.

The pipeline takes one look's coloured point cloud in the camera frame (x right,
y down, z forward, metres; the frame of every RGB-D driver) and the camera's
mounting on the robot, and reports the objects in it as :class:`CloudPercept`
values: shape, colour, whether a mark is seen, the bearing and range in the
robot frame and their covariance. It reads nothing but the cloud, the camera's
focal length and mounting, the robot's object models (:data:`sensors.objects.KINDS`,
their sizes) and optionally the robot's map of furniture; no geometry id, no
object name. :mod:`sensors.rgbd` makes such clouds in simulation; a recording of
a real sensor read with ``open3d.t.io.read_point_cloud`` goes the same way.

The steps, each an open3d or numpy call:

1. The cloud goes to the robot frame (x forward, y left, z up, on the floor)
   through the mounting transform.
2. Voxel grid (:data:`VOXEL` m, numpy: every voxel keeps its points' mean). The
   planes and clusters are found on the voxels, which is what makes one
   160 x 120 frame take a few milliseconds instead of 40 (measured in
   ``experiments.bench_sensors``); every point then takes its voxel's label.
3. The floor is the RANSAC plane of the low points, when it is level;
   walls are vertical RANSAC planes larger than any object and solid (inliers
   spanning more than :data:`WALL_SPAN` m, mostly filled). Points within the
   depth noise (at least :data:`PLANE_DISTANCE`) of them go. RANSAC is
   :func:`_ransac_plane`, a seeded numpy one: open3d's ``segment_plane`` gives
   the same cloud different planes now and then (its OpenMP threads share one
   generator), and a trial must be the same for the same seed.
4. Furniture the map knows (discs in the robot frame) is removed.
5. ``cluster_dbscan`` groups the rest: one cluster, one percept. Two objects
   that touch are one cluster; an occluder that cuts an object in two gives two.
6. Per cluster: the shape is the known kind whose height and seen width are
   nearest (clusters like no kind are dropped); the colour is the palette word
   nearest the brightest points' mean (:data:`COLOR_RGB`); a mark is seen when
   enough points have the mark's colour and the patch they form faces the
   camera; the position is the points' floor centroid moved back by the
   perceived kind's surface bias, with the covariance of :class:`PositionModel`
   plus the error of a partly seen segment.
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from sensors.errors import InvalidWorldError
from sensors.objects import KINDS, ObjectKind

__all__ = [
    "COLOR_RGB",
    "CloudPercept",
    "CloudPerception",
    "PositionModel",
    "robot_from_camera",
]

COLOR_RGB: Mapping[str, tuple[float, float, float]] = {
    "green": (0.10, 0.60, 0.15),
    "olive": (0.50, 0.50, 0.10),
    "red": (0.80, 0.10, 0.10),
    "orange": (1.00, 0.55, 0.05),
    "blue": (0.10, 0.20, 0.80),
    "cyan": (0.05, 0.70, 0.80),
    "white": (0.95, 0.95, 0.95),
    "gray": (0.50, 0.50, 0.50),
    "yellow": (0.95, 0.90, 0.10),
    "black": (0.08, 0.08, 0.08),
    "brown": (0.45, 0.27, 0.10),
    "purple": (0.50, 0.10, 0.60),
}
"""The colour words and their prototypes (linear RGB in [0, 1]): the colour classifier's
palette, and in simulation the objects' albedo (:mod:`sensors.rgbd`)."""

VOXEL = 0.025
"""Voxel size (m) of the grid that the planes and clusters are found on."""
MIN_BIN = 10
"""Fewest detections of a calibration's range bin for :class:`PositionModel` to use it."""
PLANE_DISTANCE = 0.02
"""Points within this distance of the floor or a wall plane belong to it (m)."""
WALL_SPAN = 1.2
"""A vertical plane is a wall when its inliers span more than this, horizontally or up (m)."""
FLOOR_BAND = 0.1
"""Voxels below this height (m, by the mounting) are the candidates of the floor's plane."""
MARK_PLANE_POINTS = 30
"""From this many mark points on, the patch's facing is its own plane's normal (up close the
object's axis, from a cut cluster, is not known well enough to say which side it is on)."""
SPLIT_SHARE = 0.08
"""Share of a cluster's coloured points a second hue needs to make it two objects (a red ball
against a green can seen side-on: 10%; colour noise and white balance: well under 1%)."""
RANSAC_TRIALS = 60
"""Planes RANSAC tries per proposal (the chance of missing a plane of 30% of the points: 0.2%)."""
PLANE_SAMPLE = 1200
"""Most voxels a RANSAC plane proposal looks at (every k-th of those left)."""
CLUSTER_EPS = 0.05
"""DBSCAN neighbourhood radius (m) up to :data:`CLUSTER_RANGE`: two voxels, so that a gap of
5 cm splits two objects (the ball 6 cm behind its can in setup c1) and a touching pair stays one
cluster."""
CLUSTER_RANGE = 3.0
"""Beyond this range (m) the neighbourhood grows with the range, as the pixels' spacing and the
depth noise do: the cloud is clustered in coordinates shrunk towards the camera by
``range / CLUSTER_RANGE``, so a far object is not shattered into fragments."""


_COLOR_NAMES = tuple(COLOR_RGB)
_PALETTE = np.array([COLOR_RGB[c] for c in _COLOR_NAMES])
_HUE_DIRECTIONS = np.array(
    [np.array(c) / np.linalg.norm(c) for c in COLOR_RGB.values()]
)  # fmt: skip
_ACHROMATIC = np.array([i for i, c in enumerate(COLOR_RGB) if c in ("white", "gray", "black")])


def _hue_families() -> np.ndarray:
    """Each palette colour's hue family (an index shared within the family).

    Colours whose directions are within 16 degrees (cosine 0.96), chained: olive,
    yellow, brown and orange differ in brightness, not hue.
    """
    fam = np.arange(len(_HUE_DIRECTIONS))
    close = _HUE_DIRECTIONS @ _HUE_DIRECTIONS.T > 0.96
    for _ in range(len(fam)):
        fam = np.array([fam[close[i]].min() for i in range(len(fam))])
    return fam


_HUE_FAMILY = _hue_families()


def robot_from_camera(mount_height: float, tilt: float) -> np.ndarray:
    """The 4 x 4 transform from the camera frame to the robot frame.

    A camera ``mount_height`` m above the floor on the robot's axis, looking
    forward and ``tilt`` rad down (the simulated robot's
    :class:`sensors.camera.CameraModel`). A real robot gives its own transform
    from its calibration (``CloudPerception(camera_to_robot=...)``).
    """
    c, s = math.cos(tilt), math.sin(tilt)
    fwd = np.array([c, 0.0, -s])
    right = np.array([0.0, -1.0, 0.0])
    down = np.cross(fwd, right)
    t = np.eye(4)
    t[:3, :3] = np.stack([right, down, fwd], axis=1)
    t[:3, 3] = [0.0, 0.0, mount_height]
    return t


@dataclass(frozen=True, slots=True)
class PositionModel:
    """The position error of the pipeline's percepts by range, and its covariance.

    Attributes
    ----------
    ranges : tuple of float
        Bin centres (m), increasing.
    sd_range, sd_lateral : tuple of float
        Root-mean-square error of the measured range and of the lateral
        position (range times bearing error) in each bin (m).
    source : str
        Where the numbers come from (the calibration command that measured them).

    ``sd(r)`` interpolates linearly between bin centres and holds the end values
    outside them. :meth:`default` reads the committed calibration
    (``belief/models/calibrated.json``, written by ``python -m experiments
    calibrate``).
    """

    ranges: tuple[float, ...]
    sd_range: tuple[float, ...]
    sd_lateral: tuple[float, ...]
    source: str = ""

    def __post_init__(self) -> None:
        n = len(self.ranges)
        if n == 0 or len(self.sd_range) != n or len(self.sd_lateral) != n:
            raise InvalidWorldError(
                "PositionModel needs as many range bins as range and lateral errors, at least one"
            )
        vals = (*self.ranges, *self.sd_range, *self.sd_lateral)
        if not all(isinstance(v, int | float) and math.isfinite(v) and v >= 0 for v in vals):
            raise InvalidWorldError(f"PositionModel values must be finite and >= 0: {vals}")
        if any(b <= a for a, b in zip(self.ranges, self.ranges[1:], strict=False)):
            raise InvalidWorldError(f"PositionModel ranges must increase: {self.ranges}")

    def sd(self, rng: float) -> tuple[float, float]:
        """The range and lateral standard deviations at range ``rng`` (m), at least 2 mm.

        (The calibration's whole views are 6-10 mm rms laterally up to 3 m: a floor of
        1 cm, the id path's, made their bearings three times too uncertain.)
        """
        r = np.interp(rng, self.ranges, self.sd_range)
        lat = np.interp(rng, self.ranges, self.sd_lateral)
        return max(float(r), 0.002), max(float(lat), 0.002)

    @classmethod
    def load(cls, path: str | Path) -> PositionModel:
        """Read the position table of a calibration (``python -m experiments calibrate``'s JSON).

        Its ``position.bins`` (``range_min``, ``range_max``, ``count``, ``rms_range``,
        ``rms_lateral``, whole views only); bins of fewer than :data:`MIN_BIN` are left out.
        """
        try:
            data = json.loads(Path(path).read_text())
            bins = [b for b in data["position"]["bins"] if int(b["count"]) >= MIN_BIN]
            return cls(
                tuple(0.5 * (float(b["range_min"]) + float(b["range_max"])) for b in bins),
                tuple(float(b["rms_range"]) for b in bins),
                tuple(float(b["rms_lateral"]) for b in bins),
                str(data.get("command", path)),
            )
        except (OSError, ValueError, KeyError, TypeError, InvalidWorldError) as e:
            raise InvalidWorldError(f"{path}: not a calibration's position table ({e})") from None

    @classmethod
    def default(cls) -> PositionModel:
        """The committed calibration of the point-cloud pipeline, or :meth:`hand_set` without one.

        ``belief/models/calibrated.json`` when its perception is ``cloud``.
        """
        return _committed_position()

    @classmethod
    def hand_set(cls) -> PositionModel:
        """The id-based camera's drawn noise, :class:`sensors.noise.SensorNoise`'s defaults.

        Range 3 cm + 3 cm per m, bearing 0.01 rad.
        """
        from sensors.noise import SensorNoise

        n, rs = SensorNoise(), (0.0, 10.0)
        return cls(
            rs,
            tuple(n.position_sd + n.position_sd_per_m * r for r in rs),
            tuple(n.bearing_sd * r for r in rs),
            "hand-set",
        )


@functools.cache
def _committed_position() -> PositionModel:
    ref = resources.files("belief") / "models" / "calibrated.json"
    if ref.is_file():
        with resources.as_file(ref) as p:
            if json.loads(Path(p).read_text()).get("perception") == "cloud":
                return PositionModel.load(p)
    return PositionModel.hand_set()


@dataclass(frozen=True, eq=False)
class CloudPercept:
    """One object the pipeline found in a point cloud.

    Attributes
    ----------
    shape, color : str
        The perceived kind's name and colour word.
    mark_seen : bool
        Whether enough mark-coloured points face the camera.
    bearing, range : float
        Of the object's axis in the robot frame (rad, counter-clockwise from
        forward; m, on the floor).
    covariance : ndarray, shape (2, 2)
        Of ``(bearing, range)``.
    points, mark_points : int
        The cluster's points, and those of them with the mark's colour.
    visible_fraction : float
        Points over those the whole silhouette of the perceived kind would
        give at this range (1 when it is all in view).
    height, width : float
        The cluster's measured top (m above the floor) and width across the line of sight.
    indices : ndarray of int
        The cluster's points, as indices into the input cloud.
    """

    shape: str
    color: str
    mark_seen: bool
    bearing: float
    range: float
    covariance: np.ndarray
    points: int
    mark_points: int
    visible_fraction: float
    height: float
    width: float
    indices: np.ndarray


def _ransac_plane(pts: np.ndarray, seed: int) -> np.ndarray:
    """The largest plane ``(a, b, c, d)`` (unit normal) of some points, by RANSAC.

    :data:`RANSAC_TRIALS` planes through three points drawn with a generator seeded
    by ``seed``; the one with the most points within :data:`PLANE_DISTANCE` is
    refitted to them by least squares (SVD). Written here rather than open3d's
    ``segment_plane`` because open3d runs its trials on OpenMP threads that share
    one generator, so the same cloud does not always give the same plane
    (measured: the tensor and the legacy clouds' both, once in about ten calls,
    which broke the simulator's same-seed-same-trial guarantee); vectorized, the
    trials cost the same (0.3 ms on 1200 points).
    """
    rng = np.random.default_rng(seed)
    tri = pts[rng.integers(0, len(pts), size=(RANSAC_TRIALS, 3))]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norm = np.linalg.norm(normals, axis=1)
    ok = norm > 1e-12
    normals = normals[ok] / norm[ok, None]
    if len(normals) == 0:
        return np.array([0.0, 0.0, 1.0, 0.0])
    offsets = -np.sum(normals * tri[ok, 0], axis=1)
    counts = np.count_nonzero(np.abs(pts @ normals.T + offsets) < PLANE_DISTANCE, axis=0)
    k = int(np.argmax(counts))
    inl = pts[np.abs(pts @ normals[k] + offsets[k]) < PLANE_DISTANCE]
    if len(inl) >= 3:
        centre = inl.mean(axis=0)
        normal = np.linalg.svd(inl - centre, full_matrices=False)[2][-1]
        return np.array([*normal, -float(normal @ centre)])
    return np.array([*normals[k], offsets[k]])


def _quantile(x: np.ndarray, q: float) -> float:
    """The ``q`` quantile of ``x`` (the lower of the two nearest ranks), by a partial sort.

    ``np.percentile`` costs ten times as much on the few hundred points of a cluster.
    """
    k = int(q * (len(x) - 1))
    return float(np.partition(x, k)[k])


def _segment_distance(p: np.ndarray, a: tuple[float, float], b: tuple[float, float]) -> np.ndarray:
    """Distance of each 2-D point in ``p`` (n, 2) to the segment from ``a`` to ``b``."""
    a_, ab = np.asarray(a, float), np.asarray(b, float) - np.asarray(a, float)
    t = np.clip((p - a_) @ ab / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    return np.asarray(np.linalg.norm(p - (a_ + t[:, None] * ab), axis=1))


def _width_range(kind: ObjectKind) -> tuple[float, float]:
    """The least and greatest horizontal width of a kind across a line of sight (m)."""
    if kind.primitive == "box":
        return min(kind.size[0], kind.size[1]), math.hypot(kind.size[0], kind.size[1])
    if kind.primitive == "cup":
        return 2.0 * kind.radius, 2.35 * kind.radius  # the handle sticks out on one side
    return 2.0 * kind.radius, 2.0 * kind.radius


@dataclass(frozen=True, eq=False)
class CloudPerception:
    """The point-cloud pipeline with its parameters (see the module's steps).

    Parameters
    ----------
    focal : float
        The camera's focal length in pixels (for the expected size of a silhouette).
    camera_to_robot : ndarray, shape (4, 4)
        Camera frame to robot frame (:func:`robot_from_camera`).
    kinds : sequence of ObjectKind, optional
        The objects the robot knows (default: every registered kind).
    position : PositionModel, optional
        The range and lateral error by range (default :meth:`PositionModel.default`).
    mark_color : str
        The colour word of marks (the paper's white).
    min_points : int
        Fewest points of a cluster for a percept (8: a cup 3.5 m away, whose
        lowest 2.5 cm went with the floor, still is one).
    min_visible_fraction : float
        Fewest points as a share of the silhouette's for a percept.
    mark_min_points : int
        Fewest mark-coloured points for a mark.
    mark_min_facing : float
        Smallest cosine between the mark patch's normal and the line of sight.
    max_range : float
        Clusters farther than this are not reported (m).
    depth_sd : tuple of float
        The sensor's depth noise ``a + b z^2`` (m), its datasheet's: points within
        2.5 sd of a plane belong to it (at least :data:`PLANE_DISTANCE`).
    """

    focal: float
    camera_to_robot: np.ndarray
    kinds: Sequence[ObjectKind] = field(default_factory=lambda: tuple(KINDS.values()))
    position: PositionModel = field(default_factory=PositionModel.default)
    mark_color: str = "white"
    min_points: int = 8
    min_visible_fraction: float = 0.1
    mark_min_points: int = 5
    mark_min_facing: float = 0.3
    max_range: float = 8.0
    depth_sd: tuple[float, float] = (0.0012, 0.0019)

    def __post_init__(self) -> None:
        t = np.asarray(self.camera_to_robot, float)
        if t.shape != (4, 4) or not np.all(np.isfinite(t)):
            raise InvalidWorldError("camera_to_robot must be a finite 4 x 4 matrix")
        if not (math.isfinite(self.focal) and self.focal > 0):
            raise InvalidWorldError(f"focal must be a positive number of pixels, got {self.focal}")
        if self.mark_color not in COLOR_RGB:
            raise InvalidWorldError(
                f"mark colour {self.mark_color!r} is not a palette colour ({', '.join(COLOR_RGB)})"
            )
        if not self.kinds:
            raise InvalidWorldError("CloudPerception needs at least one object kind")
        object.__setattr__(self, "camera_to_robot", t)

    # ------------------------------------------------------------------ input
    @staticmethod
    def arrays(cloud: Any) -> tuple[np.ndarray, np.ndarray]:
        """Points (n, 3) and colours (n, 3, in [0, 1]) of an open3d tensor or legacy cloud."""
        if hasattr(cloud, "point"):  # open3d.t.geometry.PointCloud
            pts = cloud.point.positions.numpy()
            cols = cloud.point.colors.numpy() if "colors" in cloud.point else None
        elif hasattr(cloud, "points"):  # open3d.geometry.PointCloud
            pts = np.asarray(cloud.points)
            cols = np.asarray(cloud.colors) if cloud.has_colors() else None
        else:
            raise InvalidWorldError(f"not an open3d point cloud: {type(cloud).__name__}")
        if cols is None or len(cols) != len(pts):
            raise InvalidWorldError("the point cloud has no colours: an RGB-D cloud is needed")
        cols = np.asarray(cols, np.float64)
        if cols.size and cols.max() > 1.0 + 1e-6:  # 8-bit colours
            cols = cols / 255.0
        return np.asarray(pts, np.float64).reshape(-1, 3), cols.reshape(-1, 3)

    # -------------------------------------------------------------- pipeline
    def percepts(
        self,
        cloud: Any,
        furniture: Sequence[tuple[float, float, float]] = (),
        walls: Sequence[tuple[float, float, float, float]] = (),
        map_sd: tuple[float, float] = (0.0, 0.0),
    ) -> list[CloudPercept]:
        """The objects in one look's cloud (camera frame), nearest first.

        ``furniture`` lists discs ``(x, y, radius)`` and ``walls`` segments
        ``(x1, y1, x2, y2)``, in the robot frame: what the robot's map knows, whose
        points are not objects. The planes of step 3 find the walls without a
        map; the map's walls take the strips of wall that the planes leave
        between the objects in front of them (measured: without them about one
        percept in ten was a strip of wall, in setup d). ``map_sd`` is how well the
        robot knows where it is in its map (position sd in m, heading sd in rad):
        a map's point ``d`` m away may be off by ``map_sd[0] + d * map_sd[1]``, and
        the margins around the map's walls and furniture are twice that wider.
        """
        import open3d as o3d

        pts_cam, cols = self.arrays(cloud)
        # finite, and within reach: nothing beyond max_range is reported, and a far-off point
        # (a driver's junk return) would blow the voxel grid's keys up
        ok = np.all(np.isfinite(pts_cam), axis=1)
        ok[ok] = np.linalg.norm(pts_cam[ok], axis=1) < self.max_range + 2.0
        idx = np.nonzero(ok)[0]
        t = self.camera_to_robot
        pts = pts_cam[ok] @ t[:3, :3].T + t[:3, 3]
        cols = cols[ok]
        if len(pts) == 0:
            return []
        # 2. voxel grid: ids per point and the voxels' mean points (a grid this regular
        # is three numpy calls; open3d's voxel_down_sample would not say which voxel
        # each point fell in, which the labels need)
        g = np.floor(pts / VOXEL).astype(np.int64)
        g -= g.min(axis=0)
        dims = g.max(axis=0) + 1
        _, inv, counts = np.unique(
            (g[:, 0] * dims[1] + g[:, 1]) * dims[2] + g[:, 2],
            return_inverse=True,
            return_counts=True,
        )
        inv = inv.reshape(-1)
        nv = len(counts)
        vox = np.stack([np.bincount(inv, pts[:, k], nv) for k in range(3)], 1) / counts[:, None]
        keep = self._remove_planes(vox)
        # 4. the map's furniture and walls
        off = 2.0 * (map_sd[0] + map_sd[1] * np.hypot(vox[:, 0], vox[:, 1]))
        for fx, fy, fr in furniture:
            keep &= np.hypot(vox[:, 0] - fx, vox[:, 1] - fy) > fr + VOXEL + off
        if len(walls):
            spread = 2.0 * self._depth_sd(vox) + off + VOXEL
            for x1, y1, x2, y2 in walls:
                keep &= _segment_distance(vox[:, :2], (x1, y1), (x2, y2)) > spread
        live = np.nonzero(keep)[0]
        if len(live) == 0:
            return []
        # 5. clusters on the voxels that are left
        eye = self.camera_to_robot[:3, 3]
        rel = vox[live] - eye
        shrink = np.maximum(1.0, np.linalg.norm(rel, axis=1) / CLUSTER_RANGE)
        scaled = eye + rel / shrink[:, None]
        sub = o3d.t.geometry.PointCloud(o3d.core.Tensor.from_numpy(scaled.astype(np.float32)))
        lab_v = np.full(nv, -1, np.int64)
        lab_v[live] = sub.cluster_dbscan(CLUSTER_EPS, 1).numpy()
        labels = lab_v[inv]
        order = np.argsort(labels, kind="stable")
        bounds = np.searchsorted(labels[order], np.arange(int(lab_v.max()) + 2))
        out = []
        for k in range(int(lab_v.max()) + 1):
            cluster = order[bounds[k] : bounds[k + 1]]
            if len(cluster) < self.min_points:
                continue
            for members in self._split_by_colour(pts[cluster], cols[cluster]):
                members = cluster[members]
                if len(members) < self.min_points:
                    continue
                p = self._percept(pts[members], cols[members], idx[members])
                if p is not None:
                    out.append(p)
        out.sort(key=lambda p: p.range)
        return out

    def _depth_sd(self, pts: np.ndarray) -> np.ndarray:
        """The sensor's depth noise at each point (robot frame), from its distance to the camera."""
        z = np.linalg.norm(pts - self.camera_to_robot[:3, 3], axis=1)
        return np.asarray(self.depth_sd[0] + self.depth_sd[1] * z**2)

    def _remove_planes(self, vox: np.ndarray) -> np.ndarray:
        """Which voxels are not floor or wall (step 3).

        The floor is the RANSAC plane (open3d ``segment_plane``, on at most
        :data:`PLANE_SAMPLE` voxels) of the voxels within :data:`FLOOR_BAND` of
        the floor, when it is level and at the floor's height (otherwise the
        mounting's floor, ``z = 0``). Then RANSAC proposes the largest plane of
        what is left, again and again; its inliers go when it is a wall
        (vertical, larger than any object, and solid: a plane through two
        objects a metre apart spans as far but is mostly empty). A plane that
        is not is kept and left out of the next proposals.
        """
        rel = vox - self.camera_to_robot[:3, 3]
        unit = rel / np.maximum(np.linalg.norm(rel, axis=1, keepdims=True), 1e-9)
        sd = self._depth_sd(vox)

        def near(normal: np.ndarray) -> np.ndarray:
            # a point's distance to a plane errs by the depth noise along its ray, times the
            # cosine to the plane's normal (a floor far away is seen at a grazing angle)
            return np.asarray(np.maximum(PLANE_DISTANCE, 2.5 * sd * np.abs(unit @ normal)))

        # the floor: RANSAC on the voxels low enough to be floor under a mounting that is a
        # little off (a real robot's tilt is known to a degree or so, 5 cm at 3 m)
        floor = np.array([0.0, 0.0, 1.0, 0.0])
        low = np.nonzero(vox[:, 2] < FLOOR_BAND)[0]
        if len(low) >= 3:
            sample = low[:: max(1, len(low) // PLANE_SAMPLE)]
            fit = _ransac_plane(vox[sample], 0)
            if fit[2] < 0:
                fit = -fit
            if fit[2] > 0.99 and abs(fit[3] / fit[2]) < FLOOR_BAND / 2:
                floor = fit
        keep = vox @ floor[:3] + floor[3] > near(floor[:3])  # above the floor, with its noise
        tried = np.zeros(len(vox), bool)
        tallest = max(k.height for k in self.kinds)
        misses = 0
        for attempt in range(8):
            live = np.nonzero(keep & ~tried)[0]
            if len(live) < 3 * self.min_points or misses >= 2:
                break
            sample = live[:: max(1, len(live) // PLANE_SAMPLE)]
            a, b, c, d = (float(x) for x in _ransac_plane(vox[sample], attempt + 1))
            on = keep & (np.abs(vox @ np.array([a, b, c]) + d) < near(np.array([a, b, c])))
            p_in = vox[on & ~tried]
            if len(p_in) < 3:
                break
            if abs(c) < 0.2:
                along = p_in[:, :2] @ (np.array([-b, a]) / max(math.hypot(a, b), 1e-9))
                span, rise = float(np.ptp(along)), float(np.ptp(p_in[:, 2]))
                gone = False
                if span > WALL_SPAN or rise > tallest + 0.15:  # solid, or through two objects?
                    cu = np.floor((along - along.min()) / (2 * VOXEL)).astype(np.int64)
                    cv = np.floor((p_in[:, 2] - p_in[:, 2].min()) / (2 * VOXEL)).astype(np.int64)
                    cells = np.unique(cu * (int(cv.max()) + 1) + cv).size
                    gone = cells / ((int(cu.max()) + 1) * (int(cv.max()) + 1)) > 0.6
            else:
                gone = False
            if gone:
                keep &= ~on
                misses = 0
            else:
                tried |= on
                misses += 1
        return np.asarray(keep, bool)

    def _split_by_colour(self, pts: np.ndarray, cols: np.ndarray) -> list[np.ndarray]:
        """A cluster of two touching objects of two colours, as two (indices into it).

        Each point's hue is the family (:func:`_hue_families`) of the palette colour
        nearest in direction (brightness, which the shading changes, left out); the
        achromatic ones (white, gray, black: a mark, a shadow) do not count. When the
        second commonest hue has :data:`SPLIT_SHARE` of the chromatic points (and
        :attr:`min_points`), the cluster is two objects, split at the two hues'
        points; every other point goes with the part whose centroid is nearest.
        One colour, one cluster: two touching objects of one colour stay one percept.
        """
        everything = [np.arange(len(pts))]
        if len(pts) < 2 * self.min_points:
            return everything
        norm = cols / np.maximum(np.linalg.norm(cols, axis=1, keepdims=True), 1e-9)
        nearest = np.argmax(norm @ _HUE_DIRECTIONS.T, axis=1)
        chromatic = ~np.isin(nearest, _ACHROMATIC) & (np.ptp(cols, axis=1) > 0.15)
        hue = _HUE_FAMILY[nearest]
        counts = np.bincount(hue[chromatic], minlength=len(_HUE_DIRECTIONS))
        a, b = np.argsort(counts)[::-1][:2]
        need = max(self.min_points, SPLIT_SHARE * int(np.count_nonzero(chromatic)))
        if counts[b] < need:
            return everything
        centres = np.stack([pts[chromatic & (hue == h)].mean(axis=0) for h in (a, b)])
        near_b = np.linalg.norm(pts - centres[1], axis=1) < np.linalg.norm(pts - centres[0], axis=1)
        side = np.where(
            chromatic & (hue == a), False, np.where(chromatic & (hue == b), True, near_b)
        )
        return [np.nonzero(~side)[0], np.nonzero(side)[0]]

    # ----------------------------------------------------------- per cluster
    def _classify(self, height: float, width: float, rho: float) -> ObjectKind | None:
        """The kind nearest in (height, width), or ``None`` when none is within 4 sd.

        The top of an object is measured well (2 cm + 0.5 cm per m); its width less
        so, and a cut segment is narrower than the object (a third of the weight).
        """
        sd_h, sd_w = 0.02 + 0.005 * rho, 0.03 + 0.02 * rho
        best, score = None, 16.0
        for kind in self.kinds:
            lo, hi = _width_range(kind)
            dw = max(width - hi, 0.0) + max(lo - width, 0.0) / 3.0
            s = ((height - kind.height) / sd_h) ** 2 + (dw / sd_w) ** 2
            if s < score:
                best, score = kind, s
        return best

    def _percept(
        self, pts: np.ndarray, cols: np.ndarray, indices: np.ndarray
    ) -> CloudPercept | None:
        cxy = pts[:, :2].mean(axis=0)
        rho0 = float(np.hypot(*cxy))
        if rho0 > self.max_range or rho0 < 1e-6:
            return None
        view = cxy / rho0
        lateral = np.array([-view[1], view[0]])
        height = _quantile(pts[:, 2], 0.98)
        along = pts[:, :2] @ lateral
        width = _quantile(along, 0.98) - _quantile(along, 0.02) + rho0 / self.focal
        kind = self._classify(height, width, rho0)
        if kind is None:
            return None
        # colours: the mark's points are those nearer its colour than the body's
        mark = np.array(COLOR_RGB[self.mark_color])
        bright = cols.sum(axis=1)
        direction = cols / np.maximum(np.linalg.norm(cols, axis=1, keepdims=True), 1e-9)
        m_dir = mark / np.linalg.norm(mark)
        like_mark = (direction @ m_dir > 0.985) & (bright > 0.45 * mark.sum())
        body = cols[~like_mark] if np.count_nonzero(~like_mark) >= 3 else cols
        top = body[body.sum(axis=1) >= _quantile(body.sum(axis=1), 0.7)]
        mean = top.mean(axis=0)
        color = _COLOR_NAMES[int(np.argmin(np.sum((_PALETTE - mean) ** 2, axis=1)))]
        if color == self.mark_color:
            like_mark[:] = False  # a body of the mark's colour shows no mark
        n_mark = int(np.count_nonzero(like_mark))
        # position: the visible points' centroid sits ``surface_bias`` in front of the axis
        c_xy = cxy + kind.surface_bias * view
        mark_seen = False
        if n_mark >= self.mark_min_points:
            # the patch faces the camera when its normal points at it: a patch of many points
            # gives its plane; a few (a sliver at the silhouette's edge) their side of the
            # object, the angle at its axis between them and the camera
            mp = pts[like_mark]
            to_cam = self.camera_to_robot[:3, 3] - mp.mean(axis=0)
            if n_mark >= MARK_PLANE_POINTS:
                # enough points for the patch's own plane: its normal against the line of sight
                out_dir = np.linalg.svd(mp - mp.mean(axis=0), full_matrices=False)[2][-1]
                out_dir = out_dir * np.sign(out_dir @ to_cam)
            else:
                out_dir = np.append(mp[:, :2].mean(axis=0) - c_xy, 0.0)
            cos = float(out_dir @ to_cam) / max(
                float(np.linalg.norm(out_dir) * np.linalg.norm(to_cam)), 1e-12
            )
            mark_seen = cos >= self.mark_min_facing
        rho = float(np.hypot(*c_xy))
        beta = math.atan2(c_xy[1], c_xy[0])
        eye_h = self.camera_to_robot[2, 3]
        dist3 = math.hypot(rho, eye_h - kind.height / 2)
        expected = self.focal**2 * kind.projected_area / max(dist3, 1e-3) ** 2
        frac = min(1.0, len(pts) / max(expected, 1e-9))
        if frac < self.min_visible_fraction:
            return None
        sr, sl = self.position.sd(rho)
        # a cut segment's centroid is off sideways, and in range half as much (measured over
        # setup d's looks: with a quarter, the partial views' range errors were twice their sd)
        seg = kind.footprint_radius * (1.0 - frac)
        lat_m, rng_m = math.hypot(sl, seg), math.hypot(sr, 0.5 * seg)
        cov = np.diag([(lat_m / rho) ** 2, rng_m**2])
        return CloudPercept(
            kind.name,
            color,
            mark_seen,
            beta,
            rho,
            cov,
            len(pts),
            n_mark,
            frac,
            height,
            width,
            np.asarray(indices, np.int64),
        )
