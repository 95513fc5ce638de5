"""Observability as data: properties no library code names are recovered through the public API.

Issue 11's Done-when (a), (b), (d), the "no ptl text in the middle" test and the
"one sensor model" test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from anchoring import Percept, find_situation, parse_description
from anchoring.vocabulary import DEFAULT_VOCABULARY, PropertySpec
from belief import formulate
from belief.observation import Observation
from belief.record import BeliefRecord
from belief.sensor_model import Accuracy, Confusion, Detection, From, Observable, SensorModel
from planning import CompiledProblem, format_problem, parse_problem, plan
from planning.recovery import MapInfo, Mode, Recovery, RecoveryConfig
from planning.recovery.formulation import recovery_domain, recovery_problem
from sensors import Place, Room, SimulatedRobot, World, WorldObject
from sensors.data_sensor import DataSensor
from sensors.noise import SensorNoise

MASSES = ("light", "medium", "heavy")
SCALE = Confusion(MASSES, ((0.8, 0.15, 0.05), (0.1, 0.8, 0.1), (0.05, 0.15, 0.8)))


def _cups_world(attrs: list[dict[str, str]], colors: list[str]) -> World:
    """Three cups in a row in front of r1_1, each with an approach place r1_2.. 0.32 m in front."""
    start = Place("r1_1", 0.6, 2.5, 0.0)
    world = World([Room("r1", 0.0, 0.0, 6.0, 5.0)], [start])
    for i, (a, c) in enumerate(zip(attrs, colors, strict=True)):
        y = 1.5 + i
        world.add_object(WorldObject(f"cup_{i + 1}", "cup", 2.6, y, 0.0, c, attributes=a))
        eye = np.array([0.6, 2.5])
        xy = np.array([2.6, y])
        p = xy + 0.32 * (eye - xy) / np.linalg.norm(eye - xy)
        world.add_place(Place(f"r1_{i + 2}", float(p[0]), float(p[1]), math.atan2(*(xy - p)[::-1])))
    return world


def _truth(robot: SimulatedRobot, pid: str | None) -> str | None:
    return None if pid is None else robot.truth(pid).name


@pytest.mark.open3d
@pytest.mark.parametrize("mode", list(Mode))
@pytest.mark.parametrize("heavy", [0, 1, 2])
def test_a_weight_scale_declared_as_data_is_recovered(mode: Mode, heavy: int) -> None:
    """(a) vocabulary, sensor model, a world attribute and a data sensor: nothing else."""
    masses = [{"mass": m} for m in ("light", "medium")]
    masses.insert(heavy, {"mass": "heavy"})
    world = _cups_world(masses, ["green"] * 3)
    vocab = DEFAULT_VOCABULARY.extended(PropertySpec("mass", MASSES, modality="touch"))
    model = SensorModel.default().with_(Observable("mass", "scale", From.NEAR, 2.0, SCALE, "weigh"))
    # id percepts: the draws of the scale's noise this test's seeds were chosen with
    robot = SimulatedRobot(
        world, np.random.default_rng(heavy), SensorNoise.perfect(), "r1_1", perception="ids"
    )
    robot.add_sensor(DataSensor.from_model(model, "mass"))
    rec = Recovery(robot, config=RecoveryConfig(mode=mode, noise=model), vocabulary=vocab)
    rep = rec.find("c1", "(and (shape c1 = cup) (color c1 = green) (mass c1 = heavy))")
    assert rep.recovered and rep.case == 2
    assert rep.status == "anchored", rep.reason
    assert _truth(robot, rep.detection) == f"cup_{heavy + 1}"
    assert any("(weigh " in p for p in rep.plans)
    if mode is Mode.PROBABILISTIC:
        assert rep.probability is not None and rep.probability >= 0.95


class _DarkRobot:
    """A simulated robot in a dark room: its camera sees shapes, not colours."""

    def __init__(self, robot: SimulatedRobot) -> None:
        self.robot = robot

    def __getattr__(self, name: str) -> object:
        return getattr(self.robot, name)

    def look(self, target: str | None = None) -> list[Percept]:
        out = []
        for p in self.robot.look(target):
            props = {k: v for k, v in p.properties.items() if k != "color"}
            out.append(
                Percept(
                    p.id,
                    p.modality,
                    props,
                    p.position,
                    p.covariance,
                    p.unobserved | {"color"},
                    p.viewpoint,
                    p.time,
                )
            )
        return out


@pytest.mark.open3d
def test_b_an_unobserved_colour_is_recovered_with_a_lamp() -> None:
    world = _cups_world([{}, {}, {}], ["blue", "red", "green"])
    model = SensorModel.default().with_(
        Observable("color", "lamp", From.NEAR, 1.0, Accuracy(0.97, 5), "light-up")
    )
    robot = SimulatedRobot(world, np.random.default_rng(4), SensorNoise.perfect(), "r1_1")
    robot.add_sensor(DataSensor.from_model(model, "color"))
    rec = Recovery(_DarkRobot(robot), config=RecoveryConfig(Mode.PROBABILISTIC, noise=model))  # type: ignore[arg-type]
    rep = rec.find("c1", "(and (shape c1 = cup) (color c1 = red))")
    assert rep.recovered and rep.status == "anchored", rep.reason
    assert _truth(robot, rep.detection) == "cup_2"
    assert any("(light-up " in p for p in rep.plans)


def test_d_a_secondary_percept_without_a_position_gives_a_valid_problem() -> None:
    desc = parse_description(
        "(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball))", primary="g1"
    )
    can = Percept("p1", properties={"shape": "garbage-can"}, position=[2.0, 1.0])
    ball = Percept("p2", properties={"shape": "ball"})  # seen, but not where
    situation = find_situation(desc, [can, ball])
    hset = formulate(situation, viewpoints=["r1", "r2"])
    problem = recovery_problem(
        hset, robot_at="r1", world_map=MapInfo(("r1", "r2"), lambda a, b: 1.0)
    )
    domain = recovery_domain(problem)
    result = plan(domain, problem)
    assert "(observe-near p1 p2)" in result.plan.to_text()
    assert result.success_probability == pytest.approx(1.0)


def test_a_fluent_no_sensor_observes_is_a_typed_error() -> None:
    from planning.errors import InvalidProblemError

    vocab = DEFAULT_VOCABULARY.extended(PropertySpec("mass", MASSES))
    desc = parse_description("(and (shape c1 = cup) (mass c1 = heavy))", vocab, primary="c1")
    cup = Percept("p1", properties={"shape": "cup"}, position=[1.0, 1.0])
    hset = formulate(find_situation(desc, [cup], vocab), vocab, viewpoints=["r1"])
    problem = recovery_problem(hset, robot_at="r1", world_map=MapInfo(("r1",), lambda a, b: 1.0))
    with pytest.raises(InvalidProblemError, match="mass is not observed by any sensor"):
        recovery_domain(problem)


@pytest.fixture
def no_problem_parsing(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    import planning.parser as parser

    calls: list[str] = []

    def refuse(*args: object, **kwargs: object) -> object:
        calls.append(str(args[:1])[:60])
        raise AssertionError("a ptl-problem text was parsed during a recovery")

    monkeypatch.setattr(parser._ProblemReader, "problem", refuse)
    return calls


@pytest.mark.open3d
def test_no_ptl_text_is_parsed_during_a_recovery(no_problem_parsing: list[str]) -> None:
    from sensors.scenarios import make_scenario

    for family, seed in (("c2", 4), ("a", 11)):
        sc = make_scenario(family, 3 if family == "a" else None, np.random.default_rng(seed))
        rep = Recovery(sc.robot, config=RecoveryConfig(Mode.PROBABILISTIC)).find(
            sc.symbol, sc.description
        )
        assert rep.recovered and rep.status == "anchored", rep.reason
        assert len(rep.planning_times) >= 1
    assert no_problem_parsing == []


def test_problems_print_and_read_back_equal() -> None:
    """``parse(format(problem)) == problem`` for a recovery problem (the replay path)."""
    desc = parse_description(
        "(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball) (mark b1 = t))",
        primary="g1",
    )
    percepts = [
        Percept("pi1", properties={"shape": "garbage-can"}, position=[2.0, 1.0]),
        Percept("pi2", properties={"shape": "ball"}, position=[2.3, 1.1]),
    ]
    hset = formulate(find_situation(desc, percepts), viewpoints=["r1_2", "r1_3", "r1_4"])
    places = ("r1_1", "r1_2", "r1_3", "r1_4")
    problem = recovery_problem(
        hset, robot_at="r1_1", world_map=MapInfo(places, lambda a, b: 1.0 + 0.1 * (a < b))
    )
    domain = recovery_domain(problem)
    back = parse_problem(format_problem(problem), "<replay>", domain)
    assert back == problem
    assert plan(domain, back).plan == plan(domain, problem).plan


def test_planner_record_and_simulator_read_the_same_numbers() -> None:
    """One sensor model: the planner's outcome weights, the gtsam factors, the simulator's noise."""
    model = SensorModel.default().with_(mark=Detection(0.8, 0.05), odor=Accuracy(0.85, 5))
    # the simulator's defaults are the default model's numbers
    default = SensorModel.default()
    sim = SensorNoise()
    mark = default["mark"].likelihood
    assert isinstance(mark, Detection)
    assert (sim.mark_detect_prob, sim.false_mark_rate) == (mark.detection, mark.false_alarm)
    odor = default["odor"].likelihood
    assert isinstance(odor, Accuracy) and sim.enose_accuracy == odor.accuracy
    presence = default["presence"].likelihood
    assert isinstance(presence, Detection) and sim.miss_rate == pytest.approx(
        1 - presence.detection
    )
    assert SensorNoise.from_model(default) == sim
    worse = SensorNoise.from_model(model)  # a simulator whose true noise is another model's
    assert (worse.mark_detect_prob, worse.false_mark_rate, worse.enose_accuracy) == (
        0.8,
        0.05,
        0.85,
    )
    # the planner's noisy outcome weights for a look at a mark that faces the robot
    seen = Observation("mark!", ("pi2",), "t")
    reports = dict(model.reports((seen,), {}))
    missed = Observation("mark!", ("pi2",), "f")
    assert reports == {(seen,): 0.8, (missed,): pytest.approx(0.2)}
    # the gtsam record's factor for the same look
    desc = parse_description("(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball)"
                             " (mark b1 = t))", primary="g1")  # fmt: skip
    percepts = [
        Percept("pi1", properties={"shape": "garbage-can"}, position=[2.0, 1.0]),
        Percept("pi2", properties={"shape": "ball"}, position=[2.3, 1.1]),
    ]
    views = ["r1_2", "r1_3", "r1_4"]
    hset = formulate(find_situation(desc, percepts), viewpoints=views)
    record = BeliefRecord(hset, views, model)
    found = record.factor(Observation("mark!", ("pi2",), "t"), "r1_2")
    assert found is not None
    factor, z = found
    lik = factor.gtsam_likelihood(record.belief.registry, z)
    # (mark-visible-from pi2) over r1_2 r1_3 r1_4 f: seen with 0.8 from r1_2, else 0.05
    assert lik.tolist() == pytest.approx([0.8, 0.05, 0.05, 0.05])
    # and the compiled planning problem uses the same table
    problem = recovery_problem(
        hset, robot_at="r1_2", world_map=MapInfo(("r1_1", *views), lambda a, b: 1.0)
    )
    compiled = CompiledProblem(recovery_domain(problem), problem, noise=model)
    ga = compiled.known(compiled.initial_known).by_name[("look-at", "pi2")]
    t_row = ga.prob_table[list(ga.observations).index((seen,))]
    vis = [compiled.table.situation(i).get(("mark-visible-from", ("pi2",)), "f")
           for i in range(compiled.n_worlds)]  # fmt: skip
    assert {round(float(p), 12) for p, v in zip(t_row, vis, strict=True) if v == "r1_2"} == {0.8}
    assert {round(float(p), 12) for p, v in zip(t_row, vis, strict=True) if v != "r1_2"} == {0.05}


def _touching_world(first_touches: bool) -> World:
    """Two cans, each with a ball beside it; one ball touches its can, the other stands 25 cm off.

    The contact is seen only side-on, from the places r2_* and r3_* beside each pair.
    """
    from sensors.objects import get_kind

    rc, rb = get_kind("garbage-can").footprint_radius, get_kind("ball").footprint_radius
    w = World([Room("r1", 0.0, 0.0, 6.0, 5.0)], [Place("r1_1", 0.6, 2.5, 0.0)])
    d = math.radians(50)
    gaps = (0.01, 0.25) if first_touches else (0.25, 0.01)
    for i, (y, gap) in enumerate(zip((1.4, 3.6), gaps, strict=True)):
        c = np.array([3.0, y])
        w.add_object(WorldObject(f"can_{i + 1}", "garbage-can", c[0], c[1], 0.0, "green"))
        off = (rc + rb + gap) * np.array([math.cos(d), math.sin(d) * (1 if i == 0 else -1)])
        w.add_object(WorldObject(f"ball_{i + 1}", "ball", c[0] + off[0], c[1] + off[1], 0.0, "red"))
        n = np.array([-off[1], off[0]]) / np.linalg.norm(off)
        contact = c + off * rc / (rc + rb + gap)
        for s, tag in ((1, 1), (-1, 2)):
            p = contact + s * 1.3 * n
            if 0.3 < p[0] < 5.7 and 0.3 < p[1] < 4.7:
                w.add_place(Place(f"r{i + 2}_{tag}", p[0], p[1], math.atan2(*(contact - p)[::-1])))
    return w


@pytest.mark.open3d
@pytest.mark.parametrize("first_touches", [True, False])
def test_c_touching_seen_only_side_on_tells_two_cans_apart(first_touches: bool) -> None:
    """(c) the paper's relation "not observable from the current view": ``touching``."""
    world = _touching_world(first_touches)
    robot = SimulatedRobot(world, np.random.default_rng(1), SensorNoise.perfect(), "r1_1")
    rec = Recovery(robot, config=RecoveryConfig(Mode.PROBABILISTIC))
    rep = rec.find("g1", "(and (shape g1 = garbage-can) (touching g1 b1 = t) (shape b1 = ball))")
    assert rep.recovered and rep.case == 2
    assert rep.status == "anchored", rep.reason
    assert _truth(robot, rep.detection) == ("can_1" if first_touches else "can_2")
    assert any("(observe-touching " in p for p in rep.plans)
    assert rep.probability is not None and rep.probability >= 0.95


