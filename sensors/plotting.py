"""Pictures of the simulated world: a top-down map, the camera's view, one look's cloud.

The functions take an optional matplotlib ``ax`` and return it (they never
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
* :func:`plot_cloud` draws one RGB-D look (:class:`sensors.rgbd.Frame`) in the
  robot frame, from above or from the side: the points the pipeline set aside
  (floor, walls, furniture, clusters like no object) in light gray, each
  cluster that became a percept in its points' colours with an outline of its
  own, and each :class:`~sensors.pointcloud.CloudPercept`'s axis position,
  label and 2-sigma position ellipse.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from sensors.camera import CameraModel, Detection, View
from sensors.errors import InvalidWorldError
from sensors.geometry import PART_FLOOR, PART_OBSTACLE, PART_WALL
from sensors.objects import COLORS
from sensors.pointcloud import CloudPercept, CloudPerception, robot_from_camera
from sensors.world import World

if TYPE_CHECKING:
    from sensors.rgbd import Frame
    from sensors.robot import SimulatedRobot

__all__ = ["percept_xy", "plot_cloud", "plot_map", "plot_view", "view_image"]


def _rgb(name: str) -> tuple[float, float, float]:
    return COLORS.get(name, COLORS["gray"])


def _axes(ax: Any, figsize: tuple[float, float]) -> Any:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(figsize=figsize, layout="constrained")  # room for legends outside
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
    declutter: bool = True,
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
    declutter : bool
        Move the names of objects and places off each other and off the
        objects (adjustText), with a thin line to what a moved name names.
        This reads the figure's layout as it is when called: draw the map
        last in a figure of several panels; ``False`` leaves every name beside
        its thing.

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
    labels: list[Any] = []  # the names of objects and places, moved apart at the end
    anchors: list[tuple[float, float]] = []  # what each names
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
        fr = k.footprint_radius
        small = fr < 0.15  # small things: label to the right, others below
        at = (o.x + fr + 0.05, o.y) if small else (o.x, o.y - fr - 0.06)
        labels.append(
            ax.text(*at, label, ha="left" if small else "center",
                    va="center" if small else "top", fontsize=6.5, zorder=6)
        )  # fmt: skip
        anchors.append((o.x, o.y))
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
        labels.append(ax.text(x + 0.06, y + 0.06, name, color="tab:blue", fontsize=7, zorder=6))
        anchors.append((x, y))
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
        ax.legend(  # below the axes: never over the map
            loc="upper center", bbox_to_anchor=(0.5, -0.1), ncols=3, fontsize=7, frameon=False
        )
    xs = [r.xmin for r in world.rooms] + [r.xmax for r in world.rooms]
    ys = [r.ymin for r in world.rooms] + [r.ymax for r in world.rooms]
    ax.set_xlim(min(xs) - 0.3, max(xs) + 0.3)
    ax.set_ylim(min(ys) - 0.3, max(ys) + 0.3)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if title:
        ax.set_title(textwrap.fill(title, 70), fontsize=9)
    if declutter:
        _declutter(ax, labels, anchors)
    return ax


def _declutter(ax: Any, labels: list[Any], anchors: list[tuple[float, float]]) -> None:
    """Move labels off each other and off the things drawn (adjustText), a line to what each names.

    Deterministic (adjustText seeds its own shifts; a fixed number of rounds,
    not a time limit). Run once the figure's size is known: the layout is in
    display coordinates.
    """
    from adjustText import adjust_text

    if not labels:
        return
    # objects and the robot (not rooms and furniture), and the places' heading arrows, as
    # boxes in data coordinates (adjustText reads an artist without get_bbox, a Circle or
    # a Text, in display coordinates and then transforms it again)
    ax.figure.draw_without_rendering()  # the final layout (a constrained one included)
    renderer = ax.figure.canvas.get_renderer()
    to_data = ax.transData.inverted()
    things = [p for p in ax.patches if p.get_zorder() >= 3]
    things += [t for t in ax.texts if not t.get_text()]
    boxes = [a.get_window_extent(renderer).transformed(to_data) for a in things]
    xs, ys = zip(*anchors, strict=True)
    adjust_text(
        labels, x=list(xs), y=list(ys), objects=boxes or None, ax=ax, iter_lim=250,
        expand=(1.15, 1.3), force_static=(0.3, 0.5), ensure_inside_axes=True, min_arrow_len=8,
        arrowprops={"arrowstyle": "-", "color": "0.45", "lw": 0.5},
    )  # fmt: skip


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
    h, w = view.objects.shape
    labels = []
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
        # above the box, or below it at the image's top; from the box's edge nearer the middle
        left = (u0 + u1) / 2 < w / 2
        top = v0 > 0.08 * h
        labels.append(
            ax.text(u0 if left else u1, v0 - 1 if top else v1 + 1, label, fontsize=6.5,
                    va="bottom" if top else "top", ha="left" if left else "right",
                    bbox={"facecolor": "white", "alpha": 0.75, "pad": 1, "lw": 0})
        )  # fmt: skip
    if len(labels) > 1:  # side by side boxes: their labels apart, inside the image
        from adjustText import adjust_text

        adjust_text(labels, ax=ax, avoid_self=False, iter_lim=200, ensure_inside_axes=True)
    x, y, th = view.pose
    ax.set_title(
        title or f"camera view from ({x:.2f}, {y:.2f}, {math.degrees(th):.0f}°)", fontsize=9
    )
    ax.set_xticks([])
    ax.set_yticks([])
    return ax


def percept_xy(percept: CloudPercept) -> tuple[np.ndarray, np.ndarray]:
    """A cloud percept's axis position in the robot frame and its covariance.

    The position is ``(r cos b, r sin b)`` from the percept's bearing ``b`` and
    range ``r``; its covariance is ``J C J^T``, ``C`` the percept's covariance of
    ``(bearing, range)`` and ``J = [[-r sin b, cos b], [r cos b, sin b]]`` the
    Jacobian of the position with respect to ``(bearing, range)``.

    Parameters
    ----------
    percept : CloudPercept
        One of :attr:`SimulatedRobot.last_cloud_percepts` (or of
        :meth:`CloudPerception.percepts`).

    Returns
    -------
    xy : ndarray, shape (2,)
        Metres, x forward and y left of the robot.
    cov : ndarray, shape (2, 2)
        Of ``xy`` (m^2).
    """
    b, r = float(percept.bearing), float(percept.range)
    c = np.asarray(percept.covariance, float)
    if not (math.isfinite(b) and math.isfinite(r) and r >= 0):
        raise InvalidWorldError(
            f"percept {percept.shape!r}: bearing and range must be finite, range >= 0 "
            f"(got {b}, {r})"
        )
    if c.shape != (2, 2) or not np.all(np.isfinite(c)):
        raise InvalidWorldError(
            f"percept {percept.shape!r}: the covariance of (bearing, range) must be a finite "
            f"2 x 2 matrix, got shape {c.shape}"
        )
    cb, sb = math.cos(b), math.sin(b)
    jac = np.array([[-r * sb, cb], [r * cb, sb]])
    return np.array([r * cb, r * sb]), jac @ c @ jac.T


def _ellipse(centre: np.ndarray, cov: np.ndarray, k: float = 2.0, n: int = 72) -> np.ndarray:
    """Points (n, 2) of the ``k``-sigma ellipse of a 2-D covariance around ``centre``."""
    w, v = np.linalg.eigh((cov + cov.T) / 2.0)
    t = np.linspace(0.0, 2.0 * math.pi, n)
    unit = np.stack([np.cos(t), np.sin(t)])
    return np.asarray(centre + (k * (v * np.sqrt(np.clip(w, 0.0, None))) @ unit).T)


def _hull(pts: np.ndarray) -> np.ndarray:
    """The convex hull (closed, counter-clockwise) of 2-D points, by Andrew's monotone chain."""
    p = np.unique(np.round(pts, 4), axis=0)  # sorted by x, then y
    if len(p) < 3:
        return p

    def half(seq: np.ndarray) -> list[np.ndarray]:
        out: list[np.ndarray] = []
        for q in seq:
            while len(out) >= 2:
                (ax_, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax_) * (q[1] - ay) - (by - ay) * (q[0] - ax_) > 0:
                    break
                out.pop()
            out.append(q)
        return out

    lower, upper = half(p), half(p[::-1])
    ring = lower[:-1] + upper[:-1]
    return np.array([*ring, ring[0]])


