"""The simulated RGB-D camera: one look as an open3d point cloud (what a depth camera gives).

:func:`capture` turns a ray-cast :class:`~sensors.camera.View` into the cloud
a structured-light or time-of-flight camera would report, in the camera frame
(x right, y down, z forward):

* **depth noise** growing with range: ``sd(z) = 0.0012 + 0.0019 (z - 0.4)^2``
  m, the axial noise Nguyen, Izadi and Lovell measured on a Kinect (3DIMPVT
  2012), along each pixel's ray;
* **dropouts at grazing angles**: no return where the surface is seen at more
  than about 80 degrees from its normal, half the returns between 70 and 80;
  none beyond the sensor's range;
* **colour**: the object's palette colour (:data:`sensors.pointcloud.COLOR_RGB`),
  shaded by the angle between the surface and the line of sight (a light at
  the camera plus ambient light), with the look's exposure and white balance
  off by a random factor and per-point sensor noise; a mark is a
  patch of its colour on the object's surface (the simulator paints it where
  the object's mark patch lies; in the cloud it is only coloured points, no
  object of its own); floor, walls and furniture have their own colours.

The cloud has no geometry ids and no names: :attr:`Frame.pixels` says which
image pixel each point came from, which only the simulator's scoring reads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from sensors.camera import View, camera_directions
from sensors.errors import InvalidWorldError
from sensors.geometry import PART_FLOOR, PART_MARK, PART_OBSTACLE, PART_WALL
from sensors.pointcloud import COLOR_RGB

__all__ = ["Frame", "RGBDNoise", "capture"]

SURFACE_RGB = {
    PART_FLOOR: (0.55, 0.50, 0.42),
    PART_WALL: (0.80, 0.78, 0.72),
    PART_OBSTACLE: (0.35, 0.25, 0.18),
}
"""The colours of the floor, the walls and the furniture."""


@dataclass(frozen=True, slots=True)
class RGBDNoise:
    """The depth camera's noise (see the module).

    Parameters
    ----------
    sd0, sd2 : float
        Axial depth noise ``sd0 + sd2 (z - 0.4)^2`` (m).
    grazing_drop, grazing_half : float
        Cosines between the surface normal and the line of sight below which
        every return (``grazing_drop``) or half of them (``grazing_half``) are lost.
    color_sd : float
        Per-channel colour noise of each point (in [0, 1] units).
    exposure_sd, white_balance_sd : float
        Per look, the image's brightness is off by a factor drawn with
        ``exposure_sd`` (auto-exposure), and each channel by one drawn with
        ``white_balance_sd`` (auto white balance under another light): what makes
        a real camera call a yellow can olive, or a white mark gray.
    ambient : float
        Share of ambient light in the shading (the rest falls off with the angle).
    max_depth : float
        Farthest return (m).
    """

    sd0: float = 0.0012
    sd2: float = 0.0019
    grazing_drop: float = 0.17
    grazing_half: float = 0.34
    color_sd: float = 0.02
    exposure_sd: float = 0.1
    white_balance_sd: float = 0.04
    ambient: float = 0.55
    max_depth: float = 8.0

    def __post_init__(self) -> None:
        for name in (
            "sd0", "sd2", "grazing_drop", "grazing_half", "color_sd", "exposure_sd",
            "white_balance_sd", "ambient",
        ):  # fmt: skip
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
                raise InvalidWorldError(f"RGBDNoise.{name} must be a finite number >= 0, got {v}")
        if not (self.grazing_drop <= self.grazing_half <= 1 and self.ambient <= 1):
            raise InvalidWorldError(
                "RGBDNoise: need grazing_drop <= grazing_half <= 1, ambient <= 1"
            )
        if not self.max_depth > 0:
            raise InvalidWorldError(f"RGBDNoise.max_depth must be > 0, got {self.max_depth}")

    @classmethod
    def perfect(cls) -> RGBDNoise:
        """No depth or colour noise, full light, no dropouts."""
        return cls(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True, eq=False)
class Frame:
    """One RGB-D look.

    Attributes
    ----------
    cloud : open3d.t.geometry.PointCloud
        Points (camera frame, float32) and colours (float32 in [0, 1]).
    pixels : ndarray of int
        For each point, its pixel's flat index in the image (scoring only).
    view : View
        The ray cast it was made from (ground truth, scoring only).
    """

    cloud: Any
    pixels: np.ndarray
    view: View


def _albedo(view: View, colors: dict[int, str], at: np.ndarray) -> np.ndarray:
    """The colour before shading of the flat pixels ``at``: objects', marks', surfaces'."""
    parts = view.parts if view.parts is not None else np.full(view.depth.shape, PART_FLOOR)
    part, obj, mark = (a.reshape(-1)[at] for a in (parts, view.objects, view.marks))
    words = [view.colors[i] if i < len(view.colors) else "gray" for i in range(len(view.names))]
    for i, word in enumerate(words):
        if word not in COLOR_RGB:
            raise InvalidWorldError(
                f"object {view.names[i]!r} has colour {word!r}, which the RGB-D camera cannot "
                f"show (palette: {', '.join(COLOR_RGB)})"
            )
    for word in colors.values():
        if word not in COLOR_RGB:
            raise InvalidWorldError(f"a mark of colour {word!r} is not in the palette")
    out = np.zeros((len(at), 3))
    for p, rgb in SURFACE_RGB.items():
        out[part == p] = rgb
    if words:  # one row per object index: its body's colour, then its mark's
        body = np.array([COLOR_RGB[w] for w in words])
        marks = np.array([COLOR_RGB[colors.get(i, "white")] for i in range(len(words))])
        on = (obj >= 0) & (part != PART_MARK)
        out[on] = body[obj[on]]
        on = mark >= 0
        out[on] = marks[mark[on]]
    return out


