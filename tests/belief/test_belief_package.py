"""Package hygiene: importing belief stays light, and the benchmark runs (tiny sizes)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from experiments import bench_belief


def test_import_belief_does_not_import_filterpy() -> None:
    code = (
        "import sys, belief; heavy = {'filterpy', 'open3d', 'gtsam', 'planning', 'sensors'};"
        "print(sorted(heavy & set(sys.modules)))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_benchmark_quick_writes_table(tmp_path: Path, capsys) -> None:
    assert bench_belief.main(["--quick", "--out", str(tmp_path)]) == 0
    md = (tmp_path / "bench_belief.md").read_text()
    csv = (tmp_path / "bench_belief.csv").read_text().splitlines()
    assert "gtsam_build_ms" in md
    assert "dense_update_ms" in md
    assert csv[0].startswith("model,candidates,symbols,joint_size")
    assert len(csv) == 7  # header + 2 sizes x 2 symbol counts + 2 latent rows
    rows = [dict(zip(csv[0].split(","), r.split(","), strict=True)) for r in csv[1:]]
    assert all(float(r["max_abs_diff"]) < 1e-9 for r in rows)
    assert "| candidates |" in capsys.readouterr().out
    assert not list(tmp_path.glob(".*.tmp"))
