"""Benchmark of the simulated sensors (issue 5): camera observation and e-nose sample times.

Measures, side by side in one run, the time of one camera observation (ray
cast plus percept extraction, :func:`sensors.camera.cast` then
:func:`sensors.camera.detect`), and of the point-cloud path (the RGB-D capture,
:func:`sensors.rgbd.capture`, and the perception pipeline,
:meth:`sensors.pointcloud.CloudPerception.percepts`, issue 17: at most 20 ms
per 160x120 frame on one core) at 160x120 and 320x240 with 10 and 50 objects,
the time of a full :meth:`sensors.SimulatedRobot.look` (the same plus the
conversion to :class:`anchoring.Percept`), and of one e-nose sample
(:meth:`sensors.SimulatedRobot.smell`). Reports medians over repeats after a
warm-up (the first cast builds open3d's BVH; the scene build is reported
separately). Writes ``bench_sensors.md`` and ``bench_sensors.csv`` to
``--out`` atomically.

Run: ``python -m experiments.bench_sensors [--out DIR] [--quick]``.
"""

from __future__ import annotations

import argparse
import functools
import math
import os
import platform
import statistics
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from anchoring._markdown import markdown_table
from experiments import cli
from sensors import (
    CameraModel,
    Place,
    RobotConfig,
    Room,
    SensorNoise,
    SimulatedRobot,
    World,
    WorldObject,
)
from sensors.camera import cast, detect
from sensors.pointcloud import CloudPerception, robot_from_camera
from sensors.rgbd import capture

KINDS = ("garbage-can", "gas-bottle", "cup", "ball", "box")
COLORS = ("green", "red", "blue", "white", "yellow")


def make_world(n_objects: int, rng: np.random.Generator) -> World:
    """A 10 x 10 m room with ``n_objects`` random objects, half of them in front of ``r1_1``."""
    world = World([Room("r1", 0.0, 0.0, 10.0, 10.0)], [Place("r1_1", 0.5, 5.0, 0.0)])
    placed = 0
    while placed < n_objects:
        kind = KINDS[int(rng.integers(len(KINDS)))]
        if placed % 2 == 0:  # in the field of view
            r, b = rng.uniform(1.0, 8.0), rng.uniform(-0.5, 0.5)
            x, y = 0.5 + r * math.cos(b), 5.0 + r * math.sin(b)
        else:
            x, y = rng.uniform(0.5, 9.5), rng.uniform(0.5, 9.5)
        obj = WorldObject(
            f"o{placed}",
            kind,
            float(x),
            float(y),
            float(rng.uniform(-math.pi, math.pi)),
            COLORS[int(rng.integers(len(COLORS)))],
            odor="ethanol" if kind == "cup" else None,
        )
        try:
            world.add_object(obj)
        except ValueError:
            continue
        placed += 1
    return world


def _interleaved_medians(
    fns: dict[str, Callable[[], object]], repeats: int, progress: bool = False
) -> dict[str, float]:
    """Median time (ms) of each function, timed round-robin so load affects all alike."""
    from tqdm.auto import tqdm

    for fn in fns.values():
        fn()  # warm-up
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in tqdm(range(repeats), unit="round", disable=not progress):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    return {k: 1e3 * statistics.median(v) for k, v in times.items()}


def _camera_fns(
    world: World, cam: CameraModel, noise: SensorNoise, seed: int
) -> dict[str, Callable[[], object]]:
    pose = world.place_pose("r1_1")
    det_rng = np.random.default_rng(seed + 1)
    view = cast(world, pose, cam)
    robot = SimulatedRobot(
        world, np.random.default_rng(seed + 2), noise, config=RobotConfig(camera=cam)
    )

    def cast_only() -> object:
        return cast(world, pose, cam)

    def extract_only() -> object:
        return detect(world, view, noise, det_rng, pose)

    def observation() -> object:
        return detect(world, cast(world, pose, cam), noise, det_rng, pose)

    cloud_rng = np.random.default_rng(seed + 4)
    frame = capture(view, cloud_rng)
    pipeline = CloudPerception(cam.focal, robot_from_camera(cam.mount_height, cam.tilt))

    def capture_only() -> object:
        return capture(view, cloud_rng)

    def cloud_only() -> object:  # one frame to percepts: the pipeline alone
        return pipeline.percepts(frame.cloud)

    def cloud_observation() -> object:
        return pipeline.percepts(capture(cast(world, pose, cam), cloud_rng).cloud)

    ids_robot = SimulatedRobot(
        world,
        np.random.default_rng(seed + 2),
        noise,
        config=RobotConfig(camera=cam),
        perception="ids",
    )
    return {
        "cast_ms": cast_only,
        "extract_ms": extract_only,
        "cast_extract_ms": observation,
        "look_ids_ms": ids_robot.look,
        "capture_ms": capture_only,
        "cloud_ms": cloud_only,
        "cast_cloud_ms": cloud_observation,
        "look_ms": robot.look,
    }


