"""The recovery loop end to end in the simulated world: every family anchors the right object."""

from __future__ import annotations

import numpy as np
import pytest

from planning.recovery import Mode, Recovery, RecoveryConfig
from planning.recovery.toplevel import TopLevelPlan, execute_top_level
from sensors.noise import SensorNoise
from sensors.scenarios import make_scenario

pytestmark = pytest.mark.open3d


def recovery(sc, mode: Mode) -> Recovery:  # type: ignore[no-untyped-def]
    return Recovery(sc.robot, config=RecoveryConfig(mode=mode))


@pytest.mark.parametrize("mode", list(Mode))
@pytest.mark.parametrize(
    ("family", "n", "seed"), [("a", 3, 11), ("a", 5, 2), ("c1", None, 3), ("c2", None, 4)]
)
def test_find_with_recovery_anchors_the_right_object(
    family: str, n: int | None, seed: int, mode: Mode
) -> None:
    sc = make_scenario(family, n, np.random.default_rng(seed), noise=SensorNoise.perfect())
    rep = recovery(sc, mode).find(sc.symbol, sc.description)
    assert rep.case == 2 and rep.recovered  # the paper's case 2: observe
    assert rep.status == "anchored", rep.reason
    assert sc.is_correct(rep.detection)
    assert rep.actions >= 2 and rep.plans and rep.planning_times


@pytest.mark.parametrize("mode", list(Mode))
def test_reacquire_displaced_gas_bottle(mode: Mode) -> None:
    sc = make_scenario("b", 3, np.random.default_rng(5), noise=SensorNoise.perfect())
    rec = recovery(sc, mode)
    first = rec.find(sc.symbol, sc.description)
    assert first.status == "anchored" and sc.is_correct(first.detection)
    sc.robot.idle(300.0)
    sc.rearrange(np.random.default_rng(105))
    rep = rec.reacquire(sc.symbol)
    assert rep.status == "anchored", rep.reason
    assert sc.is_correct(rep.detection)
    assert rec.store[sc.symbol].percept.id == rep.percept


def test_multiple_recoveries_top_level_plan() -> None:
    sc = make_scenario("d", None, np.random.default_rng(2), mark_hidden=True, ball_hidden=True)
    plan = TopLevelPlan.parse(
        "((move r1_2) (find g1) (go-near g1) (inspect g1) (move r1_3) (find g2) (go-near g2)"
        " (inspect g2) (move r1_4) (find g3) (go-near g3) (inspect g3) (move r1_1))"
    )
    assert plan.anchorings == 3 and len(plan.tasks) == 13
    rec = recovery(sc, Mode.PAPER)
    rep = execute_top_level(plan, rec, {t.symbol: t.description for t in sc.targets})
    assert rep.completed, rep.halted_at
    assert [sc.is_correct(a.detection, a.symbol) for a in rep.anchorings] == [True, True, True]
    assert [a.recovered for a in rep.anchorings] == [True, True, False]
    assert 13 < rep.actions <= 40
    assert sc.robot.at == "r1_1"


def test_probabilistic_mode_smells_again_when_one_sample_is_not_enough() -> None:
    noise = SensorNoise(enose_accuracy=0.75)
    sc = make_scenario("a", 3, np.random.default_rng(1), noise=noise)
    rep = recovery(sc, Mode.PROBABILISTIC).find(sc.symbol, sc.description)
    assert rep.status == "anchored" and sc.is_correct(rep.detection)
    assert rep.probability is not None and rep.probability >= 0.95
    smells = [line for line in rep.log if line.startswith("smell")]
    assert len(smells) >= 2


def test_top_level_plan_syntax_errors_name_the_position() -> None:
    from planning.errors import PlanningParseError

    with pytest.raises(PlanningParseError, match="1:12: expected a task"):
        TopLevelPlan.parse("((move r1) (fly away))")


def test_simulated_robot_implements_the_robot_protocol() -> None:
    from planning.recovery.robot import Robot

    sc = make_scenario("c2", None, np.random.default_rng(0))
    assert isinstance(sc.robot, Robot)
    assert sc.robot.distance("r1_1", "r1_1") == 0.0 < sc.robot.distance("r1_1", "r1_2")


@pytest.mark.parametrize(("family", "n", "seed"), [("a", 4, 7), ("c1", None, 3), ("c2", None, 4)])
def test_gtsam_record_agrees_with_the_executors_belief(
    family: str, n: int | None, seed: int
) -> None:
    """The decision's probability (read from the executor's weights over the compiled worlds)
    is the gtsam record's anchor posterior (the numpy cross-check: test_record_decides.py)."""
    sc = make_scenario(family, n, np.random.default_rng(seed))
    rep = recovery(sc, Mode.PROBABILISTIC).find(sc.symbol, sc.description)
    assert rep.status == "anchored"
    assert rep.probability is not None and rep.record_probability is not None
    assert rep.record_probability == pytest.approx(rep.probability, abs=1e-9)


def test_repeated_looks_are_fused_so_one_confusion_does_not_rule_an_object_out() -> None:
    from anchoring import AnchorStore, MatchKind, Percept, match, parse_description
    from planning.recovery.executor import ExecutionContext

    ctx = ExecutionContext(robot=None, store=AnchorStore(), descriptions={})  # type: ignore[arg-type]
    red = parse_description("(and (shape g = gas-bottle) (color g = red))")
    ctx.see([Percept("pi1", properties={"shape": "gas-bottle", "color": "blue"}, position=[1, 1])])
    assert match(red, ctx.percepts["pi1"]).kind is MatchKind.NONE
    for _ in range(2):
        ctx.see(
            [Percept("pi1", properties={"shape": "gas-bottle", "color": "red"}, position=[1, 1])]
        )
    fused = ctx.percepts["pi1"]
    assert dict(fused.properties["color"]) == pytest.approx({"blue": 1 / 3, "red": 2 / 3})
    assert match(red, fused).kind is MatchKind.FULL
    # a mark seen from one side stays seen when a look from another side does not show it
    ctx.see([Percept("pi1", properties={"shape": "gas-bottle", "mark": "t"}, position=[1, 1])])
    ctx.see(
        [Percept("pi1", properties={"shape": "gas-bottle"}, unobserved={"mark"}, position=[1, 1])]
    )
    assert ctx.percepts["pi1"].most_likely("mark") == "t"
