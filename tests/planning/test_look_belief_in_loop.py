"""Every probabilistic anchor has a belief: an "ok" look is confirmed by its own reports."""

from __future__ import annotations

import pytest

from experiments.bench.crowd import DESCRIPTION, CrowdRobot
from planning.recovery import Mode, Recovery, RecoveryConfig


def _find(n: int, mode: Mode, **cfg: object) -> object:
    robot = CrowdRobot(n, marked=1, marked_from="start")  # the first look shows pi1's mark
    return Recovery(robot, config=RecoveryConfig(mode=mode, **cfg)).find("g1", DESCRIPTION)  # type: ignore[arg-type]


def test_a_lone_match_is_anchored_at_once_with_the_looks_probability() -> None:
    report = _find(1, Mode.PROBABILISTIC)
    assert report.status == "anchored" and report.percept == "pi1"  # type: ignore[attr-defined]
    assert report.belief == "look" and not report.plans  # type: ignore[attr-defined]
    assert report.probability > 0.95  # type: ignore[attr-defined]


def test_the_paper_mode_trusts_the_look_and_carries_no_degree() -> None:
    report = _find(6, Mode.PAPER)
    assert report.status == "anchored" and report.percept == "pi1"  # type: ignore[attr-defined]
    assert report.belief is None and report.probability is None  # type: ignore[attr-defined]
    assert not report.plans  # type: ignore[attr-defined]


def test_a_seen_mark_among_unlooked_bottles_is_checked_before_anchoring() -> None:
    """Case 4 below the confidence by the look's belief: the loop recovers, then decides."""
    report = _find(6, Mode.PROBABILISTIC)
    assert report.plans, report.log  # type: ignore[attr-defined]
    assert any("by the look's belief: recover from case 4" in x for x in report.log)  # type: ignore[attr-defined]
    assert report.status == "anchored" and report.percept == "pi1"  # type: ignore[attr-defined]
    assert report.belief == "recovery"  # type: ignore[attr-defined]
    assert report.probability >= 0.95  # type: ignore[attr-defined]


@pytest.mark.parametrize("confidence", [0.5, 0.999999])
def test_the_confidence_decides_whether_a_look_is_enough(confidence: float) -> None:
    report = _find(3, Mode.PROBABILISTIC, confidence=confidence)
    assert bool(report.plans) is (confidence > 0.9)  # type: ignore[attr-defined]
