"""The fault injectors: each fault does what it says, is seeded, counted, and recoveries survive it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from anchoring.errors import InvalidPerceptError, RobotError
from planning.recovery import Mode, Recovery, RecoveryConfig
from planning.recovery.robot import MalformedReportError, Robot, checked_report
from sensors.faults import (
    FAULT_KINDS,
    Fault,
    FaultConfigError,
    FaultKind,
    FaultyRobot,
    SensorFailure,
    SensorTimeout,
)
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
        ({"kind": "sensor-block", "rate": 0.1, "block_time": 0.0}, r"block_time = 0.0 must be in"),
        ({"kind": "sensor-block", "rate": 0.1, "block_time": -math.inf}, "block_time = -inf"),
        ({"kind": "sensor-block", "rate": 0.1, "block_time": math.nan}, "block_time = nan is not"),
        ({"kind": "sensor-block", "rate": 0.1, "block_time": "1"}, "block_time = '1' is not a"),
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
        "sensor-error",
        "sensor-block",
        "nan-position",
        "duplicate-id",
        "swapped-ids",
        "deformed",
    )
    f = Fault("misclassify", 0.2)
    assert f.kind is FaultKind.MISCLASSIFY and f.name == "misclassify"
    assert (f.burst, f.move_distance, f.position_error, f.block_time) == (3, 0.6, 3.0, 0.25)
    assert Fault("sensor-block", 0.1, block_time=math.inf).block_time == math.inf  # never returns
    assert issubclass(SensorTimeout, SensorFailure) and issubclass(SensorFailure, RobotError)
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


def test_a_sensor_error_raises_a_robot_error_from_look_and_smell() -> None:
    sc = scenario("a", 2, seed=11)
    robot = faulty(sc, Fault("sensor-error", 1.0))
    with pytest.raises(SensorFailure, match="the camera driver reported an error instead of data"):
        robot.look()
    assert robot.injected["sensor-error"] == 1
    pid = sc.robot.look()[0].id  # the wrapped robot itself still works
    with pytest.raises(SensorFailure, match="the e-nose driver reported an error"):
        robot.smell(pid)
    assert robot.injected["sensor-error"] == len(robot.events) == 2
    assert faulty(scenario("a", 2, seed=11), Fault("sensor-error", 0.0)).look()


def test_a_blocked_sensor_gives_up_after_its_block_time() -> None:
    """A finite block is the driver's timeout; ``block_time = inf`` never returns, which only
    a watchdog can stop (``tests/experiments/test_watchdog.py``)."""
    sc = scenario("a", 2, seed=11)
    robot = faulty(sc, Fault("sensor-block", 1.0, block_time=1e-3))
    with pytest.raises(SensorTimeout, match=r"the camera did not answer within 0\.001 s"):
        robot.look()
    pid = sc.robot.look()[0].id
    with pytest.raises(SensorTimeout, match="the e-nose did not answer"):
        robot.smell(pid)
    assert robot.injected["sensor-block"] == 2


def test_a_nan_position_is_refused_where_the_driver_makes_the_percept() -> None:
    robot = faulty(scenario(), Fault("nan-position", 1.0))
    with pytest.raises(
        SensorFailure,
        match=r"the camera's detection d1 is malformed: percept 'd1': position \[nan, nan\] is "
        "not finite",
    ) as info:
        robot.look()
    assert isinstance(info.value.__cause__, InvalidPerceptError)  # Percept's own typed error
    assert robot.injected["nan-position"] == 1  # the first malformed detection ends the call


def test_a_duplicate_id_names_two_detections_and_the_loop_refuses_the_report() -> None:
    clean = scenario().robot.look()
    robot = faulty(scenario(), Fault("duplicate-id", 1.0))
    view = robot.look()
    assert len(view) == len(clean) == 2 and len({p.id for p in view}) == 1
    for p, q in zip(view, clean, strict=True):  # the data are the detections' own
        assert np.allclose(p.position, q.position) and p.properties == q.properties
    assert robot.injected["duplicate-id"] == 1
    with pytest.raises(MalformedReportError, match=r"two percepts under one id.*: d\d \(vision\)"):
        checked_report(view, "camera")


def test_swapped_ids_make_a_task_at_one_detection_act_on_the_other_object() -> None:
    clean_sc, sc = scenario(), scenario()
    clean = clean_sc.robot.look()
    robot = faulty(sc, Fault("swapped-ids", 1.0))
    view = robot.look()
    assert [p.id for p in view] == [p.id for p in reversed(clean)]  # two percepts: exchanged
    for p, q in zip(view, clean, strict=True):
        assert np.allclose(p.position, q.position) and p.properties == q.properties
    assert robot.injected["swapped-ids"] == 1
    # the percept that shows the can carries the ball's id: the robot's tasks at it (aim,
    # sniff, turn) go to the ball, and scoring by the robot's id says "ball"
    can = next(p for p in view if p.most_likely("shape") == "garbage-can")
    assert sc.robot.truth(can.id).name == "ball_1"
    assert checked_report(view) == view  # nothing malformed: the loop cannot tell


def test_a_deformed_object_reads_as_another_shape_from_then_on() -> None:
    sc = scenario()
    robot = faulty(sc, Fault("deformed", 1.0))
    robot.move_to("r1_2")  # before any look: no plan runs yet
    assert robot.injected["deformed"] == 0
    robot.look()
    robot.move_to("r1_1")  # a plan action: an object is deformed
    assert robot.injected["deformed"] == len(robot.deformed) == 1
    ((name, shape),) = robot.deformed.items()
    assert shape != sc.world.object(name).attribute("shape")  # its identity stays
    seen = set()
    for _ in range(2):  # unaimed looks are no plan actions: nothing more changes
        for p in robot.look():
            obj = sc.robot.truth(p.id)
            seen.add(obj.name)
            want = shape if obj.name == name else obj.attribute("shape")
            assert p.most_likely("shape") == want
    assert name in seen and robot.injected["deformed"] == 1


RAISING = ("sensor-error", "sensor-block", "nan-position")
"""The kinds that make a call raise (the robot cannot go on)."""


def test_same_seed_same_faults() -> None:
    def run(seed: int, kinds: tuple[str, ...]) -> list[str]:
        r = faulty(scenario(), *(Fault(k, 0.3, block_time=1e-3) for k in kinds), seed=seed)
        for place in ("r1_2", "r1_3", "r1_4", "r1_1"):
            r.move_to(place)
            try:
                r.look()
            except SensorFailure as e:
                r.events.append(f"raised {e}")
        return r.events

    quiet = tuple(k for k in FAULT_KINDS if k not in RAISING)
    assert run(1, quiet) == run(1, quiet)
    assert run(1, quiet) != run(2, quiet)
    assert run(3, FAULT_KINDS) == run(3, FAULT_KINDS)


def test_the_later_kinds_leave_the_draws_of_the_first_seven_alone() -> None:
    """They draw from a child stream: the first seven kinds fire exactly where they fired
    before the later kinds existed, whatever the later ones do."""
    first = FAULT_KINDS[: FAULT_KINDS.index("wild-position") + 1]

    def run(*extra: Fault) -> list[str]:
        r = faulty(scenario(), *(Fault(k, 0.3) for k in first), *extra, seed=5)
        for place in ("r1_2", "r1_3", "r1_4", "r1_1"):
            r.move_to(place)
            r.look()
        return [e for e in r.events if e.split(":")[0] in first]

    assert run() == run(Fault("swapped-ids", 0.5), Fault("duplicate-id", 0.5))


@pytest.mark.parametrize("kind", FAULT_KINDS)
@pytest.mark.parametrize("mode", list(Mode))
def test_recovery_survives_each_fault(kind: str, mode: Mode) -> None:
    """Every kind at a high rate: a report with a status and (unless anchored) a reason; a
    robot that raised is a failure with the robot's reason, never an internal error."""
    for seed in (1, 2):
        sc = make_scenario("c2", None, np.random.default_rng(seed))
        robot = faulty(sc, Fault(kind, 0.5, block_time=1e-3), seed=seed)
        rep = Recovery(robot, config=RecoveryConfig(mode=mode)).find(sc.symbol, sc.description)
        assert rep.status in ("anchored", "not-found", "failed", "conflict")
        assert rep.error is None, rep.error
        if rep.status in ("failed", "conflict"):
            assert rep.reason
        if rep.reason.startswith("the robot failed: "):
            assert kind in (*RAISING, "duplicate-id") and robot.injected[kind] >= 1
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
