"""The anchoring-recovery application on top of the general planner (paper §4, the five steps).

* :mod:`planning.recovery.domain`: the recovery domain;
* :mod:`planning.recovery.formulation`: recovery problems from the hypotheses of
  :func:`belief.formulate` and the robot's map;
* :mod:`planning.recovery.executor`: conditional plans executed on a robot;
* :mod:`planning.recovery.loop`: the recovery loop (detect, formulate, plan,
  execute, resume) and its configuration;
* :mod:`planning.recovery.toplevel`: top-level plans whose tasks need anchors;
* :mod:`planning.recovery.robot`: the :class:`Robot` protocol a robot implements.

The general planner (the rest of :mod:`planning`) never imports this package.

It is also the one import path for a robot's program (the README's "Your own
robot"): besides its own names it gives the anchoring module's
:class:`~anchoring.AnchorStore`, :class:`~anchoring.Percept` and
:func:`~anchoring.parse_description`, the belief's :func:`~belief.formulate` and
:class:`~belief.sensor_model.SensorModel`, and the planner's
:func:`~planning.search.plan`.
"""

from anchoring import AnchorStore, Percept, parse_description
from belief import formulate
from belief.sensor_model import SensorModel
from planning.recovery.domain import anchoring_domain
from planning.recovery.executor import (
    ExecutionContext,
    ExecutionResult,
    Executor,
    TaskRegistry,
    Unforeseen,
    default_registry,
)
from planning.recovery.formulation import MapInfo, recovery_domain, recovery_problem
from planning.recovery.loop import Mode, Recovery, RecoveryConfig, RecoveryReport
from planning.recovery.robot import MalformedReportError, MoveReport, Robot, RobotError
from planning.recovery.toplevel import TopLevelPlan, TopLevelReport, execute_top_level
from planning.search import PlanResult, plan

__all__ = [
    "AnchorStore",
    "ExecutionContext",
    "ExecutionResult",
    "Executor",
    "MalformedReportError",
    "MapInfo",
    "Mode",
    "MoveReport",
    "Percept",
    "PlanResult",
    "Recovery",
    "RecoveryConfig",
    "RecoveryReport",
    "Robot",
    "RobotError",
    "SensorModel",
    "TaskRegistry",
    "TopLevelPlan",
    "TopLevelReport",
    "Unforeseen",
    "anchoring_domain",
    "default_registry",
    "execute_top_level",
    "formulate",
    "parse_description",
    "plan",
    "recovery_domain",
    "recovery_problem",
]
