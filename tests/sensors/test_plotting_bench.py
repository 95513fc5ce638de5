"""Pictures of every setup are produced and saved; the benchmark runs (quick)."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np
import pytest

from sensors import make_scenario
from sensors.plotting import plot_map, plot_view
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
    assert names == ["b_moved.png", "b_start.png", "c2_moved.png", "c2_start.png"]


def test_tracks_figure(tmp_path: Path) -> None:
    from experiments.sensors_figures import main, track_run

    assert main(["--out", str(tmp_path), "--families", "--tracks"]) == 0
    assert [p.name for p in tmp_path.glob("*.png")] == ["tracks.png"]
    assert (tmp_path / "tracks.png").stat().st_size > 50_000
    run = track_run("rolling-ball", 1)  # both stores saw the same looks
    assert [k.time for k in run.looks["static"]] == [k.time for k in run.looks["cv"]]
    assert all(k.gate is not None for k in run.looks["cv"][1:])