def capture(
    view: View,
    rng: np.random.Generator,
    noise: RGBDNoise | None = None,
    mark_colors: dict[int, str] | None = None,
) -> Frame:
    """The point cloud a depth camera reports for a ray-cast view.

    Parameters
    ----------
    view : View
        A cast with normals (:func:`sensors.camera.cast`).
    rng : numpy.random.Generator
        Draws the depth, dropout and colour noise (a fixed number per pixel with a return).
    noise : RGBDNoise, optional
        Default :class:`RGBDNoise()`.
    mark_colors : dict, optional
        The mark colour of each object index with a mark (default white).
    """
    import open3d as o3d

    n = noise or RGBDNoise()
    if view.normals is None:
        raise InvalidWorldError("capture needs a view cast with normals (sensors.camera.cast)")
    cam = view.camera
    z = view.depth.reshape(-1)
    hit = np.nonzero(np.isfinite(z) & (z < n.max_depth))[0]  # the pixels with a return
    d_cam = camera_directions(cam).reshape(-1, 3)[hit]
    ext, _ = cam.extrinsic(view.pose)
    d_world = d_cam @ ext[:3, :3]
    unit = d_world / np.linalg.norm(d_world, axis=-1, keepdims=True)
    cos = np.abs(np.sum(unit * view.normals.reshape(-1, 3)[hit], axis=-1))
    u = rng.random(len(hit))
    g = rng.standard_normal((len(hit), 4))
    light = rng.standard_normal(4)
    gain = max(0.2, 1.0 + n.exposure_sd * light[0]) * np.maximum(
        0.2, 1.0 + n.white_balance_sd * light[1:]
    )
    keep = (cos >= n.grazing_drop) & ((cos >= n.grazing_half) | (u < 0.5))
    rgb = _albedo(view, mark_colors or {}, hit) * (n.ambient + (1.0 - n.ambient) * cos)[:, None]
    rgb = np.clip(rgb * gain + n.color_sd * g[:, 1:], 0.0, 1.0)
    zh = z[hit]
    zn = zh + (n.sd0 + n.sd2 * (zh - 0.4) ** 2) * g[:, 0]
    pts = d_cam * zn[:, None]
    flat = hit[keep]
    tensor = o3d.core.Tensor.from_numpy
    cloud = o3d.t.geometry.PointCloud(tensor(np.ascontiguousarray(pts[keep], np.float32)))
    cloud.point.colors = tensor(np.ascontiguousarray(rgb[keep], np.float32))
    return Frame(cloud, flat, view)
