"""A robot's own error is a clean failure with its reason; any other exception is not caught.

``planning.recovery.robot``: :class:`RobotError` (the robot's driver failed), the boundary
check of every report (:func:`checked_report`), and how the loop and the top-level plans
treat a robot that raises.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from anchoring.errors import AnchoringError
from anchoring.percept import Percept
from planning.recovery import (
    MalformedReportError,
    Mode,
    Recovery,
    RecoveryConfig,
    RobotError,
    TopLevelPlan,
    execute_top_level,
)
from planning.recovery.robot import checked_report


def test_a_report_with_two_detections_under_one_id_is_refused() -> None:
    a = Percept("d1", "vision", {"shape": "cup"}, [1.0, 2.0])
    b = Percept("d1", "vision", {"shape": "ball"}, [3.0, 2.0])
    smelt = Percept("d1", "olfaction", {"odor": "ethanol"})
    assert checked_report(iter([a, smelt])) == [a, smelt]  # one object, two sensors: fine
    with pytest.raises(
        MalformedReportError,
        match=r"^the camera reported two percepts under one id in one report: d1 \(vision\)$",
    ):
        checked_report([a, smelt, b], "camera")
    with pytest.raises(MalformedReportError, match="reported str 'd1', not a Percept"):
        checked_report([a, "d1"])  # type: ignore[list-item]
    assert issubclass(MalformedReportError, RobotError)
    assert not issubclass(RobotError, AnchoringError)  # not the library's error


class Breaking:
    """A robot whose ``failing`` method raises ``error`` from its ``at_call``-th call on."""

    def __init__(self, robot: Any, failing: str, at_call: int, error: Exception) -> None:
        self.robot, self.failing, self.at_call, self.error = robot, failing, at_call, error
        self.calls = 0

    def __getattr__(self, name: str) -> Any:
        attr = getattr(self.__dict__["robot"], name)
        if name != self.failing:
            return attr

        def call(*args: Any, **kwargs: Any) -> Any:
            self.calls += 1
            if self.calls >= self.at_call:
                raise self.error
            return attr(*args, **kwargs)

        return call


def _scenario(family: str, n: int | None, seed: int) -> Any:
    from sensors.scenarios import make_scenario

    return make_scenario(family, n, np.random.default_rng(seed))


def _find(robot: Any, sc: Any, mode: Mode = Mode.PROBABILISTIC) -> Any:
    return Recovery(robot, config=RecoveryConfig(mode=mode)).find(sc.symbol, sc.description)


@pytest.mark.open3d
@pytest.mark.parametrize("mode", list(Mode))
def test_a_robot_error_ends_the_anchoring_as_a_failure_with_its_reason(mode: Mode) -> None:
    # the first look (before any recovery), and a sniff inside the recovery plan (a2: cups
    # told apart by their odour)
    for failing, at_call in (("look", 1), ("smell", 1)):
        sc = _scenario("a", 2, seed=3)
        robot = Breaking(sc.robot, failing, at_call, RobotError("the driver lost the device"))
        rep = _find(robot, sc, mode)
        assert robot.calls >= 1, failing
        assert rep.status == "failed" and rep.percept is None
        assert rep.reason == "the robot failed: the driver lost the device"
        assert rep.error is None  # a decision of the robot's, not an error of the library
        assert rep.log[-1] == rep.reason


@pytest.mark.open3d
def test_any_other_exception_from_the_robot_is_not_caught() -> None:
    """An exception that is not a RobotError (say, a bug in a driver or in the library's
    simulator) leaves the loop: the runner records it as an internal error."""
    for failing in ("look", "smell"):
        sc = _scenario("a", 2, seed=3)
        robot = Breaking(sc.robot, failing, 1, ZeroDivisionError("a bug"))
        with pytest.raises(ZeroDivisionError, match="a bug"):
            _find(robot, sc)


@pytest.mark.open3d
def test_a_robot_error_halts_a_top_level_plan_with_its_reason() -> None:
    sc = _scenario("c2", None, seed=2)
    plan = TopLevelPlan.parse(f"((find {sc.symbol}) (inspect {sc.symbol}) (move r1_2))")
    descriptions = {sc.symbol: sc.description}
    # the plan's looks: the last one is the inspection's
    counting = Breaking(sc.robot, "look", 10**9, RobotError("unused"))
    rep = execute_top_level(plan, Recovery(counting), descriptions)
    assert rep.completed and rep.anchorings[0].status == "anchored"
    looks = counting.calls

    sc = _scenario("c2", None, seed=2)
    robot = Breaking(sc.robot, "look", looks, RobotError("no frame"))
    rep = execute_top_level(plan, Recovery(robot), descriptions)
    assert rep.anchorings[0].status == "anchored" and not rep.completed
    assert rep.halted_at == f"(inspect {sc.symbol}): the robot failed: no frame"

    sc = _scenario("c2", None, seed=2)
    robot = Breaking(sc.robot, "move_to", 1, RobotError("motor fault"))
    rep = execute_top_level(TopLevelPlan.parse("((move r1_2))"), Recovery(robot), {})
    assert rep.halted_at == "(move r1_2): the robot could not get there"
    assert rep.log == ["move to r1_2 failed: the robot failed: motor fault"]
