"""The robot's colour camera, simulated by ray casting (paper §5, Pippi's vision).

A pinhole camera on the robot casts one ray per pixel into the world's
:class:`open3d.t.geometry.RaycastingScene`. The per-pixel geometry ids give the
segmentation and the occlusion for free: an object hidden behind another gets
no pixels; a mark (its own thin mesh) shows only where it faces the camera and
nothing is in front of it.

:func:`cast` returns a :class:`View` (the raw image), :func:`detect` turns a
view into :class:`Detection` values with the configured noise
(:class:`~sensors.noise.SensorNoise`): missed detections, shape and colour
confusion (worse when partly occluded), the mark seen or not (and false marks),
and a floor position estimated from the visible points, corrected for the
surface bias (the mean of a cylinder's visible points lies ``(π/4)·r`` in front
of its axis) and perturbed by range and bearing noise that grows with range.
Positions are expressed in the world frame through the robot's *believed*
pose, so a self-localization error shifts every percept.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from sensors.errors import EmptyViewError, InvalidWorldError
from sensors.geometry import cast as cast_rays
from sensors.noise import SensorNoise
from sensors.objects import get_kind

if TYPE_CHECKING:
    from sensors.world import World

DEFAULT_SHAPES = ("ball", "box", "cup", "garbage-can", "gas-bottle")
"""The shapes a confused classifier may report (plus the kinds present in the world)."""

__all__ = [
    "COLOR_NEIGHBOURS",
    "DEFAULT_SHAPES",
    "CameraModel",
    "Detection",
    "View",
    "cast",
    "detect",
    "world_estimate",
]

Pose = tuple[float, float, float]

COLOR_NEIGHBOURS = {
    "green": "olive",
    "olive": "green",
    "red": "orange",
    "orange": "red",
    "blue": "cyan",
    "cyan": "blue",
    "white": "gray",
    "gray": "white",
    "yellow": "orange",
    "black": "gray",
    "brown": "orange",
    "purple": "blue",
}
"""The colour a confused colour classifier reports instead (others: ``gray``)."""


@dataclass(frozen=True, slots=True)
class CameraModel:
    """A pinhole camera mounted on the robot.

    Parameters
    ----------
    width, height : int
        Image size in pixels (Pippi's frame grabber: 160 x 120 is the default).
    hfov_deg : float
        Horizontal field of view (degrees).
    mount_height : float
        Height of the optical centre above the floor (m).
    tilt : float
        Downward tilt of the optical axis (rad).
    """

    width: int = 160
    height: int = 120
    hfov_deg: float = 60.0
    mount_height: float = 0.6
    tilt: float = 0.3

    def __post_init__(self) -> None:
        if not (isinstance(self.width, int) and isinstance(self.height, int)):
            raise InvalidWorldError("camera width and height must be integers")
        if self.width < 8 or self.height < 8:
            raise InvalidWorldError(f"camera image {self.width}x{self.height} is too small")
        if not 1.0 < self.hfov_deg < 170.0:
            raise InvalidWorldError(f"camera hfov_deg {self.hfov_deg} not in (1, 170)")
        if not self.mount_height > 0 or not -1.5 < self.tilt < 1.5:
            raise InvalidWorldError("camera mount_height must be > 0 and tilt in (-1.5, 1.5) rad")

    @property
    def focal(self) -> float:
        """Focal length in pixels."""
        return self.width / (2.0 * math.tan(math.radians(self.hfov_deg) / 2.0))

    def intrinsic(self) -> np.ndarray:
        """The 3 x 3 intrinsic matrix ``K``."""
        f = self.focal
        return np.array([[f, 0.0, self.width / 2], [0.0, f, self.height / 2], [0.0, 0.0, 1.0]])

    def extrinsic(self, pose: Pose) -> tuple[np.ndarray, np.ndarray]:
        """World-to-camera 4 x 4 matrix and the eye position for a robot pose (x, y, theta).

        open3d's camera frame: x right, y down, z forward.
        """
        x, y, th = pose
        fwd = np.array(
            [
                math.cos(th) * math.cos(self.tilt),
                math.sin(th) * math.cos(self.tilt),
                -math.sin(self.tilt),
            ]
        )
        right = np.array([math.sin(th), -math.cos(th), 0.0])
        down = np.cross(fwd, right)
        r_wc = np.stack([right, down, fwd], axis=1)
        eye = np.array([x, y, self.mount_height])
        ext = np.eye(4)
        ext[:3, :3] = r_wc.T
        ext[:3, 3] = -r_wc.T @ eye
        return ext, eye

    def rays(self, pose: Pose) -> np.ndarray:
        """One ray per pixel, shape (height, width, 6): origin then direction (z_cam = 1).

        The rays of open3d's ``RaycastingScene.create_rays_pinhole(intrinsic(),
        extrinsic(pose)[0], width, height)``, computed in float64 (a test checks the two).
        """
        # Not that call itself: it rounds to float32 on its own (up to 1.9e-7 relative,
        # 87% of the rays differ in their last bits from these cast to float32), which moved
        # percepts by up to 40 um and changed 1 trial of 300 in `reproduce --trials 5
        # --perception both` (b3/0003/probabilistic: 12 actions instead of 9, still
        # correct), so Table 1 would no longer be the committed one; to save 0.12 ms a frame.
        ext, eye = self.extrinsic(pose)
        d_world = camera_directions(self) @ ext[:3, :3]  # R_wc @ d == d @ R_wc.T
        o = np.broadcast_to(eye, d_world.shape)
        return np.concatenate([o, d_world], axis=-1)

    def project(self, pose: Pose, point: np.ndarray) -> tuple[float, float, float]:
        """Pixel coordinates (u, v) and depth of a world point."""
        ext, _ = self.extrinsic(pose)
        pc = ext[:3, :3] @ np.asarray(point, float) + ext[:3, 3]
        uvw = self.intrinsic() @ pc
        if pc[2] <= 1e-9:
            return (math.nan, math.nan, float(pc[2]))
        return (float(uvw[0] / uvw[2]), float(uvw[1] / uvw[2]), float(pc[2]))


@functools.lru_cache(maxsize=16)
def camera_directions(cam: CameraModel) -> np.ndarray:
    """Per-pixel ray directions in the camera frame (x right, y down, z = 1), cached."""
    u, v = np.meshgrid(np.arange(cam.width) + 0.5, np.arange(cam.height) + 0.5)
    f = cam.focal
    d = np.stack([(u - cam.width / 2) / f, (v - cam.height / 2) / f, np.ones_like(u)], axis=-1)
    d.flags.writeable = False
    return d


@dataclass(frozen=True, eq=False)
class View:
    """One camera image as ray casting produced it (ground truth, before noise).

    Attributes
    ----------
    geometry_ids : ndarray of int, shape (h, w)
        The scene's geometry id per pixel, ``-1`` where a ray hit nothing.
    objects : ndarray of int, shape (h, w)
        Index (in ``names``) of the object seen in each pixel (its body or its
        mark), ``-1`` for floor, walls, obstacles and misses.
    marks : ndarray of int, shape (h, w)
        Index of the object whose mark is seen in each pixel, ``-1`` elsewhere.
    depth : ndarray of float, shape (h, w)
        z-depth along the optical axis (``inf`` on a miss).
    points : ndarray of float, shape (h, w, 3)
        World points hit (``nan`` on a miss).
    pose : tuple of float
        The true robot pose the image was taken from.
    names : tuple of str
        Object names by scene index (at the time of the cast).
    colors : tuple of str
        True colour words by scene index (for pictures).
    parts : ndarray of int, shape (h, w)
        What each pixel hit: 0 object body, 1 mark, 2 floor (or nothing), 3 wall,
        4 obstacle (see :mod:`sensors.geometry`).
    normals : ndarray of float, shape (h, w, 3), optional
        The world-frame normal of the surface each pixel hit (zero on a miss).
    """

    geometry_ids: np.ndarray
    objects: np.ndarray
    marks: np.ndarray
    depth: np.ndarray
    points: np.ndarray
    pose: Pose
    camera: CameraModel
    names: tuple[str, ...]
    colors: tuple[str, ...] = ()
    parts: np.ndarray | None = None
    normals: np.ndarray | None = None

    def pixels(self) -> np.ndarray:
        """Pixel count per object index (body and mark together)."""
        ok = self.objects >= 0
        return np.bincount(self.objects[ok], minlength=len(self.names))

    def mark_pixels(self) -> np.ndarray:
        """Mark pixel count per object index."""
        ok = self.marks >= 0
        return np.bincount(self.marks[ok], minlength=len(self.names))


def cast(world: World, pose: Pose, camera: CameraModel | None = None) -> View:
    """Cast the camera's rays from a (true) robot pose.

    Raises
    ------
    EmptyViewError
        No ray hit any geometry (the camera looks at nothing: outside the
        world, or tilted into the sky of a world without walls).
    """
    cam = camera or CameraModel()
    geo = world.scene()
    rays = cam.rays(pose)
    ids, t, normals = cast_rays(geo, rays)
    if not np.any(ids >= 0):
        raise EmptyViewError(
            f"the camera at pose ({pose[0]:.2f}, {pose[1]:.2f}, {pose[2]:.2f}) sees no geometry "
            "at all: is the pose inside a room and the camera pointed at the floor or the walls?"
        )
    pts = rays[..., :3] + rays[..., 3:] * np.where(np.isfinite(t), t, np.nan)[..., None]
    return View(
        ids,
        geo.object_of[ids],
        geo.mark_of[ids],
        t,
        pts,
        (float(pose[0]), float(pose[1]), float(pose[2])),
        cam,
        tuple(o.name for o in world.objects),
        tuple(o.color for o in world.objects),
        geo.part[ids],
        normals,
    )


@dataclass(frozen=True, eq=False)
class Detection:
    """One object the camera detected, with the noise applied.

    Attributes
    ----------
    name : str
        Ground-truth object name (hidden from the anchoring layer).
    pixels, mark_pixels : int
        Segment size and visible-mark pixels in the image.
    visible_fraction : float
        Pixels over the unoccluded silhouette's expected pixels (approximate).
    shape, color : str
        The reported classes (possibly confused).
    mark_seen : bool
        Whether a mark was reported (true detection or a false mark).
    range, bearing : float
        Measured range (m) and bearing relative to the robot's heading (rad).
    position : ndarray, shape (2,)
        Estimated floor position in the world frame, from the believed pose.
    covariance : ndarray, shape (2, 2)
        The sensor model's covariance of ``position`` (range and bearing noise,
        plus the self-localization variance).
    bearing_range_covariance : ndarray, shape (2, 2), optional
        The covariance of ``(bearing, range)`` alone, in the robot frame: the
        measurement a detector reports before any pose enters. The range and
        bearing noise of ``covariance`` (same 1 cm floors) plus the
        segmentation error of a partly visible object (about its radius times
        the hidden fraction, sideways), which ``covariance`` leaves out.
    """

    name: str
    pixels: int
    mark_pixels: int
    visible_fraction: float
    shape: str
    color: str
    mark_seen: bool
    range: float
    bearing: float
    position: np.ndarray
    covariance: np.ndarray
    bearing_range_covariance: np.ndarray | None = None


def world_estimate(
    believed: Pose, rho: float, beta: float, sd_range: float, sd_lateral: float, loc_var: float
) -> tuple[np.ndarray, np.ndarray]:
    """A measured range and bearing as a floor position in the world, through the believed pose.

    The covariance is the range and lateral noise turned to the world frame plus
    the self-localization variance ``loc_var`` on each axis (symmetric).
    """
    phi = believed[2] + beta
    pos = np.array([believed[0] + rho * math.cos(phi), believed[1] + rho * math.sin(phi)])
    rot = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    cov = rot @ np.diag([sd_range**2, sd_lateral**2]) @ rot.T + loc_var * np.eye(2)
    return pos, 0.5 * (cov + cov.T)


def mark_geometrically_visible(world: World, view: View, index: int, noise: SensorNoise) -> bool:
    """Whether object ``index``'s mark faces the camera and covers enough pixels in ``view``."""
    obj = world.object(view.names[index])
    c, d = obj.mark_center(), obj.mark_direction()
    if c is None or d is None:
        return False
    _, eye = view.camera.extrinsic(view.pose)
    v = eye - c
    facing = float(np.dot(v / np.linalg.norm(v), [math.cos(d), math.sin(d), 0.0]))
    return (
        facing >= noise.mark_min_facing and int(view.mark_pixels()[index]) >= noise.mark_min_pixels
    )


