"""The pose graph benchmark runs with tiny sizes and writes its table (no timings asserted)."""

from __future__ import annotations

from pathlib import Path

import pytest

from experiments import bench_localization


def test_quick_benchmark_writes_table(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert bench_localization.main(["--quick", "--out", str(tmp_path)]) == 0
    md = (tmp_path / "bench_localization.md").read_text()
    rows = (tmp_path / "bench_localization.csv").read_text().splitlines()
    assert rows[0].split(",") == bench_localization.COLUMNS
    assert len(rows) == 2
    assert "near_first_ms" in md
    assert "| poses |" in capsys.readouterr().out
    assert not list(tmp_path.glob(".*.tmp"))
