"""The gtsam record decides (issue 12.4): real observations go into the record, and the
executor's belief, the anchor decision and every replan read its posterior.

The numpy progression of the same observations (the planner's own tables) stays as the
cross-check: it gives the record's weights to 1e-9.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

import planning.recovery.loop as loop
from belief.record import BeliefRecord
from planning.grounding import CompiledProblem
from planning.progression import progress
from planning.recovery import Mode, Recovery, RecoveryConfig, RecoveryReport
from planning.recovery.executor import ExecutionResult, Executor
from sensors.scenarios import make_scenario

pytestmark = pytest.mark.open3d


@dataclass
class Run:
    """One ``Executor.run`` of a recovery: where it started, what it ended with."""

    compiled: CompiledProblem
    record: BeliefRecord | None
    known: int
    weights: np.ndarray
    result: ExecutionResult
    posterior: np.ndarray
    """The record's posterior over the compiled worlds right after the run."""


def _recover(
    monkeypatch: pytest.MonkeyPatch, family: str, n: int | None, seed: int, mode: Mode
) -> tuple[RecoveryReport, list[Run]]:
    runs: list[Run] = []

    class SpyExecutor(Executor):
        def run(self, plan, known=None, weights=None):  # type: ignore[no-untyped-def]
            assert known is not None and weights is not None
            out = super().run(plan, known, weights)
            rec = self.record
            assert rec is not None
            post = rec.world_weights(self.compiled.table) if rec.stale is None else out.weights
            runs.append(Run(self.compiled, self.record, known, np.array(weights), out, post))
            return out

    monkeypatch.setattr(loop, "Executor", SpyExecutor)
    sc = make_scenario(family, n, np.random.default_rng(seed))
    rep = Recovery(sc.robot, config=RecoveryConfig(mode=mode)).find(sc.symbol, sc.description)
    return rep, runs


def _numpy_progression(run: Run) -> np.ndarray:
    """The run's real observations, progressed with the compiled problem's numpy tables."""
    c, k, w = run.compiled, run.known, run.weights
    for action, observed in run.result.observations:
        ga = c.known(k).by_name[action]
        o = Executor._outcome(ga, observed) if any(ga.observations) else 0
        assert o is not None
        p, w = progress(w, ga, o, c.semantics)
        assert p > 0.0
        k = ga.next_known[o]
    return w


CASES = [("a", 3, 11), ("c1", None, 3), ("c2", None, 4), ("d", None, 6)]
"""Recoveries with several real observations in both modes (``d``: several plans; seed 6,
since with point-cloud percepts seed 3's first look misreads the yellow can as olive and the
green one, half hidden, as a ball, and the recovery ends "not found")."""


@pytest.mark.parametrize(
    ("family", "n", "seed", "mode"),
    [(*case, mode) for case in CASES for mode in Mode] + [("a", 4, 7, Mode.PROBABILISTIC)],
)
def test_the_numpy_progression_and_the_gtsam_posterior_agree(
    monkeypatch: pytest.MonkeyPatch, family: str, n: int | None, seed: int, mode: Mode
) -> None:
    """The cross-check: after every plan the executor ran, the record's posterior over the
    compiled worlds (the belief that decides) is the numpy progression of the same real
    observations, and the record's anchor probability is gtsam's sum-product marginal."""
    rep, runs = _recover(monkeypatch, family, n, seed, mode)
    assert rep.status == "anchored", rep.reason
    observed = [o for r in runs for _, obs in r.result.observations for o in obs]
    assert len(observed) >= 2
    for run in runs:
        assert run.record is not None and run.record.stale is None
        np.testing.assert_allclose(run.result.weights, _numpy_progression(run), atol=1e-9)
        np.testing.assert_array_equal(run.result.weights, run.posterior)
    last = runs[-1].record
    assert last is not None and rep.percept is not None
    assert last.entered >= 1
    marginal = last.belief.anchor_marginal(rep.symbol)[rep.percept]  # DiscreteMarginals
    assert rep.record_probability == pytest.approx(marginal, abs=1e-9)
    assert rep.probability == pytest.approx(marginal, abs=1e-9)


def test_without_the_gtsam_update_the_recovery_decides_otherwise(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Disabling the record's update (``observe`` a no-op) changes the recovery's decisions:
    the belief stays the prior, so the anchor never reaches the confidence; the loop observes
    on until a later look classifies the situation otherwise."""
    # id percepts: the readings (and the conflict) this seed was chosen for
    sc = make_scenario("a", 4, np.random.default_rng(7))
    sc.robot.perception = "ids"
    decided = Recovery(sc.robot, config=RecoveryConfig(Mode.PROBABILISTIC))
    real = decided.find(sc.symbol, sc.description)
    assert real.status == "anchored" and sc.is_correct(real.detection)
    assert real.probability is not None and real.probability >= 0.95
    assert real.record_probability == real.probability

    monkeypatch.setattr(BeliefRecord, "observe", lambda self, observations, place: None)
    sc = make_scenario("a", 4, np.random.default_rng(7))
    sc.robot.perception = "ids"
    blind = Recovery(sc.robot, config=RecoveryConfig(Mode.PROBABILISTIC))
    frozen = blind.find(sc.symbol, sc.description)
    assert (frozen.status, frozen.percept) != (real.status, real.percept)
    assert frozen.status == "conflict" and frozen.percept is None
    assert frozen.probability == pytest.approx(0.15)  # pi4's prior, never updated
    assert frozen.actions > real.actions


def test_in_the_paper_mode_the_record_gives_the_decisions_probability(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The paper mode follows the plan's branches, and the record's posterior (perfect sensor
    model: zero likelihoods) is the decision's probability; without its update, the prior's."""
    reports = []
    for blind in (False, True):
        if blind:
            monkeypatch.setattr(BeliefRecord, "observe", lambda self, observations, place: None)
        sc = make_scenario("a", 3, np.random.default_rng(11))
        reports.append(Recovery(sc.robot).find(sc.symbol, sc.description))
    real, frozen = reports
    assert real.status == frozen.status == "anchored" and real.percept == frozen.percept
    assert real.probability == pytest.approx(1.0)
    assert frozen.probability is not None and frozen.probability < 0.5


def test_an_observation_the_record_does_not_hold_hands_over_to_the_numpy_progression(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A record with no factor for an observation that tells worlds apart stops deciding
    (``stale``), and the numpy progression goes on from its posterior: same decision."""
    rep, _ = _recover(monkeypatch, "a", 3, 11, Mode.PROBABILISTIC)
    factor = BeliefRecord.factor

    def no_odor(self, obs, place):  # type: ignore[no-untyped-def]
        return None if obs.name == "odor!" else factor(self, obs, place)

    monkeypatch.setattr(BeliefRecord, "factor", no_odor)
    handed, runs = _recover(monkeypatch, "a", 3, 11, Mode.PROBABILISTIC)
    record = runs[0].record
    assert record is not None and record.stale is not None and "odor!" in record.stale
    assert record.entered == 0 and handed.record_probability is None
    for run in runs:
        np.testing.assert_allclose(run.result.weights, _numpy_progression(run), atol=1e-12)
    assert (handed.status, handed.percept, handed.actions) == (rep.status, rep.percept, rep.actions)
    assert handed.probability == pytest.approx(rep.probability, abs=1e-9)
