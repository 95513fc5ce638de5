"""Benchmark of the simulated sensors (issue 5): camera observation and e-nose sample times.

Measures, side by side in one run, the time of one camera observation (ray
cast plus percept extraction, :func:`sensors.camera.cast` then
:func:`sensors.camera.detect`) at 160x120 and 320x240 with 10 and 50 objects,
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
import csv
import io
import math
import os
import platform
import statistics
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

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


def _median_ms(fn: Callable[[], object], repeats: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def _camera_row(
    world: World,
    n: int,
    cam: CameraModel,
    noise: SensorNoise,
    build_ms: float,
    repeats: int,
    seed: int,
) -> dict[str, object]:
    pose = world.place_pose("r1_1")
    det_rng = np.random.default_rng(seed + 1)
    view = cast(world, pose, cam)

    def cast_only() -> object:
        return cast(world, pose, cam)

    def extract_only() -> object:
        return detect(world, view, noise, det_rng, pose)

    def observation() -> object:
        return detect(world, cast(world, pose, cam), noise, det_rng, pose)

    robot = SimulatedRobot(
        world, np.random.default_rng(seed + 2), noise, config=RobotConfig(camera=cam)
    )
    return {
        "measure": "camera observation",
        "objects": n,
        "resolution": f"{cam.width}x{cam.height}",
        "detected": len(detect(world, view, SensorNoise.perfect(), det_rng, pose)),
        "scene_build_ms": round(build_ms, 2),
        "cast_ms": round(_median_ms(cast_only, repeats), 2),
        "extract_ms": round(_median_ms(extract_only, repeats), 2),
        "cast_extract_ms": round(_median_ms(observation, repeats), 2),
        "look_ms": round(_median_ms(robot.look, repeats), 2),
    }


def _enose_row(
    world: World, n: int, noise: SensorNoise, repeats: int, seed: int
) -> dict[str, object]:
    robot = SimulatedRobot(world, np.random.default_rng(seed + 3), noise)
    seen = robot.look()
    target = seen[0].id

    def sniff() -> object:
        return robot.smell(target)

    return {
        "measure": "e-nose sample",
        "objects": n,
        "resolution": "-",
        "detected": len(seen),
        "scene_build_ms": "-",
        "cast_ms": "-",
        "extract_ms": "-",
        "cast_extract_ms": round(_median_ms(sniff, repeats), 3),
        "look_ms": "-",
    }


def run(repeats: int, seed: int = 0) -> list[dict[str, object]]:
    """Measure every row of the table; returns one dict per row."""
    import open3d  # noqa: F401  (import before timing: it costs about 1.4 s)

    rows: list[dict[str, object]] = []
    rng = np.random.default_rng(seed)
    noise = SensorNoise()
    for n in (10, 50):
        world = make_world(n, rng)
        t0 = time.perf_counter()
        world.scene()
        build_ms = 1e3 * (time.perf_counter() - t0)
        for w, h in ((160, 120), (320, 240)):
            rows.append(_camera_row(world, n, CameraModel(w, h), noise, build_ms, repeats, seed))
        rows.append(_enose_row(world, n, noise, repeats, seed))
    return rows


COLUMNS = (
    "measure",
    "objects",
    "resolution",
    "detected",
    "scene_build_ms",
    "cast_ms",
    "extract_ms",
    "cast_extract_ms",
    "look_ms",
)


def to_markdown(rows: Sequence[dict[str, object]], repeats: int) -> str:
    """The table as markdown, with the machine and the number of repeats."""
    head = "| " + " | ".join(COLUMNS) + " |"
    sep = "|" + "---|" * len(COLUMNS)
    body = ["| " + " | ".join(str(r[c]) for c in COLUMNS) + " |" for r in rows]
    note = (
        f"\nMedians of {repeats} repeats (ms) after one warm-up; "
        f"Python {platform.python_version()}, "
        f"{os.cpu_count()} CPUs, {platform.machine()}. `cast_extract_ms` is one camera "
        "observation (cast + percept extraction) or, for the e-nose, one `smell`. "
        "`look_ms` adds Percept construction.\n"
    )
    return "\n".join(["# bench_sensors", "", head, sep, *body, note])


def _write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark, print the table and write it to ``--out``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("results/bench_sensors"),
        help="output directory (default: results/bench_sensors/)",
    )
    parser.add_argument("--quick", action="store_true", help="few repeats (for tests)")
    parser.add_argument("--repeats", type=int, default=None, help="repeats per measurement")
    args = parser.parse_args(argv)
    repeats = args.repeats or (3 if args.quick else 50)
    rows = run(repeats)
    md = to_markdown(rows, repeats)
    print(md)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=COLUMNS)
    writer.writeheader()
    writer.writerows(rows)
    _write_atomic(args.out / "bench_sensors.md", md)
    _write_atomic(args.out / "bench_sensors.csv", buf.getvalue())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
