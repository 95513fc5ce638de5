from __future__ import annotations

import json
from pathlib import Path

import pytest

from experiments.provenance import write_config
from experiments.stats import wilson_interval


def _wilson_by_hand(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The score interval's formula (Wilson 1927), for the check against scipy."""
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * (p * (1 - p) / n + z * z / (4 * n * n)) ** 0.5 / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def test_wilson_interval_known_values_and_edges() -> None:
    lo, hi = wilson_interval(8, 10)
    assert lo == pytest.approx(0.4902, abs=1e-4) and hi == pytest.approx(0.9433, abs=1e-4)
    assert wilson_interval(0, 10)[0] == 0.0 and wilson_interval(10, 10)[1] == 1.0
    assert wilson_interval(0, 0) == (0.0, 1.0)
    with pytest.raises(ValueError, match="successes <= trials"):
        wilson_interval(3, 2)
    with pytest.raises(ValueError, match="confidence in"):
        wilson_interval(3, 5, confidence=1.0)


def test_wilson_interval_is_the_score_formula() -> None:
    for n in (1, 2, 10, 25, 50, 150):
        for k in range(n + 1):
            want = _wilson_by_hand(k, n)
            assert wilson_interval(k, n) == pytest.approx(want, abs=1e-12, rel=0)
    lo90, hi90 = wilson_interval(8, 10, confidence=0.90)
    assert (lo90, hi90) == pytest.approx(_wilson_by_hand(8, 10, z=1.6448536269514722), abs=1e-12)


def test_config_records_arguments_versions_and_commit(tmp_path: Path) -> None:
    write_config(tmp_path / "config.json", {"seed": 3}, trials=5)
    cfg = json.loads((tmp_path / "config.json").read_text())
    assert cfg["arguments"] == {"seed": 3} and cfg["trials"] == 5
    assert {"numpy", "gtsam", "filterpy"} <= set(cfg["versions"])
    assert len(cfg["git"]["commit"] or "x" * 40) == 40
