"""The fault injectors: each fault does what it says, is seeded, counted, and recoveries survive it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planning.recovery import Mode, Recovery, RecoveryConfig
from planning.recovery.robot import Robot
from sensors.faults import FAULT_KINDS, Fault, FaultConfigError, FaultKind, FaultyRobot
from sensors.noise import SensorNoise
from sensors.scenarios import make_scenario

pytestmark = pytest.mark.open3d


def scenario(family: str = "c2", n: int | None = None, seed: int = 3):  # type: ignore[no-untyped-def]
    return make_scenario(family, n, np.random.default_rng(seed), noise=SensorNoise.perfect())


def faulty(sc, *faults: Fault, seed: int = 0) -> FaultyRobot:  # type: ignore[no-untyped-def]
    return FaultyRobot(sc.robot, faults, np.random.default_rng(seed), world=sc.world)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"kind": "gremlins", "rate": 0.1}, "unknown fault kind 'gremlins'; known kinds: dropout"),
        ({"kind": "dropout", "rate": 1.5}, r"fault dropout: rate = 1.5 is not in \[0, 1\]"),
        ({"kind": "dropout", "rate": float("nan")}, "rate = nan is not finite"),
        ({"kind": "dropout", "rate": "0.1"}, "rate = '0.1' is not a number"),
        ({"kind": "dropout", "rate": True}, "rate = True is not a number"),
        ({"kind": "misclassify", "rate": 0.1, "burst": 0}, "burst = 0 must be at least 1"),
        ({"kind": "misclassify", "rate": 0.1, "burst": 2.5}, "burst = 2.5 is not an integer"),
        ({"kind": "wild-position", "rate": 0.1, "position_error": -1.0}, "position_error"),
        ({"kind": "moved-object", "rate": 0.1, "move_distance": math.inf}, "not finite"),
    ],
)
def test_bad_fault_parameters_are_typed_errors_naming_the_parameter(
    kwargs: dict[str, object], match: str
) -> None:
    with pytest.raises(FaultConfigError, match=match):
        Fault(**kwargs)  # type: ignore[arg-type]
    assert issubclass(FaultConfigError, ValueError)


def test_kinds_and_defaults() -> None:
    assert FAULT_KINDS == (
        "dropout",
        "misclassify",
        "reflection",
        "moved-object",
        "move-failure",
        "enose-failure",
        "wild-position",
    )
    f = Fault("misclassify", 0.2)
    assert f.kind is FaultKind.MISCLASSIFY and f.name == "misclassify"
    assert (f.burst, f.move_distance, f.position_error) == (3, 0.6, 3.0)
    with pytest.raises(FaultConfigError, match="Generator"):
        FaultyRobot(object(), [], 7)  # type: ignore[arg-type]


def test_the_wrapper_is_a_robot_and_rate_zero_changes_nothing() -> None:
    plain, wrapped = scenario(seed=4), scenario(seed=4)
    robot = faulty(wrapped, *(Fault(k, 0.0) for k in FAULT_KINDS))
    assert isinstance(robot, Robot)
    assert robot.places == plain.robot.places and robot.at == plain.robot.at
    assert robot.true_pose() == plain.robot.true_pose()  # delegated
    for place in ("r1_2", "r1_3"):
        a, b = plain.robot.move_to(place), robot.move_to(place)
        assert (a.ok, a.reached, a.cost) == (b.ok, b.reached, b.cost)
        va, vb = plain.robot.look(), robot.look()
        assert [p.id for p in va] == [p.id for p in vb]
        assert all(np.allclose(p.position, q.position) for p, q in zip(va, vb, strict=True))
    assert robot.total_injected == 0 and robot.events == []
    assert robot.clock == plain.robot.clock


def test_dropout_reflection_and_wild_positions_at_rate_one() -> None:
    sc = scenario()
    truth = sc.robot.look()
    assert truth
    assert faulty(scenario(), Fault("dropout", 1.0)).look() == []
    refl = faulty(scenario(), Fault("reflection", 1.0))
    view = refl.look()
    assert all(p.most_likely("mark") == "t" and "mark" not in p.unobserved for p in view)
    assert refl.injected["reflection"] == sum("mark" in p.unobserved for p in truth)
    wild = faulty(scenario(), Fault("wild-position", 1.0, position_error=2.5))
    for p, q in zip(truth, wild.look(), strict=True):
        assert np.linalg.norm(p.position - q.position) == pytest.approx(2.5)
        assert np.allclose(p.covariance, q.covariance)  # the covariance does not say so
    assert wild.injected["wild-position"] == len(truth)


def test_misclassification_burst_lasts_its_length() -> None:
    sc = scenario()
    clean = scenario().robot
    truth = {clean.truth(p.id).name: p for p in clean.look()}
    robot = faulty(sc, Fault("misclassify", 1.0, burst=2))
    views = [robot.look() for _ in range(3)]
    assert robot.injected["misclassify"] == 2  # a second burst starts at the third look
    for view in views:
        for p in view:
            was = truth[sc.robot.truth(p.id).name]
            assert p.most_likely("color") != was.most_likely("color")
            assert p.most_likely("shape") != was.most_likely("shape")


def test_move_failures_end_elsewhere_or_do_not_start() -> None:
    sc = scenario()
    robot = faulty(sc, Fault("move-failure", 1.0))
    reasons = set()
    for place in ("r1_2", "r1_3", "r1_4", "r1_2", "r1_3", "r1_4"):
        if place == robot.at:
            assert robot.move_to(place).ok  # already there: nothing to fail
            continue
        rep = robot.move_to(place)
        assert not rep.ok and rep.target == place and rep.reached != place
        assert robot.at == rep.reached  # the wrapper's report agrees with the robot
        reasons.add(rep.reason.split()[0])
    assert reasons == {"ended", "no"}
    assert robot.injected["move-failure"] == len(robot.events) >= 4


def test_enose_failure_returns_nothing_or_an_empty_sample() -> None:
    sc = scenario("a", 2, seed=11)
    robot = faulty(sc, Fault("enose-failure", 1.0))
    pid = robot.look()[0].id
    results = [robot.smell(pid) for _ in range(8)]
    assert None in results
    assert any(p is not None and not p.observes("odor") for p in results)
    assert robot.injected["enose-failure"] == 8


def test_an_object_is_moved_once_a_plan_runs() -> None:
    sc = scenario()
    robot = faulty(sc, Fault("moved-object", 1.0, move_distance=0.5))
    before = {o.name: o.xy.copy() for o in sc.world.objects}
    robot.move_to("r1_2")  # before any look: no plan runs yet
    assert robot.injected["moved-object"] == 0
    robot.look()
    robot.move_to("r1_3")
    assert robot.injected["moved-object"] == 1
    moved = [o for o in sc.world.objects if not np.allclose(o.xy, before[o.name])]
    assert len(moved) == 1 and 0.2 < np.linalg.norm(moved[0].xy - before[moved[0].name]) < 0.8


def test_same_seed_same_faults() -> None:
    def run(seed: int) -> list[str]:
        r = faulty(scenario(), *(Fault(k, 0.3) for k in FAULT_KINDS), seed=seed)
        for place in ("r1_2", "r1_3", "r1_4", "r1_1"):
            r.move_to(place)
            r.look()
        return r.events

    assert run(1) == run(1)
    assert run(1) != run(2)


@pytest.mark.parametrize("kind", FAULT_KINDS)
@pytest.mark.parametrize("mode", list(Mode))
def test_recovery_survives_each_fault(kind: str, mode: Mode) -> None:
    """Every kind at a high rate: a report with a status and (unless anchored) a reason."""
    for seed in (1, 2):
        sc = make_scenario("c2", None, np.random.default_rng(seed))
        robot = faulty(sc, Fault(kind, 0.5), seed=seed)
        rep = Recovery(robot, config=RecoveryConfig(mode=mode)).find(sc.symbol, sc.description)
        assert rep.status in ("anchored", "not-found", "failed", "conflict")
        if rep.status in ("failed", "conflict"):
            assert rep.reason
        if mode is Mode.PROBABILISTIC and rep.status == "anchored" and rep.probability is not None:
            assert rep.probability >= 0.95 - 1e-9


def test_a_fault_burst_never_anchors_below_the_confidence_threshold() -> None:
    """Probabilistic mode under misclassifications, reflections and dropouts (setups a, b, c2).

    Every decision the recovery takes from its belief (an anchor or "no object
    matches") has a posterior probability at or above the confidence threshold.
    """
    checked = injected = 0
    for family, n in (("a", 3), ("c2", None), ("b", 3)):
        for seed in range(4):
            sc = make_scenario(family, n, np.random.default_rng(100 + seed))
            faults = (
                Fault("misclassify", 0.15, burst=1),
                Fault("reflection", 0.4),
                Fault("dropout", 0.2),
            )
            robot = faulty(sc, *faults, seed=seed)
            cfg = RecoveryConfig(mode=Mode.PROBABILISTIC)
            rep = Recovery(robot, config=cfg).find(sc.symbol, sc.description)
            injected += robot.total_injected
            if rep.status in ("anchored", "not-found") and rep.probability is not None:
                checked += 1
                assert rep.probability >= cfg.confidence - 1e-9, rep.log
            elif rep.status in ("failed", "conflict"):
                assert rep.reason
    assert checked >= 4 and injected >= 10
