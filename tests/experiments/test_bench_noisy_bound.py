"""``python -m experiments.bench_noisy_bound --quick``: the table, its files and its checks."""

from __future__ import annotations

import csv
from pathlib import Path

from experiments import bench_noisy_bound


def test_quick_run_writes_the_table_and_the_bound_helps(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    assert bench_noisy_bound.main(["--quick", "--out", str(tmp_path), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert out.rstrip().endswith("(bench_noisy_bound.md, bench_noisy_bound.csv)")
    rows = list(csv.DictReader((tmp_path / "bench_noisy_bound.csv").read_text().splitlines()))
    assert [r["instance"] for r in rows] == list(bench_noisy_bound.QUICK)
    for r in rows:
        assert 0 < float(r["root_before"]) < float(r["root_after"]) <= 1.0
        assert int(r["nodes_after"]) < int(r["nodes_before"])
    assert (
        "| all 2 (median / p95 / total / share) |"
        in (tmp_path / "bench_noisy_bound.md").read_text()
    )
