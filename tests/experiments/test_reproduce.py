"""``python -m experiments reproduce --quick``: files, determinism across backends, resume."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from experiments.reproduce import main
from experiments.table1 import ROWS

pytestmark = pytest.mark.open3d
DETERMINISTIC = ("trials.csv", "summary.csv", "summary.md")


def run(out: Path, *extra: str) -> None:
    assert main(["--quick", "--no-progress", "--out", str(out), *extra]) == 0


def test_quick_reproduction_writes_every_file_and_row(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run(tmp_path / "serial", "--workers", "1")
    out = capsys.readouterr().out
    assert "Table 1 in simulation" in out and "| d | Multiple recoveries | 24 | 79.0% |" in out
    for name in (*DETERMINISTIC, "timings.csv", "timing.md", "config.json", "trials.jsonl"):
        assert (tmp_path / "serial" / name).exists(), name
    trials = list(csv.DictReader((tmp_path / "serial/trials.csv").read_text().splitlines()))
    assert len(trials) == 2 * len(ROWS)
    assert {r["mode"] for r in trials} == {"paper", "probabilistic"}
    summary = list(csv.DictReader((tmp_path / "serial/summary.csv").read_text().splitlines()))
    assert [s["row"] for s in summary[::2]] == [r.key for r in ROWS]
    config = json.loads((tmp_path / "serial/config.json").read_text())
    assert config["arguments"]["seed"] == 2005 and "gtsam" in config["versions"]
    # the same seed on two worker processes gives byte-identical result files
    run(tmp_path / "pool", "--workers", "2")
    for name in DETERMINISTIC:
        assert (tmp_path / "serial" / name).read_bytes() == (
            tmp_path / "pool" / name
        ).read_bytes(), name


def test_resume_after_a_partial_run(tmp_path: Path) -> None:
    full, part = tmp_path / "full", tmp_path / "part"
    run(full, "--workers", "1", "--rows", "a2", "c2")
    run(part, "--workers", "1", "--rows", "a2", "c2")
    lines = (part / "trials.jsonl").read_text().splitlines()
    (part / "trials.jsonl").write_text(
        "\n".join(lines[:2]) + "\n" + lines[2][:17]
    )  # killed mid-line
    for name in DETERMINISTIC:
        (part / name).unlink()
    run(part, "--workers", "1", "--rows", "a2", "c2")
    for name in DETERMINISTIC:
        assert (part / name).read_bytes() == (full / name).read_bytes(), name


def test_bad_arguments(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--trials", "0", "--out", str(tmp_path)]) == 2
    assert "--trials must be at least 1" in capsys.readouterr().err
    run(tmp_path / "x", "--workers", "1", "--rows", "a2")
    from experiments.runner import ResumeMismatch

    with pytest.raises(ResumeMismatch, match="seed"):
        main(
            [
                "--quick",
                "--no-progress",
                "--out",
                str(tmp_path / "x"),
                "--rows",
                "a2",
                "--seed",
                "7",
            ]
        )


@pytest.mark.dask
def test_tiny_sweep_on_a_local_dask_cluster_matches_the_serial_run(tmp_path: Path) -> None:
    run(tmp_path / "serial", "--workers", "1", "--rows", "a2", "c1")
    run(tmp_path / "dask", "--workers", "2", "--dask", "local", "--rows", "a2", "c1")
    for name in DETERMINISTIC:
        assert (tmp_path / "serial" / name).read_bytes() == (
            tmp_path / "dask" / name
        ).read_bytes(), name


def test_regression_a4_rep40_probabilistic_does_not_crash() -> None:
    """Found by a full run: every hypothesis agreed on the anchor, so the gtsam record had no
    anchor variable to query."""
    from experiments.table1 import ROWS, trial_specs
    from experiments.table1 import run_trial as trial

    row = next(r for r in ROWS if r.key == "a4")
    spec = next(s for s in trial_specs(2005, 41, [row], ["probabilistic"]) if s.params["rep"] == 40)
    assert trial(spec)["statuses"] != "crash"
