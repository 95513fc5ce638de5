"""The recovery loop in the possibilistic semantics (paper §4: a possibilistic/probabilistic
planner): it anchors the right object on Table 1 setups, anchors only at necessity >= the
confidence, observes more below it, and rejects a semantics that is not one."""

from __future__ import annotations

import numpy as np
import pytest

from belief.sensor_model import SensorModel
from belief.worlds import Semantics
from planning.errors import InvalidConfigError, PlanningError
from planning.recovery import Mode, Recovery, RecoveryConfig
from sensors.noise import SensorNoise
from sensors.scenarios import make_scenario

pytestmark = pytest.mark.open3d
POSS = Semantics.POSSIBILISTIC


def recovery(sc, mode: Mode, semantics: Semantics = POSS, **kw) -> Recovery:  # type: ignore[no-untyped-def]
    return Recovery(sc.robot, config=RecoveryConfig(mode=mode, semantics=semantics, **kw))


@pytest.mark.parametrize("mode", list(Mode))
@pytest.mark.parametrize(
    ("family", "n", "seed"), [("a", 3, 11), ("a", 5, 2), ("c1", None, 3), ("c2", None, 4)]
)
def test_possibilistic_find_anchors_the_right_object(
    family: str, n: int | None, seed: int, mode: Mode
) -> None:
    sc = make_scenario(family, n, np.random.default_rng(seed), noise=SensorNoise.perfect())
    rec = recovery(sc, mode)
    rep = rec.find(sc.symbol, sc.description)
    assert rep.case == 2 and rep.recovered
    assert rep.status == "anchored", rep.reason
    assert sc.is_correct(rep.detection)
    # the decision's degree is a necessity, never written into the probability field
    assert rep.probability is None and rep.necessity is not None
    if mode is Mode.PAPER:  # trusted observations: the plan's decision is certain on the support
        assert rep.necessity == pytest.approx(1.0)
    else:
        assert rep.necessity >= 0.95
        assert rep.record_probability is not None  # the gtsam record is still probabilistic
    # the loop's belief is possibility degrees: max-normalized, not summing to 1
    assert rec._belief is not None
    weights = rec._belief[1]
    assert float(weights.max()) == pytest.approx(1.0)
    assert rec._belief[0].semantics is POSS


def test_possibilistic_reacquire_displaced_gas_bottle_with_sensor_noise() -> None:
    """Setup b with the simulator's default (noisy) sensors, as in Table 1."""
    sc = make_scenario("b", 3, np.random.default_rng(5))
    rec = recovery(sc, Mode.PROBABILISTIC)
    first = rec.find(sc.symbol, sc.description)
    assert first.status == "anchored" and sc.is_correct(first.detection)
    sc.robot.idle(300.0)
    sc.rearrange(np.random.default_rng(105))
    rep = rec.reacquire(sc.symbol)
    assert rep.recovered and rep.status == "anchored", rep.reason
    assert sc.is_correct(rep.detection)
    assert rep.necessity is not None and rep.necessity >= 0.95 and rep.probability is None


def test_possibilistic_plans_minimize_the_worst_case_cost() -> None:
    """The loop hands the planner a problem in its own semantics."""
    sc = make_scenario("a", 4, np.random.default_rng(7), noise=SensorNoise.perfect())
    rec = recovery(sc, Mode.PROBABILISTIC)
    seen = []
    compile_ = rec._compile

    def spy(domain, problem, noise=None):  # type: ignore[no-untyped-def]
        model = compile_(domain, problem, noise)
        seen.append((model.semantics, noise is None))
        return model

    rec._compile = spy  # type: ignore[method-assign]
    rep = rec.find(sc.symbol, sc.description)
    assert rep.status == "anchored" and sc.is_correct(rep.detection)
    assert (POSS, True) in seen and (POSS, False) in seen  # noise-free plan, noisy belief
    assert {s for s, _ in seen} == {POSS}


def _no_mark_trial(confidence: float):  # type: ignore[no-untyped-def]
    """Setup c2 without any mark (the truth is "no object matches"), perfect sensors."""
    sc = make_scenario(
        "c2", None, np.random.default_rng(4), noise=SensorNoise.perfect(), with_mark=False
    )
    assert sc.targets[0].answer is None
    rec = recovery(sc, Mode.PROBABILISTIC, confidence=confidence, max_replans=2)
    return sc, rec.find(sc.symbol, sc.description)


DETECTION = SensorModel.default()["mark"].likelihood.detection  # type: ignore[union-attr]


def test_necessity_below_the_confidence_makes_the_loop_observe_more() -> None:
    """Looks that miss the mark leave the mark's worlds possible to degree
    P(miss | mark) / P(no report | no mark) = 0.08 / 0.92 = 0.087 with the default sensor model
    (min-combination does not add repeated looks up): the plan's (anchor g1 f) has necessity
    1 - 0.087 = 0.913.

    Confidence 0.85: that is enough, the loop decides "no object matches" after one plan.
    Confidence 0.95: it is not, the loop observes more (and never reaches it: possibilistic
    min-combination cannot certify an absence beyond 0.913 with this sensor model).
    """
    sc, loose = _no_mark_trial(0.85)
    assert loose.status == "not-found", loose.reason
    assert sc.is_correct(loose.detection)
    floor = 1 - (1 - DETECTION) / DETECTION
    assert loose.necessity == pytest.approx(floor, abs=1e-9)
    assert loose.probability is None

    _, strict = _no_mark_trial(0.95)
    assert strict.status != "not-found"  # 0.913 < 0.95: never decided
    assert strict.necessity == pytest.approx(floor, abs=1e-9)
    looks = [line for line in strict.log if line.startswith("look at")]
    assert len(looks) > len([line for line in loose.log if line.startswith("look at")])
    assert len(strict.plans) > len(loose.plans) and strict.actions > loose.actions
    assert strict.status == "failed"
    assert strict.reason == f"N(anchor g1 = f) = {floor:.3f} < 0.95: observe more"
    # the same looks in the gtsam record: repeated misses multiply, the probability is high
    assert strict.record_probability is not None and strict.record_probability > 0.95


def test_the_probabilistic_semantics_certifies_the_same_absence_by_repeated_looks() -> None:
    """The contrast: probabilities multiply, so repeated misses do reach 0.95."""
    sc = make_scenario(
        "c2", None, np.random.default_rng(4), noise=SensorNoise.perfect(), with_mark=False
    )
    rep = recovery(sc, Mode.PROBABILISTIC, Semantics.PROBABILISTIC).find(sc.symbol, sc.description)
    assert rep.status == "not-found" and sc.is_correct(rep.detection)
    assert rep.probability is not None and rep.probability >= 0.95 and rep.necessity is None


@pytest.mark.parametrize("bad", ["possibilistic", None, 1, Mode.PAPER, "PROBABILISTIC"])
def test_a_semantics_that_is_not_a_semantics_member_is_a_typed_error(bad: object) -> None:
    with pytest.raises(
        InvalidConfigError,
        match=r"RecoveryConfig\.semantics = .* is not one of Semantics\.PROBABILISTIC",
    ) as e:
        RecoveryConfig(semantics=bad)  # type: ignore[arg-type]
    assert isinstance(e.value, PlanningError) and isinstance(e.value, ValueError)


def test_both_semantics_members_are_accepted() -> None:
    for s in Semantics:
        assert RecoveryConfig(semantics=s).semantics is s
    assert RecoveryConfig().semantics is Semantics.PROBABILISTIC
