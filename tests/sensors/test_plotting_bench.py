"""Pictures of every setup are produced and saved; the benchmark runs (quick)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import matplotlib
import numpy as np
import pytest

from sensors import make_scenario
from sensors.errors import InvalidWorldError
from sensors.plotting import _hull, percept_xy, plot_cloud, plot_map, plot_view
from sensors.scenarios import FAMILIES

matplotlib.use("Agg")
import matplotlib.pyplot as plt

pytestmark = pytest.mark.open3d


@pytest.mark.parametrize("family", FAMILIES)
def test_map_and_view_pictures(family: str, tmp_path: Path) -> None:
    s = make_scenario(family, None, np.random.default_rng(1))
    s.robot.look()
    s.robot.move_to(s.places[1])
    s.robot.look()
    fig, ax = plt.subplots()
    assert plot_map(s.world, s.robot, ax=ax, title=s.description) is ax
    fig.savefig(tmp_path / f"{family}_map.png", dpi=60)
    plt.close(fig)
    assert s.robot.last_view is not None
    ax2 = plot_view(s.robot.last_view, robot=s.robot)
    ax2.figure.savefig(tmp_path / f"{family}_view.png", dpi=60)
    plt.close(ax2.figure)
    ax3 = plot_view(s.robot.last_view, color_by="object")
    ax3.figure.savefig(tmp_path / f"{family}_segments.png", dpi=60)
    plt.close(ax3.figure)
    for name in (f"{family}_map.png", f"{family}_view.png", f"{family}_segments.png"):
        assert (tmp_path / name).stat().st_size > 5_000


@pytest.mark.parametrize("view", ["top", "side"])
def test_cloud_picture(view: str, tmp_path: Path) -> None:
    s = make_scenario("c2", None, np.random.default_rng(3))
    s.robot.look()
    frame, percepts = s.robot.last_frame, s.robot.last_cloud_percepts
    assert len(percepts) >= 2  # the can and the ball
    fig, ax = plt.subplots()
    assert plot_cloud(frame, percepts, ax, view=view) is ax
    labels = sorted(t.get_text() for t in ax.texts)
    assert labels == [
        f"{k}: {p.shape} {p.color}{' +mark' if p.mark_seen else ''}" for k, p in enumerate(percepts)
    ]
    assert ax.get_xlabel() == "x (m, forward)"
    n = len(frame.cloud.point.positions)
    assert f"{n} points, {len(percepts)} percepts" in ax.get_title()
    fig.savefig(tmp_path / "cloud.png", dpi=60)
    plt.close(fig)
    assert (tmp_path / "cloud.png").stat().st_size > 5_000


def test_cloud_picture_refuses_bad_input() -> None:
    s = make_scenario("c2", None, np.random.default_rng(3))
    s.robot.look()
    frame, percepts = s.robot.last_frame, s.robot.last_cloud_percepts
    n = len(frame.cloud.point.positions)
    with pytest.raises(InvalidWorldError, match="view must be one of top, side"):
        plot_cloud(frame, percepts, view="front")
    with pytest.raises(InvalidWorldError, match="finite 4 x 4"):
        plot_cloud(frame, percepts, camera_to_robot=np.eye(3))
    stranger = replace(percepts[0], indices=np.array([0, n]))
    with pytest.raises(InvalidWorldError, match=f"outside the cloud's {n} points"):
        plot_cloud(frame, [stranger])
    with pytest.raises(InvalidWorldError, match="covariance"):
        plot_cloud(frame, [replace(percepts[0], covariance=np.eye(3))])
    plt.close("all")


def test_percept_xy_turns_bearing_range_covariance() -> None:
    s = make_scenario("c2", None, np.random.default_rng(3))
    s.robot.look()
    p = s.robot.last_cloud_percepts[0]
    vb, vr = 0.01**2, 0.05**2
    ahead = replace(p, bearing=0.0, range=2.0, covariance=np.diag([vb, vr]))
    xy, cov = percept_xy(ahead)
    np.testing.assert_allclose(xy, [2.0, 0.0])
    np.testing.assert_allclose(cov, np.diag([vr, 4.0 * vb]), atol=1e-15)  # range along x
    left = replace(ahead, bearing=math.pi / 2)
    xy, cov = percept_xy(left)
    np.testing.assert_allclose(xy, [0.0, 2.0], atol=1e-12)
    np.testing.assert_allclose(cov, np.diag([4.0 * vb, vr]), atol=1e-15)  # range along y
    with pytest.raises(InvalidWorldError, match="range >= 0"):
        percept_xy(replace(p, range=-1.0))


def test_hull_of_a_square_with_inside_points() -> None:
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    inside = np.random.default_rng(0).uniform(0.1, 0.9, (50, 2))
    hull = _hull(np.vstack([inside, square]))
    assert hull.tolist() == [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0]]


def test_benchmark_quick(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from experiments.bench_sensors import main

    assert main(["--out", str(tmp_path), "--quick"]) == 0
    md = (tmp_path / "bench_sensors.md").read_text()
    for needle in ("160x120", "320x240", "e-nose sample", "| 10 |", "| 50 |"):
        assert needle in md
    csv = (tmp_path / "bench_sensors.csv").read_text().splitlines()
    assert csv[0].startswith("measure,objects,resolution")
    assert len(csv) == 7
    assert "cast_extract_ms" in capsys.readouterr().out
    assert not list(tmp_path.glob(".*.tmp"))


def test_figures_script(tmp_path: Path) -> None:
    from experiments.sensors_figures import main

    assert main(["--out", str(tmp_path), "--families", "c2", "b", "--seed", "0"]) == 0
    names = sorted(p.name for p in tmp_path.glob("*.png"))
    assert names == [
        "b_seed0_moved.png",
        "b_seed0_start.png",
        "c2_seed0_moved.png",
        "c2_seed0_start.png",
    ]


def _extents(ax, texts) -> list:
    r = ax.figure.canvas.get_renderer()
    return [t.get_window_extent(r) for t in texts]


@pytest.mark.parametrize("family", ["d", "b"])
def test_map_names_do_not_overlap_each_other_or_the_objects(family: str) -> None:
    """Setup d puts two cans side by side and a ball against a can; b has four bottles."""
    s = make_scenario(family, None, np.random.default_rng(3))
    s.robot.look()
    fig, ax = plt.subplots(figsize=(6.5, 6.0), layout="constrained")
    plot_map(s.world, s.robot, ax, title="a title")
    fig.draw_without_rendering()
    names = [t for t in ax.texts if t.get_text() and t.get_text() != "r1"]  # not the room's
    assert len(names) == len(s.world.objects) + len(s.world.places)
    boxes = _extents(ax, names)
    things = [p.get_window_extent() for p in ax.patches if p.get_zorder() >= 3]  # objects, robot
    clashes = [
        (names[i].get_text(), names[j].get_text())
        for i in range(len(boxes))
        for j in range(i + 1, len(boxes))
        if boxes[i].overlaps(boxes[j])
    ]
    assert clashes == []
    assert [
        n.get_text()
        for n, b in zip(names, boxes, strict=True)
        if any(b.overlaps(t) for t in things)
    ] == []
    axes = ax.get_window_extent()
    assert all(
        axes.x0 <= b.x0 and b.x1 <= axes.x1 and axes.y0 <= b.y0 and b.y1 <= axes.y1 for b in boxes
    )
    legend = ax.get_legend().get_window_extent()
    assert legend.y1 <= axes.y0  # below the map, over nothing
    plt.close(fig)


def test_camera_view_labels_apart_and_inside_the_image() -> None:
    """Setup d's first look: two blue cans side by side near the image's top, one at its edge."""
    s = make_scenario("d", None, np.random.default_rng(3))
    s.robot.look()
    fig, ax = plt.subplots(figsize=(7.0, 5.0), layout="constrained")
    plot_view(s.robot.last_view, ax, robot=s.robot)
    fig.draw_without_rendering()
    boxes = _extents(ax, ax.texts)
    assert len(boxes) == len(s.robot.last_detections) >= 3
    assert not any(boxes[i].overlaps(boxes[j]) for i in range(len(boxes)) for j in range(i))
    image = ax.get_window_extent()
    assert all(image.x0 - 0.5 <= b.x0 and b.x1 <= image.x1 + 0.5 for b in boxes)
    assert all(image.y0 - 0.5 <= b.y0 and b.y1 <= image.y1 + 0.5 for b in boxes)
    plt.close(fig)


def test_tracks_figure(tmp_path: Path) -> None:
    from experiments.sensors_figures import main, track_run

    assert main(["--out", str(tmp_path), "--families", "--tracks"]) == 0
    assert [p.name for p in tmp_path.glob("*.png")] == ["tracks.png"]
    assert (tmp_path / "tracks.png").stat().st_size > 50_000
    run = track_run("rolling-ball", 1)  # both stores saw the same looks
    assert [k.time for k in run.looks["static"]] == [k.time for k in run.looks["cv"]]
    assert all(k.gate is not None for k in run.looks["cv"][1:])