def run(repeats: int, seed: int = 0, progress: bool = False) -> list[dict[str, object]]:
    """Measure every row of the table (all timed round-robin); returns one dict per row.

    ``progress`` shows a tqdm bar on stderr, one step a round of every measurement.
    """
    import open3d  # noqa: F401  (import before timing: it costs about 1.4 s)

    rng = np.random.default_rng(seed)
    noise = SensorNoise()
    rows: list[dict[str, object]] = []
    fns: dict[str, Callable[[], object]] = {}
    for n in (10, 50):
        world = make_world(n, rng)
        t0 = time.perf_counter()
        world.scene()
        build_ms = 1e3 * (time.perf_counter() - t0)
        for w, h in ((160, 120), (320, 240)):
            cam = CameraModel(w, h)
            key = f"{n}/{w}x{h}"
            for metric, fn in _camera_fns(world, cam, noise, seed).items():
                fns[f"{key}/{metric}"] = fn
            view = cast(world, world.place_pose("r1_1"), cam)
            detected = len(detect(world, view, SensorNoise.perfect(), np.random.default_rng(0)))
            pipe = CloudPerception(cam.focal, robot_from_camera(cam.mount_height, cam.tilt))
            clustered = len(pipe.percepts(capture(view, np.random.default_rng(0)).cloud))
            rows.append(
                {
                    "measure": "camera observation",
                    "objects": n,
                    "resolution": f"{w}x{h}",
                    "detected": detected,
                    "cloud_detected": clustered,
                    "scene_build_ms": round(build_ms, 2),
                    "_key": key,
                }
            )
        robot = SimulatedRobot(world, np.random.default_rng(seed + 3), noise)
        seen = robot.look()
        fns[f"{n}/enose"] = functools.partial(robot.smell, seen[0].id)
        rows.append(
            {
                "measure": "e-nose sample",
                "objects": n,
                "resolution": "-",
                "detected": len(seen),
                "cloud_detected": "-",
                "cloud_over_ids": "-",
                "scene_build_ms": "-",
                **{m: "-" for m in CAMERA_METRICS if m != "cast_extract_ms"},
                "_key": f"{n}/enose",
            }
        )
    med = _interleaved_medians(fns, repeats, progress)
    for row in rows:
        key = str(row.pop("_key"))
        if row["measure"] == "e-nose sample":
            row["cast_extract_ms"] = round(med[key], 3)
            continue
        for metric in CAMERA_METRICS:
            row[metric] = round(med[f"{key}/{metric}"], 2)
        row["cloud_over_ids"] = round(med[f"{key}/cloud_ms"] / med[f"{key}/extract_ms"], 1)
    return rows


CAMERA_METRICS = (
    "cast_ms",
    "extract_ms",
    "cast_extract_ms",
    "look_ids_ms",
    "capture_ms",
    "cloud_ms",
    "cast_cloud_ms",
    "look_ms",
)
"""The timed steps of a camera observation: the id path (``extract_ms``: :func:`detect`
on a cast), the RGB-D path (``capture_ms``: the cloud of a cast; ``cloud_ms``: the pipeline
on a cloud, one frame to percepts), and whole looks of a robot with each perception."""

COLUMNS = (
    "measure",
    "objects",
    "resolution",
    "detected",
    "cloud_detected",
    "scene_build_ms",
    *CAMERA_METRICS,
    "cloud_over_ids",
)


def _cores() -> int | str:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else "?"


def to_markdown(rows: Sequence[dict[str, object]], repeats: int) -> str:
    """The table as markdown, with the machine and the number of repeats."""
    table = markdown_table(COLUMNS, [[r[c] for c in COLUMNS] for r in rows])
    note = (
        f"\nMedians of {repeats} repeats (ms) after one warm-up, all timed round-robin; "
        f"Python {platform.python_version()}, "
        f"{os.cpu_count()} CPUs ({_cores()} used), {platform.machine()}. `cast_extract_ms` "
        "is one camera observation on the id path (cast + percept extraction) or, for the "
        "e-nose, one `smell`; `cloud_ms` is one frame to percepts on the point-cloud path "
        "(the pipeline on a captured cloud) and `cast_cloud_ms` a whole observation on it "
        "(cast + RGB-D capture + pipeline); `look_ids_ms` and `look_ms` are a robot's "
        "`look` with id percepts and with the point cloud (Percept construction included). "
        "`cloud_over_ids` is `cloud_ms / extract_ms`. `detected` / `cloud_detected`: "
        "objects found by the id path without noise / by the pipeline.\n"
    )
    return "\n".join(["# bench_sensors", "", table, note])


PROG = "python -m experiments.bench_sensors"
FILES = ("bench_sensors.md", "bench_sensors.csv")
MAX_REPEATS = 100_000


def _repeats(text: str) -> int:
    """``--repeats``: an integer from 1 to :data:`MAX_REPEATS`."""
    return cli.bounded_count(text, MAX_REPEATS)


def _options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--repeats",
        type=_repeats,
        default=None,
        help=f"repeats per measurement (default 50, 3 with --quick; at most {MAX_REPEATS})",
    )
    p.add_argument(
        "--all-cores",
        action="store_true",
        help="do not pin the process to one core (default: pinned to one)",
    )


def _parser() -> argparse.ArgumentParser:
    return cli.bench_parser(
        PROG,
        "Benchmark the simulated sensors: one camera observation (ray cast and "
        "percepts from the ground-truth segmentation), the RGB-D capture and the point-cloud "
        "perception pipeline at 160x120 and 320x240 with 10 and 50 objects, a full look of the "
        "robot, and one e-nose sample; medians over repeats, timed round-robin on one core; "
        "prints the table and writes it to --out.",
        Path("results/bench_sensors"),
        quick="3 repeats, for the tests (default: 50 repeats)",
        options=_options,
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark, print the table and write it to ``--out``; return the exit code."""
    return cli.run_command(PROG, _parser(), argv, _main)


def _main(args: argparse.Namespace) -> int:
    out = cli.writable_dir(args.out)
    if not args.all_cores and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # measured on one core
    repeats = args.repeats or (3 if args.quick else 50)
    rows = run(repeats, progress=not args.no_progress)
    md = to_markdown(rows, repeats)
    print(md)
    return cli.write_results(out, {FILES[0]: md, FILES[1]: cli.table_csv(rows, COLUMNS)})


if __name__ == "__main__":
    raise SystemExit(main())