def _bottles_facing_the_wall(marked: int) -> World:
    """Two red gas bottles whose mark (on one of them) faces the wall: no place sees it."""
    from sensors import Mark

    w = World([Room("r1", 0.0, 0.0, 6.0, 5.0)], [Place("r1_1", 0.6, 2.5, 0.0)])
    for i, y in enumerate((1.5, 3.5)):
        mark = Mark(0.0) if i == marked else None
        w.add_object(WorldObject(f"bottle_{i + 1}", "gas-bottle", 3.0, y, 0.0, "red", mark))
        w.add_place(Place(f"r1_{i + 2}", 2.62, y, 0.0))
    return w


@pytest.mark.open3d
@pytest.mark.parametrize("marked", [0, 1])
def test_turning_a_bottle_exposes_a_mark_no_place_sees(marked: int) -> None:
    """A causal effect on hidden state, planned and executed in the simulator: (rotate ?y)."""
    desc = "(and (shape b1 = gas-bottle) (color b1 = red) (mark b1 = t))"
    reports = {}
    for turn in (False, True):
        robot = SimulatedRobot(
            _bottles_facing_the_wall(marked),
            np.random.default_rng(3),
            SensorNoise.perfect(),
            "r1_1",
        )
        rec = Recovery(robot, config=RecoveryConfig(Mode.PROBABILISTIC, turn_objects=turn))
        reports[turn] = (robot, rec.find("b1", desc))
    robot, still = reports[False]
    assert still.status == "not-found"  # touring cannot see a mark that faces the wall
    assert still.record_probability == still.probability  # the gtsam record decided
    robot, turned = reports[True]
    assert turned.status == "anchored", turned.reason
    assert _truth(robot, turned.detection) == f"bottle_{marked + 1}"
    assert any(line.startswith("turn ") for line in turned.log)
    assert any("(rotate " in p for p in turned.plans)
    # the turn changed hidden state: the record stopped, and the numpy progression went on
    # from its posterior through the effect and decided
    assert turned.record_probability is None
    assert turned.probability is not None and turned.probability >= 0.95


@pytest.mark.open3d
@pytest.mark.parametrize(("proven", "error"), [(True, None), (False, "NoPlanError")])
def test_a_proven_no_plan_is_the_loops_decision_and_a_depth_limit_is_an_error(
    monkeypatch: pytest.MonkeyPatch, proven: bool, error: str | None
) -> None:
    """NoPlanError.proven: no observation can ever tell the candidates apart (the loop's
    decision, a clean failure), or the search only found none within its depth (an error)."""
    import planning.recovery.loop as loop
    from planning import NoPlanError
    from sensors.scenarios import make_scenario

    def no_plan(*args: object, **kwargs: object) -> None:
        raise NoPlanError("no plan", proven=proven)

    monkeypatch.setattr(loop, "solve", no_plan)
    sc = make_scenario("a", 3, np.random.default_rng(11))
    rep = Recovery(sc.robot).find(sc.symbol, sc.description)
    assert rep.status == "failed"
    assert (rep.error or "").split(":")[0] == (error or "")
    assert ("no available observation resolves it" in rep.reason) is proven
