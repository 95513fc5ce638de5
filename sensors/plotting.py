"""Pictures of the simulated world: a top-down map and the camera's view.

Both functions take an optional matplotlib ``ax`` and return it (they never
call ``plt.show()``). matplotlib is imported inside them, so importing
:mod:`sensors` does not pull it in.

* :func:`plot_map` draws the rooms, obstacles, objects in their colours
  (marks as a thick black-edged stroke on the marked side), the places with
  their headings, the robot's path, its true and believed pose and the
  camera's field of view.
* :func:`plot_view` draws one camera image as ray casting saw it: each pixel
  coloured by the object it hit (shaded by depth), the floor and walls in
  neutral tones, mark pixels highlighted in magenta, and one labelled box per
  detection (with the percept id when a robot is given).
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from sensors.camera import CameraModel, Detection, View
from sensors.geometry import PART_FLOOR, PART_OBSTACLE, PART_WALL
from sensors.objects import COLORS
from sensors.world import World

if TYPE_CHECKING:
    from sensors.robot import SimulatedRobot

__all__ = ["plot_map", "plot_view", "view_image"]


def _rgb(name: str) -> tuple[float, float, float]:
    return COLORS.get(name, COLORS["gray"])


def _axes(ax: Any, figsize: tuple[float, float]) -> Any:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(figsize=figsize)
    return ax


def plot_map(
    world: World,
    robot: SimulatedRobot | None = None,
    ax: Any = None,
    *,
    fov: bool = True,
    fov_range: float | None = None,
    camera: CameraModel | None = None,
    title: str | None = None,
) -> Any:
    """Top-down map of the world (and of the robot, when given).

    Parameters
    ----------
    world : World
        The world to draw.
    robot : SimulatedRobot, optional
        Adds the robot's path (true poses), its true pose (filled) and believed
        pose (hollow), the camera's field of view, and the percept ids of the
        objects it has seen.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure when omitted.
    fov : bool
        Whether to draw the field-of-view wedge.
    fov_range : float, optional
        Length of the wedge (m); by default the camera's reach in the room (the
        wedge is clipped to the room the robot is in).
    camera : CameraModel, optional
        The camera (default: the robot's, or :class:`CameraModel()`).
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib.axes.Axes
    """
    from matplotlib.patches import Circle, Polygon, Rectangle, Wedge

    ax = _axes(ax, (7.0, 6.0))
    for r in world.rooms:
        ax.add_patch(
            Rectangle(
                (r.xmin, r.ymin),
                r.xmax - r.xmin,
                r.ymax - r.ymin,
                fill=True,
                facecolor=(0.96, 0.95, 0.92),
                edgecolor="black",
                lw=2,
                zorder=0,
            )
        )
        ax.text(r.xmin + 0.08, r.ymax - 0.08, r.name, ha="left", va="top", fontsize=8, color="0.4")
    for ob in world.obstacles:
        ax.add_patch(
            _rect_patch(
                ob.x, ob.y, ob.size[0], ob.size[1], ob.yaw, _rgb(ob.color), Polygon, zorder=1
            )
        )
    seen = {} if robot is None else {v: k for k, v in robot.percept_ids.items()}
    for o in world.objects:
        k = o.kind
        face = _rgb(o.color)
        if k.primitive == "box":
            ax.add_patch(
                _rect_patch(o.x, o.y, k.size[0], k.size[1], o.yaw, face, Polygon, zorder=3)
            )
        else:
            ax.add_patch(
                Circle((o.x, o.y), k.radius, facecolor=face, edgecolor="black", lw=0.8, zorder=3)
            )
        d = o.mark_direction()
        if d is not None and o.mark is not None:
            w, _ = o.mark_size()
            c = o.surface_point(d)[:2] + 0.01 * np.array([math.cos(d), math.sin(d)])
            t = np.array([-math.sin(d), math.cos(d)]) * w / 2
            for lw, col in ((6.0, "black"), (3.5, _rgb(o.mark.color))):
                ax.plot(
                    [c[0] - t[0], c[0] + t[0]],
                    [c[1] - t[1], c[1] + t[1]],
                    color=col,
                    lw=lw,
                    solid_capstyle="butt",
                    zorder=4,
                )
        label = o.name + (f" [{seen[o.name]}]" if o.name in seen else "")
        if o.odor:
            label += f"\n({o.odor})"
        if k.footprint_radius < 0.15:  # small things: label to the right
            ax.text(
                o.x + k.footprint_radius + 0.05,
                o.y,
                label,
                ha="left",
                va="center",
                fontsize=6.5,
                zorder=6,
            )
        else:
            ax.text(
                o.x,
                o.y - k.footprint_radius - 0.06,
                label,
                ha="center",
                va="top",
                fontsize=6.5,
                zorder=6,
            )
    for name in world.places:
        x, y, th = world.place_pose(name)
        ax.plot(x, y, marker="s", ms=5, color="tab:blue", zorder=5)
        ax.annotate(
            "",
            xy=(x + 0.25 * math.cos(th), y + 0.25 * math.sin(th)),
            xytext=(x, y),
            arrowprops={"arrowstyle": "->", "color": "tab:blue", "lw": 1},
            zorder=5,
        )
        ax.text(x + 0.06, y + 0.06, name, color="tab:blue", fontsize=7, zorder=6)
    if robot is not None:
        cam = camera or robot.config.camera
        pts = np.array([p[:2] for p in robot.path])
        if len(pts) > 1:
            ax.plot(
                pts[:, 0],
                pts[:, 1],
                "--",
                color="tab:purple",
                lw=1.2,
                zorder=2,
                label="path (true)",
            )
        x, y, th = robot.true_pose()
        if fov:
            half = math.degrees(math.radians(cam.hfov_deg) / 2)
            room = world.room_of(np.array([x, y]))
            reach = fov_range
            if reach is None:
                reach = (
                    8.0
                    if room is None
                    else math.hypot(room.xmax - room.xmin, room.ymax - room.ymin)
                )
            wedge = Wedge(
                (x, y),
                reach,
                math.degrees(th) - half,
                math.degrees(th) + half,
                facecolor=(1.0, 0.85, 0.2, 0.18),
                edgecolor=(0.8, 0.6, 0.0, 0.6),
                zorder=1,
            )
            ax.add_patch(wedge)
            if room is not None and fov_range is None:
                clip = Rectangle(
                    (room.xmin, room.ymin),
                    room.xmax - room.xmin,
                    room.ymax - room.ymin,
                    transform=ax.transData,
                )
                wedge.set_clip_path(clip)
        ax.add_patch(
            Circle(
                (x, y),
                world.robot_radius,
                facecolor="tab:purple",
                alpha=0.55,
                zorder=5,
                label="robot (true)",
            )
        )
        bx, by, _ = robot.believed_pose()
        ax.add_patch(
            Circle(
                (bx, by),
                world.robot_radius,
                fill=False,
                edgecolor="tab:purple",
                ls=":",
                lw=1.2,
                zorder=5,
                label="robot (believed)",
            )
        )
        ax.plot(
            [x, x + 0.3 * math.cos(th)],
            [y, y + 0.3 * math.sin(th)],
            color="black",
            lw=1.5,
            zorder=6,
        )
        ax.legend(loc="lower right", fontsize=7, framealpha=0.8)
    xs = [r.xmin for r in world.rooms] + [r.xmax for r in world.rooms]
    ys = [r.ymin for r in world.rooms] + [r.ymax for r in world.rooms]
    ax.set_xlim(min(xs) - 0.3, max(xs) + 0.3)
    ax.set_ylim(min(ys) - 0.3, max(ys) + 0.3)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if title:
        ax.set_title(textwrap.fill(title, 70), fontsize=9)
    return ax


def _rect_patch(
    x: float, y: float, lx: float, ly: float, yaw: float, face: Any, polygon: Any, zorder: int
) -> Any:
    c, s = math.cos(yaw), math.sin(yaw)
    corners = np.array([[-lx / 2, -ly / 2], [lx / 2, -ly / 2], [lx / 2, ly / 2], [-lx / 2, ly / 2]])
    rot = corners @ np.array([[c, s], [-s, c]]) + np.array([x, y])
    return polygon(rot, closed=True, facecolor=face, edgecolor="black", lw=0.8, zorder=zorder)


def view_image(view: View, color_by: str = "color", edges: bool = True) -> np.ndarray:
    """The RGB image (h, w, 3) of a view, shaded by depth, marks in magenta.

    ``color_by="color"`` paints each object in its true colour, ``"object"``
    gives each object its own colour (a segmentation picture); ``edges`` draws
    the segment boundaries in black.
    """
    if color_by not in ("color", "object"):
        raise ValueError(f"color_by must be 'color' or 'object', got {color_by!r}")
    h, w = view.objects.shape
    img = np.ones((h, w, 3))
    hit = view.geometry_ids >= 0
    if view.parts is not None:
        img[hit & (view.parts == PART_FLOOR)] = (0.82, 0.82, 0.78)
        img[hit & (view.parts == PART_WALL)] = (0.93, 0.88, 0.76)
        img[hit & (view.parts == PART_OBSTACLE)] = (0.6, 0.6, 0.62)
    else:
        img[hit] = (0.82, 0.82, 0.78)
    colors = view.colors or ("gray",) * len(view.names)
    for i in range(len(view.names)):
        m = view.objects == i
        if m.any():
            img[m] = _rgb(colors[i]) if color_by == "color" else _DISTINCT[i % len(_DISTINCT)]
    depth = np.where(np.isfinite(view.depth), view.depth, np.nan)
    if np.isfinite(depth).any():
        dmax = float(np.nanmax(depth))
        shade = 1.0 - 0.35 * np.nan_to_num(depth / max(dmax, 1e-9), nan=0.0)
        img *= shade[..., None]
    img[view.marks >= 0] = (1.0, 0.0, 1.0)
    if edges:
        o = view.objects
        edge = np.zeros_like(o, dtype=bool)
        edge[:, 1:] |= (o[:, 1:] != o[:, :-1]) & ((o[:, 1:] >= 0) | (o[:, :-1] >= 0))
        edge[1:, :] |= (o[1:, :] != o[:-1, :]) & ((o[1:, :] >= 0) | (o[:-1, :] >= 0))
        img[edge] = 0.05
    return np.clip(img, 0.0, 1.0)


_DISTINCT = (
    (0.12, 0.47, 0.71),
    (1.0, 0.5, 0.05),
    (0.17, 0.63, 0.17),
    (0.84, 0.15, 0.16),
    (0.58, 0.4, 0.74),
    (0.55, 0.34, 0.29),
    (0.89, 0.47, 0.76),
    (0.5, 0.5, 0.5),
    (0.74, 0.74, 0.13),
    (0.09, 0.75, 0.81),
)


def plot_view(
    view: View,
    ax: Any = None,
    *,
    detections: Sequence[Detection] = (),
    robot: SimulatedRobot | None = None,
    title: str | None = None,
    color_by: str = "color",
) -> Any:
    """The camera's view: segmentation coloured by object, marks in magenta.

    Parameters
    ----------
    view : View
        A cast (``robot.last_view`` after a look, or :func:`sensors.camera.cast`);
        it carries the colours and parts of the scene at the time of the cast.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure when omitted.
    detections : sequence of Detection, optional
        Drawn as labelled boxes (shape, colour, ``mark`` when seen); default
        ``robot.last_detections`` when ``robot`` is given.
    robot : SimulatedRobot, optional
        Labels the boxes with percept ids.
    title : str, optional
        Axes title.
    color_by : {"color", "object"}
        Paint objects in their true colours (segments outlined in black) or
        each in its own colour.

    Returns
    -------
    matplotlib.axes.Axes
    """
    from matplotlib.patches import Rectangle

    ax = _axes(ax, (6.4, 4.8))
    ax.imshow(view_image(view, color_by), interpolation="nearest")
    dets = list(detections) if detections else (list(robot.last_detections) if robot else [])
    index = {n: i for i, n in enumerate(view.names)}
    for d in dets:
        i = index.get(d.name)
        if i is None:
            continue
        vs, us = np.nonzero(view.objects == i)
        if vs.size == 0:
            continue
        u0, u1, v0, v1 = us.min() - 0.5, us.max() + 0.5, vs.min() - 0.5, vs.max() + 0.5
        ax.add_patch(Rectangle((u0, v0), u1 - u0, v1 - v0, fill=False, edgecolor="black", lw=1.0))
        pid = robot.percept_id(d.name) if robot is not None else None
        label = f"{pid + ': ' if pid else ''}{d.color} {d.shape}{' +mark' if d.mark_seen else ''}"
        ax.text(
            u0,
            v0 - 1,
            label,
            fontsize=6.5,
            va="bottom",
            ha="left",
            bbox={"facecolor": "white", "alpha": 0.75, "pad": 1, "lw": 0},
        )
    x, y, th = view.pose
    ax.set_title(
        title or f"camera view from ({x:.2f}, {y:.2f}, {math.degrees(th):.0f}°)", fontsize=9
    )
    ax.set_xticks([])
    ax.set_yticks([])
    return ax
