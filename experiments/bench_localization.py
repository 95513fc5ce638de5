"""Benchmark: the pose graph's costs (ISAM2 update, positions, ``near``) as it grows.

A robot drives a loop of ``poses`` poses (odometry with the simulator's
default noise) through a field of ``landmarks`` objects and measures every
object within 4 m in front of it (bearing and range, camera-like noise);
a self-localization fix comes every fifth pose. The graph is
:class:`belief.localization.PoseGraph`, fed as the robot goes (one ISAM2
update per pose). It times, side by side:

* *update*: one pose's reports and the ISAM2 update (mean and max over the
  run, milliseconds), and the same reports fed all at once (*batch*);
* *position*: one object's mean and marginal covariance (ISAM2's
  ``marginalCovariance``), and all of them;
* *near*: the degree of ``near`` for one pair right after an update (it
  linearizes and eliminates the whole graph once, ``gtsam.Marginals``), for
  a further pair on the same estimate (that elimination is shared), and
  the quadrature alone (:func:`belief.landmarks.near_degree`, microseconds).

Usage::

    python -m experiments.bench_localization [--out DIR] [--quick]

The table is printed and written atomically to ``DIR/bench_localization.md``
and ``DIR/bench_localization.csv``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from anchoring import DEFAULT_VOCABULARY, Odometry, PoseFix, RelativeMeasurement
from anchoring._markdown import markdown_table
from belief.landmarks import near_degree
from belief.localization import PoseGraph
from experiments import cli

__all__ = ["main", "run"]

COLUMNS = [
    "poses",
    "landmarks",
    "measurements",
    "update_ms",
    "update_max_ms",
    "batch_ms",
    "position_ms",
    "all_positions_ms",
    "near_first_ms",
    "near_next_ms",
    "near_degree_us",
]

Report = tuple[Odometry | None, PoseFix | None, list[tuple[str, RelativeMeasurement]]]


def _wrap(a: float) -> float:
    return math.remainder(a, 2.0 * math.pi)


def _reports(poses: int, landmarks: int, rng: np.random.Generator) -> list[Report]:
    """One (odometry, fix, measurements) per pose of a loop through the objects."""
    radius = 3.0
    objects = rng.uniform(-radius - 2.0, radius + 2.0, size=(landmarks, 2))
    truth = [
        (radius * math.cos(a), radius * math.sin(a), _wrap(a + math.pi / 2))
        for a in np.linspace(0.0, 2 * math.pi, poses, endpoint=False)
    ]
    out: list[Report] = []
    for k, (x, y, th) in enumerate(truth):
        odo = None
        if k:
            x0, y0, th0 = truth[k - 1]
            c, s = math.cos(th0), math.sin(th0)
            d = np.array(
                [c * (x - x0) + s * (y - y0), -s * (x - x0) + c * (y - y0), _wrap(th - th0)]
            )
            sd = np.array([0.02, 0.02, 0.01]) * float(np.linalg.norm(d[:2])) + [
                0,
                0,
                0.03 * abs(d[2]),
            ]
            odo = Odometry(k - 1, d + sd * rng.standard_normal(3), np.diag(sd**2))
        fix = None
        if k % 5 == 0:
            sdf = np.array([0.04, 0.04, 0.02])
            fix = PoseFix(k, np.array([x, y, th]) + sdf * rng.standard_normal(3), np.diag(sdf**2))
        seen = []
        for j, (ox, oy) in enumerate(objects):
            r = math.hypot(ox - x, oy - y)
            b = _wrap(math.atan2(oy - y, ox - x) - th)
            if 0.3 < r < 4.0 and abs(b) < math.pi / 3:
                sd_b, sd_r = 0.01 + 0.01 / r, 0.03 + 0.03 * r
                seen.append(
                    (
                        f"o{j}",
                        RelativeMeasurement(
                            b + sd_b * rng.standard_normal(),
                            r + sd_r * rng.standard_normal(),
                            np.diag([sd_b**2, sd_r**2]),
                            k,
                        ),
                    )
                )
        out.append((odo, fix, seen))
    return out


def _feed(graph: PoseGraph, report: Report) -> None:
    odo, fix, seen = report
    if odo is not None:
        graph.moved(odo)
    if fix is not None:
        graph.localized(fix)
    for key, m in seen:
        graph.measured(key, m)


def _start(reports: Sequence[Report]) -> PoseFix:
    first = reports[0][1]
    assert first is not None  # a fix at pose 0
    return first


def _median_ms(fn: Callable[[], object], reps: int) -> float:
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def _row(poses: int, landmarks: int, reps: int, seed: int) -> dict[str, object]:
    reports = _reports(poses, landmarks, np.random.default_rng(seed))
    graph = PoseGraph(_start(reports))
    steps = []
    for report in reports:
        t0 = time.perf_counter()
        _feed(graph, report)
        graph.update()
        steps.append((time.perf_counter() - t0) * 1e3)

    def batch() -> PoseGraph:
        g = PoseGraph(_start(reports))
        for report in reports:
            _feed(g, report)
        g.update()
        return g

    keys = graph.names()
    near = DEFAULT_VOCABULARY.relation("near")
    (ma, ca), (mb, cb) = graph.position(keys[0]), graph.position(keys[1])

    def near_first() -> float:
        graph._marginals = None  # as right after an update
        return graph.near(keys[0], keys[1])

    graph.near(keys[0], keys[1])
    inner = 200
    t0 = time.perf_counter()
    for _ in range(inner):
        near_degree(near, ma, ca, mb, cb)
    quadrature_us = (time.perf_counter() - t0) / inner * 1e6
    return {
        "poses": poses,
        "landmarks": len(keys),
        "measurements": sum(len(r[2]) for r in reports),
        "update_ms": statistics.fmean(steps[1:]),
        "update_max_ms": max(steps[1:]),
        "batch_ms": _median_ms(batch, reps),
        "position_ms": _median_ms(lambda: graph.position(keys[-1]), reps * 10),
        "all_positions_ms": _median_ms(lambda: [graph.position(k) for k in keys], reps),
        "near_first_ms": _median_ms(near_first, reps),
        "near_next_ms": _median_ms(lambda: graph.near(keys[-1], keys[-2]), reps * 10),
        "near_degree_us": quadrature_us,
    }


def run(
    sizes: Sequence[tuple[int, int]], reps: int, seed: int = 12, progress: bool = False
) -> list[dict[str, object]]:
    """One row per ``(poses, landmarks)``; ``progress`` shows a tqdm bar on stderr."""
    from tqdm.auto import tqdm

    return [_row(p, n, reps, seed) for p, n in tqdm(sizes, unit="size", disable=not progress)]


def _fmt(col: str, v: object) -> str:
    assert isinstance(v, int | float)
    if col in ("poses", "landmarks", "measurements"):
        return str(int(v))
    return f"{v:.3g}"


def markdown(rows: Sequence[dict[str, object]]) -> str:
    """The table in markdown."""
    return markdown_table(COLUMNS, [[_fmt(c, r[c]) for c in COLUMNS] for r in rows])


PROG = "python -m experiments.bench_localization"
FILES = ("bench_localization.md", "bench_localization.csv")


def _parser() -> argparse.ArgumentParser:
    return cli.bench_parser(
        PROG,
        "Benchmark the pose graph as it grows: one ISAM2 update per pose, object "
        "positions and covariances, and the degree of near, for loops of 10 to 80 poses through "
        "7 to 100 objects; prints the table and writes it to --out.",
        Path("results/bench_localization"),
        quick="tiny sizes, for the tests (default: the full sizes)",
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark, print the table, write it to ``--out``; return the exit code."""
    return cli.run_command(PROG, _parser(), argv, _main)


def _main(args: argparse.Namespace) -> int:
    out = cli.writable_dir(args.out)
    progress = not args.no_progress
    if args.quick:
        rows = run([(6, 8)], reps=2, progress=progress)
    else:
        sizes = [(10, 10), (20, 50), (40, 7), (40, 50), (80, 100)]
        rows = run(sizes, reps=7, progress=progress)
    md = markdown(rows)
    title = "# Pose graph benchmark: ISAM2 update, positions and near (times: ms unless us)\n\n"
    print(md)
    return cli.write_results(
        out, {FILES[0]: title + md + "\n", FILES[1]: cli.table_csv(rows, COLUMNS)}
    )


if __name__ == "__main__":
    raise SystemExit(main())