_CLOUD_VIEWS = {"top": (1, "y (m, left of the robot)"), "side": (2, "z (m, up from the floor)")}


def plot_cloud(
    frame: Frame,
    percepts: Sequence[CloudPercept],
    ax: Any = None,
    *,
    camera_to_robot: np.ndarray | None = None,
    title: str | None = None,
    view: str = "top",
) -> Any:
    """One RGB-D look in the robot frame: its points, its clusters and their percepts.

    The points that are in no percept (the floor, the walls, the furniture the
    pipeline removed, and clusters it dropped) are light gray; the points of
    each percept's cluster are drawn in their own RGB colours and outlined (the
    convex hull, in this view) in a colour per percept. Each percept's axis
    position (:func:`percept_xy`) is a black cross labelled
    ``k: shape colour +mark`` (``k`` its index in ``percepts``, ``+mark`` when
    the mark is seen); from above, its 2-sigma position ellipse is drawn, from
    the side a vertical bar up to the measured height with the 2-sigma error
    of ``x``. The camera is the black triangle.

    Parameters
    ----------
    frame : Frame
        One look (``robot.last_frame``, or :func:`sensors.rgbd.capture`).
    percepts : sequence of CloudPercept
        The pipeline's percepts of this frame (``robot.last_cloud_percepts``);
        their :attr:`~CloudPercept.indices` point into ``frame.cloud``.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure when omitted.
    camera_to_robot : ndarray, shape (4, 4), optional
        Camera frame to robot frame; default :func:`robot_from_camera` of the
        frame's camera mounting (what the simulated robot's pipeline uses).
    title : str, optional
        Axes title (default: the pose of the look and the counts).
    view : {"top", "side"}
        From above (x forward to the right, y left up the page) or from the
        robot's right (x forward to the right, z up).

    Returns
    -------
    matplotlib.axes.Axes

    Raises
    ------
    InvalidWorldError
        For an unknown ``view``, a ``camera_to_robot`` that is not a finite
        4 x 4 matrix, a cloud without colours, or percepts whose indices are
        not points of this cloud.
    """
    if view not in _CLOUD_VIEWS:
        raise InvalidWorldError(f"view must be one of {', '.join(_CLOUD_VIEWS)}, got {view!r}")
    pts_cam, cols = CloudPerception.arrays(frame.cloud)
    if camera_to_robot is None:
        cam = frame.view.camera
        t = robot_from_camera(cam.mount_height, cam.tilt)
    else:
        t = np.asarray(camera_to_robot, float)
        if t.shape != (4, 4) or not np.all(np.isfinite(t)):
            raise InvalidWorldError(
                f"camera_to_robot must be a finite 4 x 4 matrix, got shape {t.shape}"
            )
    pts = pts_cam @ t[:3, :3].T + t[:3, 3]
    n = len(pts)
    owner = np.full(n, -1, np.int64)
    for k, p in enumerate(percepts):
        idx = np.asarray(p.indices)
        if idx.ndim != 1 or not np.issubdtype(idx.dtype, np.integer):
            raise InvalidWorldError(f"percept {k} ({p.shape}): indices must be a 1-D integer array")
        if idx.size and (int(idx.min()) < 0 or int(idx.max()) >= n):
            raise InvalidWorldError(
                f"percept {k} ({p.shape}) has point indices outside the cloud's {n} points "
                "(percepts of another look?)"
            )
        owner[idx] = k
    xy_cov = [percept_xy(p) for p in percepts]  # checks every percept before drawing
    ok = np.all(np.isfinite(pts), axis=1)
    j, ylabel = _CLOUD_VIEWS[view]
    ax = _axes(ax, (7.0, 5.0))
    rest = ok & (owner < 0)
    ax.scatter(
        pts[rest, 0],
        pts[rest, j],
        s=1,
        c=[(0.8, 0.8, 0.8)],
        lw=0,
        rasterized=True,
        zorder=1,
        label="in no percept (floor, walls, ...)",
    )
    order = np.argsort([xy[1] for xy, _ in xy_cov])[::-1]  # labels staggered from the left
    for rank, k in enumerate(order):
        p = percepts[k]
        xy, cov = xy_cov[k]
        tint = _DISTINCT[k % len(_DISTINCT)]
        m = ok & (owner == k)
        ax.scatter(
            pts[m, 0], pts[m, j], s=3, c=np.clip(cols[m], 0, 1), lw=0, rasterized=True, zorder=3
        )
        if np.count_nonzero(m):
            hull = _hull(pts[m][:, [0, j]])
            ax.plot(hull[:, 0], hull[:, 1], color=tint, lw=1.2, zorder=4)
        if view == "top":
            e = _ellipse(xy, cov)
            ax.plot(e[:, 0], e[:, 1], color="black", lw=1.0, zorder=6)
            at = (float(xy[0]), float(xy[1]))
        else:
            sx = 2.0 * math.sqrt(max(float(cov[0, 0]), 0.0))
            ax.plot([xy[0], xy[0]], [0.0, p.height], color="black", lw=0.8, zorder=5)
            ax.plot([xy[0] - sx, xy[0] + sx], [p.height / 2] * 2, color="black", lw=1.5, zorder=6)
            at = (float(xy[0]), float(p.height))
        ax.plot(*at, marker="+", color="black", ms=8, mew=1.2, zorder=6)
        ax.annotate(
            f"{k}: {p.shape} {p.color}{' +mark' if p.mark_seen else ''}",
            xy=at,
            xytext=(12, 14 + 13 * (rank % 3)),
            textcoords="offset points",
            fontsize=7,
            color="black",
            bbox={"facecolor": "white", "edgecolor": tint, "alpha": 0.85, "pad": 1.5},
            arrowprops={"arrowstyle": "-", "color": tint, "lw": 0.8},
            zorder=7,
        )
    eye = t[:3, 3]
    ax.plot(
        eye[0],
        eye[j],
        marker=">",
        color="black",
        ms=7,
        ls="none",
        zorder=6,
        label="camera",
    )
    what = "2 sd ellipse" if view == "top" else "at its height, 2 sd of x"
    ax.plot([], [], marker="+", color="black", ls="none", label=f"percept axis ({what})")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, forward)")
    ax.set_ylabel(ylabel)
    from matplotlib.transforms import offset_copy

    legend = ax.legend(  # under the x label: a cloud fills its axes, wherever the objects are
        loc="upper center",
        bbox_to_anchor=(0.5, 0.0),
        bbox_transform=offset_copy(ax.transAxes, ax.figure, y=-30, units="points"),
        ncol=3,
        fontsize=7,
        frameon=False,
    )
    legend.legend_handles[0].set_sizes([16.0])  # the gray points' 1-point marker, visible
    if title is None:
        x, y, th = frame.view.pose
        title = (
            f"look from ({x:.2f}, {y:.2f}, {math.degrees(th):.0f}°), {view} view: "
            f"{n} points, {len(percepts)} percepts"
        )
    ax.set_title(textwrap.fill(title, 70), fontsize=9)
    return ax
