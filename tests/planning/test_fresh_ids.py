"""The recovery with a detector's fresh percept ids anchors the right object (issue 12).

Every look of :class:`tests.fresh_ids.FreshIds` renames every percept (on top of the
simulator's own fresh ids), so nothing the recovery does can rest on an id seen before: the
looks are associated by Kalman tracks and properties (``belief.association``). On c1 (a ball
hidden behind one of two cans), c2 (a mark to look for) and a (cups told apart by smell), in
both modes, the recovery anchors the right object wherever the simulator's stable-id oracle
does (the ablation, on the same layouts and noise), and in the probabilistic mode on most seeds.
"""

from __future__ import annotations

import numpy as np
import pytest

from planning.recovery import Mode, Recovery, RecoveryConfig
from sensors.scenarios import make_scenario

from ..fresh_ids import FreshIds

pytestmark = pytest.mark.open3d

CASES = [("c1", None), ("c2", None), ("a", 3)]


def _correct(family: str, n: int | None, seed: int, mode: Mode, *, stable: bool) -> bool:
    sc = make_scenario(family, n, np.random.default_rng(seed))
    sc.robot.stable_ids = stable
    robot = sc.robot if stable else FreshIds(sc.robot)
    cfg = RecoveryConfig(mode=mode, trust_percept_ids=stable)
    rep = Recovery(robot, config=cfg).find(sc.symbol, sc.description)
    assert rep.error is None, rep.error
    if stable:
        return sc.is_correct(rep.detection if rep.percept else None)
    assert rep.percept is None or rep.detection is not None
    truth = None if rep.percept is None else robot.truth(rep.detection or "")
    return (truth.name if truth else None) == sc.answer


def _check(family: str, n: int | None, mode: Mode, seeds: range) -> None:
    fresh = [_correct(family, n, s, mode, stable=False) for s in seeds]
    oracle = [_correct(family, n, s, mode, stable=True) for s in seeds]
    missed = [s for s, f, o in zip(seeds, fresh, oracle, strict=True) if o and not f]
    assert not missed, f"{family} {mode.value}: the oracle is right, fresh ids wrong on {missed}"
    if mode is Mode.PROBABILISTIC:  # the paper mode trusts every misread odour, as the paper's
        assert sum(fresh) >= 0.75 * len(seeds), (family, mode, fresh)


@pytest.mark.parametrize("mode", list(Mode))
@pytest.mark.parametrize(("family", "n"), CASES)
def test_fresh_ids_anchor_the_right_object(family: str, n: int | None, mode: Mode) -> None:
    _check(family, n, mode, range(3))


@pytest.mark.slow
@pytest.mark.parametrize("mode", list(Mode))
@pytest.mark.parametrize(("family", "n"), CASES)
def test_fresh_ids_anchor_the_right_object_on_more_seeds(
    family: str, n: int | None, mode: Mode
) -> None:
    _check(family, n, mode, range(3, 15))