def detect(
    world: World,
    view: View,
    noise: SensorNoise,
    rng: np.random.Generator,
    believed_pose: Pose | None = None,
) -> list[Detection]:
    """Turn a cast view into detections, drawing all noise from ``rng``.

    Every candidate object (enough pixels, within range) consumes the same
    number of random draws whatever happens to it, so changing one noise
    parameter does not reshuffle the draws of the others.
    """
    cam = view.camera
    pose = view.pose
    bel = pose if believed_pose is None else believed_pose
    pix = view.pixels()
    mpix = view.mark_pixels()
    ok = view.objects >= 0
    idx = view.objects[ok]
    pts = view.points[ok]
    n = len(view.names)
    cen = np.stack(
        [np.bincount(idx, weights=pts[:, k], minlength=n) for k in range(3)], axis=1
    ).astype(np.float64)
    cen /= np.maximum(pix, 1)[:, None]
    _, eye = cam.extrinsic(pose)
    f2 = cam.focal**2
    shapes = sorted(set(DEFAULT_SHAPES) | {o.kind.name for o in world.objects})
    loc_var = noise.localization_sd**2
    out: list[Detection] = []
    for i in np.nonzero(pix >= max(noise.min_pixels, 1))[0]:
        obj = world.object(view.names[int(i)])
        u = rng.random(5)
        z = rng.standard_normal(2)
        dist3 = float(np.linalg.norm(obj.center - eye))
        expected = f2 * obj.kind.projected_area / max(dist3, 1e-3) ** 2
        frac = min(1.0, float(pix[i]) / max(expected, 1e-9))
        c_xy = cen[i, :2]
        to = c_xy - eye[:2]
        rho0 = float(np.linalg.norm(to))
        if frac < noise.min_visible_fraction or rho0 > noise.max_range or u[0] < noise.miss_rate:
            continue
        extra = noise.occluded_confusion if frac < noise.partial_fraction else 0.0
        shape = obj.kind.name
        if u[1] < min(1.0, noise.shape_confusion + extra):
            others = [s for s in shapes if s != shape] or [shape]
            shape = others[int(u[2] * len(others)) % len(others)]
        color = obj.color
        if u[3] < min(1.0, noise.color_confusion + extra):
            color = COLOR_NEIGHBOURS.get(color, "gray")
        if mark_geometrically_visible(world, view, int(i), noise):
            mark_seen = bool(u[4] < noise.mark_detect_prob)
        else:
            mark_seen = bool(u[4] < noise.false_mark_rate)
        # surface-bias correction with the *perceived* kind's size
        bias = get_kind(shape).surface_bias
        c_xy = c_xy + bias * to / max(rho0, 1e-9)
        rel = c_xy - eye[:2]
        rho = float(np.linalg.norm(rel))
        beta = math.atan2(rel[1], rel[0]) - pose[2]
        sd_r = noise.position_sd + noise.position_sd_per_m * rho
        rho_m = max(rho + sd_r * z[0], 0.0)
        beta_m = beta + noise.bearing_sd * z[1]
        sr, sl = max(sd_r, 0.01), max(rho * noise.bearing_sd, 0.01)
        pos, cov = world_estimate(bel, rho_m, beta_m, sr, sl, loc_var)
        # The measurement's covariance adds the segmentation error: the centroid of a
        # partly visible object (occluded, cut by the image border) is off by up to its
        # radius, mostly sideways, and the detector knows that its segment is cut
        # (measured here: lateral rms ~ radius * (1 - visible fraction), range rms a
        # quarter of it). The world-frame ``cov`` above stays as it was.
        seg = get_kind(shape).footprint_radius * (1.0 - frac)
        lat_m, rng_m = math.hypot(sl, seg), math.hypot(sr, 0.25 * seg)
        br_cov = np.diag([(lat_m / max(rho, 1e-9)) ** 2, rng_m**2])  # rho > 0: outside the robot
        out.append(
            Detection(
                obj.name,
                int(pix[i]),
                int(mpix[i]),
                frac,
                shape,
                color,
                mark_seen,
                rho_m,
                math.remainder(beta_m, 2 * math.pi),
                pos,
                cov,
                br_cov,
            )
        )
    return out
