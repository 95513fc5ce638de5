"""Ties go to the first declared action and object; the Robot protocol."""

from __future__ import annotations

from dataclasses import dataclass

from planning.parser import parse_problem
from planning.recovery.robot import MoveReport, Robot
from planning.search import plan

from .conftest import MARK


def test_ties_follow_object_declaration_order(domain):
    text = MARK.read_text().replace(
        ":objects (r1_1 r1_2 r1_3 r1_4", ":objects (r1_1 r1_4 r1_3 r1_2"
    )
    res = plan(domain, parse_problem(text, "reordered.ptl", domain))
    moves = [a for a in res.plan if a[0] == "move"]
    assert moves == [("move", "r1_4"), ("move", "r1_3"), ("move", "r1_2")]
    assert res.expected_cost == 4.5


def test_same_input_same_plan(domain, mark_problem):
    texts = {plan(domain, mark_problem).plan.to_text() for _ in range(3)}
    assert len(texts) == 1


@dataclass(frozen=True)
class _Report:
    target: str
    reached: str | None
    cost: float
    ok: bool
    reason: str = ""


class _FakeRobot:
    places = ("r1_1", "r1_2")
    at: str | None = "r1_1"
    clock = 0.0

    def move_to(self, place: str) -> _Report:
        self.at = place
        return _Report(place, place, 1.0, True)

    def look(self, target: str | None = None) -> list:
        return []

    def smell(self, target: str) -> None:
        return None

    def sense(self, sensor: str, name: str, targets: tuple[str, ...]) -> None:
        return None

    def turn_object(self, target: str) -> bool:
        return False

    def distance(self, a: str, b: str) -> float:
        return 0.0 if a == b else 1.0

    def place_position(self, name: str) -> tuple[float, float]:
        return (float(self.places.index(name)), 0.0)

    def believed_pose(self) -> tuple[float, float, float]:
        return (0.0, 0.0, 0.0)


def test_robot_protocol():
    r = _FakeRobot()
    assert isinstance(r, Robot)
    assert isinstance(r.move_to("r1_2"), MoveReport)
    assert not isinstance(object(), Robot)


def test_problem_from_worlds_equals_the_file(domain, mark_problem):
    from belief.worlds import WorldTable
    from planning.problem import problem_from_worlds

    sits = [{f.key: f.value for f in h.facts} for h in mark_problem.hypotheses]
    table = WorldTable.from_situations(
        sits, [h.weight for h in mark_problem.hypotheses], [h.name for h in mark_problem.hypotheses]
    )
    known = {f.key: f.value for f in mark_problem.init}
    p = problem_from_worlds("w", table, known, mark_problem.objects, mark_problem.goal)
    a, b = plan(domain, p), plan(domain, mark_problem)
    assert a.plan == b.plan
    assert a.expected_cost == b.expected_cost
