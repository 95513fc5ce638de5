"""Paths for the robot between floor points (the cost of the paper's ``(move r1_2)``).

A straight line when it keeps the robot's radius clear of every object and
obstacle; otherwise the shortest path on an 8-connected occupancy grid inside
the rooms (Dijkstra, ``scipy.sparse.csgraph``). The robot's move cost is the path length in metres.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from sensors.world import World

__all__ = ["segment_free", "shortest_path"]


_STEPS = tuple((dx, dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1) if dx or dy)
"""The 8-connected grid's moves."""


def _grid_distances(free: np.ndarray, start: tuple[int, int], resolution: float) -> np.ndarray:
    """Shortest distances (m) from ``start`` to every cell over the free cells, shape of ``free``.

    Dijkstra on the 8-connected grid (``scipy.sparse.csgraph.dijkstra``); ``inf`` where no
    route reaches.
    """
    from scipy.sparse import csr_array
    from scipy.sparse.csgraph import dijkstra

    nx, ny = free.shape
    index = np.arange(nx * ny).reshape(nx, ny)
    src, dst, weight = [], [], []
    for dx, dy in _STEPS:
        a = (slice(max(0, -dx), nx - max(0, dx)), slice(max(0, -dy), ny - max(0, dy)))
        b = (slice(max(0, dx), nx + min(0, dx)), slice(max(0, dy), ny + min(0, dy)))
        ok = free[a] & free[b]
        src.append(index[a][ok])
        dst.append(index[b][ok])
        weight.append(np.full(int(ok.sum()), math.hypot(dx, dy) * resolution))
    graph = csr_array(
        (np.concatenate(weight), (np.concatenate(src), np.concatenate(dst))), shape=(nx * ny,) * 2
    )
    return np.asarray(dijkstra(graph, indices=index[start])).reshape(nx, ny)


def segment_free(world: World, a: np.ndarray, b: np.ndarray, radius: float) -> bool:
    """Whether the straight segment a-b keeps ``radius`` clear of everything."""
    n = max(2, int(np.linalg.norm(b - a) / 0.05) + 1)
    ts = np.linspace(0.0, 1.0, n)[1:-1]
    if ts.size == 0:
        return True
    q = a[None] + ts[:, None] * (b - a)[None]
    return bool(np.all(world.clearances(q) >= radius))


def shortest_path(
    world: World,
    start: Sequence[float] | np.ndarray,
    goal: Sequence[float] | np.ndarray,
    radius: float | None = None,
    resolution: float = 0.1,
) -> list[np.ndarray] | None:
    """A collision-free path between two floor points, as waypoints (``None``: none).

    A straight line when it is clear of objects and obstacles (inflated by
    the robot's radius); otherwise the shortest path on an 8-connected grid
    of ``resolution`` metres inside the rooms.
    """
    rr = world.robot_radius if radius is None else radius
    a, b = np.asarray(start, float)[:2], np.asarray(goal, float)[:2]
    if segment_free(world, a, b, rr):
        return [a, b]
    xs = [r.xmin for r in world.rooms] + [r.xmax for r in world.rooms]
    ys = [r.ymin for r in world.rooms] + [r.ymax for r in world.rooms]
    x0, y0 = min(xs), min(ys)
    nx = int((max(xs) - x0) / resolution) + 1
    ny = int((max(ys) - y0) / resolution) + 1
    gx, gy = np.meshgrid(
        x0 + np.arange(nx) * resolution, y0 + np.arange(ny) * resolution, indexing="ij"
    )
    free = np.zeros((nx + 2, ny + 2), dtype=bool)  # a margin of blocked cells all round
    free[1:-1, 1:-1] = (world.clearances(np.stack([gx.ravel(), gy.ravel()], 1)) >= rr).reshape(
        nx, ny
    )
    si = (round((a[0] - x0) / resolution) + 1, round((a[1] - y0) / resolution) + 1)
    gi = (round((b[0] - x0) / resolution) + 1, round((b[1] - y0) / resolution) + 1)
    if not (1 <= gi[0] <= nx and 1 <= gi[1] <= ny) or not (
        0 <= si[0] <= nx + 1 and 0 <= si[1] <= ny + 1
    ):
        return None  # a goal off the grid, or a start with no grid cell beside it: no route
    free[gi] = True
    free[si] = True  # a start just off the grid (in the margin) may still step onto it
    dist = _grid_distances(free, si, resolution)
    if not np.isfinite(dist[gi]):
        return None
    # scipy returns predecessors too, but which one of equally short routes it keeps is its
    # heap's business; walking back by an explicit rule keeps the path (and so every move's
    # turn and stopping point) the same across scipy versions: of the neighbours a shortest
    # route can come from, the one nearest the start, then the lowest cell
    cells = [gi]
    while cells[-1] != si:
        cx, cy = cells[-1]
        best: tuple[float, tuple[int, int]] | None = None
        for dx, dy in _STEPS:
            u = (cx - dx, cy - dy)
            if not free[u]:  # cells[-1] is off the margin, so u is on the array
                continue
            du = float(dist[u])
            if du + math.hypot(dx, dy) * resolution == dist[cx, cy] and (
                best is None or (du, u) < best
            ):
                best = (du, u)
        assert best is not None  # a finite distance other than the start's has a predecessor
        cells.append(best[1])
    pts = [
        np.array([x0 + (c[0] - 1) * resolution, y0 + (c[1] - 1) * resolution]) for c in cells[::-1]
    ]
    pts[0], pts[-1] = a, b
    return pts
