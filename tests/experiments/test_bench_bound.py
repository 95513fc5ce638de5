"""``python -m experiments.bench_bound --quick``: the table, its files and its checks."""

from __future__ import annotations

import csv
from pathlib import Path

from experiments import bench_bound


def test_quick_run_writes_the_table_and_the_bounds_agree(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    assert (
        bench_bound.main(["--quick", "--repeats", "1", "--out", str(tmp_path), "--no-progress"])
        == 0
    )
    out = capsys.readouterr().out
    assert out.rstrip().endswith("(bench_bound.md, bench_bound.csv)")
    rows = list(csv.DictReader((tmp_path / "bench_bound.csv").read_text().splitlines()))
    assert [r["instance"] for r in rows] == list(bench_bound.QUICK)
    for r in rows:
        assert int(r["beliefs"]) > 0
        assert float(r["max_rel_diff"]) <= 1e-12
        assert r["same_optimum"] == "True"
    assert "| paper-example | 4 |" in (tmp_path / "bench_bound.md").read_text()


def test_a_bad_repeat_count_is_a_usage_error(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    assert bench_bound.main(["--repeats", "0", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("python -m experiments.bench_bound: ") and "--repeats" in err
