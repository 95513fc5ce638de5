"""Paths for the robot between floor points (the cost of the paper's ``(move r1_2)``).

A straight line when it keeps the robot's radius clear of every object and
obstacle; otherwise the shortest path on an 8-connected occupancy grid inside
the rooms (Dijkstra). The robot's move cost is the path length in metres.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from sensors.world import World

__all__ = ["segment_free", "shortest_path"]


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
    free = (world.clearances(np.stack([gx.ravel(), gy.ravel()], 1)) >= rr).reshape(nx, ny)
    si = (round((a[0] - x0) / resolution), round((a[1] - y0) / resolution))
    gi = (round((b[0] - x0) / resolution), round((b[1] - y0) / resolution))
    for c in (si, gi):
        if 0 <= c[0] < nx and 0 <= c[1] < ny:
            free[c] = True
    dist = {si: 0.0}
    prev: dict[tuple[int, int], tuple[int, int]] = {}
    heap = [(0.0, si)]
    steps = [(dx, dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1) if dx or dy]
    while heap:
        d, c = heapq.heappop(heap)
        if c == gi:
            break
        if d > dist.get(c, math.inf):
            continue
        for dx, dy in steps:
            nb = (c[0] + dx, c[1] + dy)
            if not (0 <= nb[0] < nx and 0 <= nb[1] < ny) or not free[nb]:
                continue
            nd = d + math.hypot(dx, dy) * resolution
            if nd < dist.get(nb, math.inf):
                dist[nb] = nd
                prev[nb] = c
                heapq.heappush(heap, (nd, nb))
    if gi not in dist:
        return None
    cells = [gi]
    while cells[-1] != si:
        cells.append(prev[cells[-1]])
    pts = [np.array([x0 + c[0] * resolution, y0 + c[1] * resolution]) for c in cells[::-1]]
    pts[0], pts[-1] = a, b
    return pts
