"""Top-level plans: the tasks a robot carries out, some of which need anchors (paper §4-5).

A recovery happens "when the robot is executing some higher-level plan and
encounters one of the ambiguous but recoverable cases": the top-level plan is
halted, the recovery runs, and the plan resumes. The paper's experiment (d)
is such a plan: inspect three known garbage cans and return home, 15 steps
with 3 anchoring operations, up to 27 actions when recoveries happen.

A top-level plan is written in the paper's list style::

    ((move r1_2) (find g1) (go-near g1) (inspect g1)
     (move r1_3) (find g2) (go-near g2) (inspect g2)
     (move r1_1))

with the symbols' descriptions given separately. Tasks: ``move PLACE``,
``find SYMBOL``, ``reacquire SYMBOL``, ``go-near SYMBOL`` (to the place closest
to the anchored object), ``inspect SYMBOL`` (look at the anchored object).
An anchoring that fails halts the plan: the tasks after it are not executed,
and their anchorings count as failures, as the paper counts them. So does a
:class:`~planning.recovery.robot.RobotError` of the robot (its driver
failed): the plan halts with the error as its reason.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from anchoring.errors import ParseError
from anchoring.sexpr import Atom, SList, parse_one, render
from planning.errors import PlanningParseError
from planning.recovery.loop import Recovery, RecoveryReport
from planning.recovery.robot import RobotError

__all__ = ["TASKS", "Task", "TopLevelPlan", "TopLevelReport", "execute_top_level"]

TASKS = ("move", "find", "reacquire", "go-near", "inspect")


@dataclass(frozen=True, slots=True)
class Task:
    """One top-level step: ``(find g1)``."""

    kind: str
    arg: str

    def __str__(self) -> str:
        return f"({self.kind} {self.arg})"


@dataclass(frozen=True, slots=True)
class TopLevelPlan:
    """A sequence of tasks."""

    tasks: tuple[Task, ...]

    @classmethod
    def parse(cls, text: str, source: str = "<plan>") -> TopLevelPlan:
        """Read ``((move r1_2) (find g1) ...)``; errors name the line and column."""
        try:
            node = parse_one(text, source, "a top-level plan")
        except PlanningParseError:
            raise
        except ParseError as e:
            raise PlanningParseError(e.reason, e.source, e.line, e.column) from None
        if not isinstance(node, SList):
            raise PlanningParseError(
                f"expected a list of tasks, found {render(node, 80)}",
                source,
                node.line,
                node.column,
            )
        tasks = []
        for item in node.items:
            if (
                not isinstance(item, SList)
                or len(item) != 2
                or not all(isinstance(x, Atom) for x in item.items)
                or item.head() not in TASKS
            ):
                raise PlanningParseError(
                    f"expected a task ({' | '.join(TASKS)} NAME), found {render(item, 80)}",
                    source,
                    item.line,
                    item.column,
                )
            tasks.append(Task(str(item.items[0]), str(item.items[1])))
        return cls(tuple(tasks))

    @property
    def anchorings(self) -> int:
        """Number of anchoring operations (find and reacquire tasks)."""
        return sum(t.kind in ("find", "reacquire") for t in self.tasks)

    def __str__(self) -> str:
        return "(" + " ".join(str(t) for t in self.tasks) + ")"


@dataclass
class TopLevelReport:
    """What executing a top-level plan did."""

    anchorings: list[RecoveryReport] = field(default_factory=list)
    actions: int = 0
    completed: bool = False
    halted_at: str = ""
    log: list[str] = field(default_factory=list)


def _move(rec: Recovery, place: str, report: TopLevelReport, tries: int = 3) -> bool:
    for _ in range(tries):
        try:
            rep = rec.robot.move_to(place)
        except RobotError as e:  # the robot's driver failed: it cannot get there
            report.log.append(f"move to {place} failed: the robot failed: {e}")
            return False
        report.actions += 1
        rec.ctx.cost += float(rep.cost)
        if rep.ok:
            return True
        report.log.append(f"move to {place} failed: {rep.reason}")
    return False


def execute_top_level(
    plan: TopLevelPlan, recovery: Recovery, descriptions: Mapping[str, str]
) -> TopLevelReport:
    """Execute ``plan``, recovering from anchoring failures as they arise.

    Parameters
    ----------
    plan : TopLevelPlan
        The tasks.
    recovery : Recovery
        Anchoring with recovery on the robot.
    descriptions : mapping of str to str
        The description of every symbol the plan finds.
    """
    report = TopLevelReport()
    robot = recovery.robot
    for task in plan.tasks:
        if task.kind == "move":
            if not _move(recovery, task.arg, report):
                report.halted_at = f"{task}: the robot could not get there"
                return report
        elif task.kind in ("find", "reacquire"):
            if task.kind == "find":
                if task.arg not in descriptions:
                    raise PlanningParseError(
                        f"{task}: no description given for {task.arg}", "<plan>", 0, 0
                    )
                rep = recovery.find(task.arg, descriptions[task.arg])
            else:
                rep = recovery.reacquire(task.arg)
            report.anchorings.append(rep)
            report.actions += 1 + rep.actions
            report.log.append(f"{task}: {rep.status} {rep.percept or ''} ({rep.actions} actions)")
            if rep.status != "anchored":
                report.halted_at = f"{task}: {rep.status} ({rep.reason})"
                return report
        elif task.kind == "go-near":
            anchor = recovery.store[task.arg]
            pos = anchor.position()
            if pos is None:
                report.halted_at = f"{task}: the anchor has no position"
                return report
            target = min(
                robot.places,
                key=lambda n: float(np.hypot(*(np.asarray(robot.place_position(n)) - pos[0][:2]))),
            )
            if robot.at != target and not _move(recovery, target, report):
                report.halted_at = f"{task}: could not reach {target}"
                return report
        elif task.kind == "inspect":
            anchor = recovery.store[task.arg]
            known = anchor.percept.id in recovery.ctx.percepts
            try:
                view = recovery.ctx.look(anchor.percept.id if known else None)
            except RobotError as e:  # the robot's driver failed: the plan halts with its reason
                report.halted_at = f"{task}: the robot failed: {e}"
                return report
            report.actions += 1
            seen = any(p.id == anchor.percept.id for p in view)
            report.log.append(f"{task}: {'in view' if seen else 'not in view'}")
    report.completed = True
    return report
