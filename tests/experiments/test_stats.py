from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from experiments.provenance import write_config
from experiments.stats import median, wilson_interval


def test_wilson_interval_known_values_and_edges() -> None:
    lo, hi = wilson_interval(8, 10)
    assert lo == pytest.approx(0.4902, abs=1e-4) and hi == pytest.approx(0.9433, abs=1e-4)
    assert wilson_interval(0, 10)[0] == 0.0 and wilson_interval(10, 10)[1] == 1.0
    assert wilson_interval(0, 0) == (0.0, 1.0)
    with pytest.raises(ValueError, match="successes <= trials"):
        wilson_interval(3, 2)


def test_median() -> None:
    assert median([3.0, 1.0, 2.0]) == 2.0
    assert median([4.0, 1.0, 2.0, 3.0]) == 2.5
    assert math.isnan(median([]))


def test_config_records_arguments_versions_and_commit(tmp_path: Path) -> None:
    write_config(tmp_path / "config.json", {"seed": 3}, trials=5)
    cfg = json.loads((tmp_path / "config.json").read_text())
    assert cfg["arguments"] == {"seed": 3} and cfg["trials"] == 5
    assert {"numpy", "gtsam", "filterpy"} <= set(cfg["versions"])
    assert len(cfg["git"]["commit"] or "x" * 40) == 40
