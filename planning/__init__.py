"""Recovery planning for perceptual anchoring (Broxvall et al., AAAI 2005, §4).

* the ptl language: :func:`parse_domain`, :func:`parse_problem` (and ``load_*`` for files);
* the planner: :func:`plan` returns a :class:`PlanResult` with an expected-cost-optimal
  :class:`ConditionalPlan`; :func:`chance_constrained_plan` for a plan-level success threshold;
* plans in the paper's printed form: :func:`format_plan`, :func:`parse_plan`, :func:`evaluate`;
* :mod:`planning.recovery`, the anchoring-recovery application built on the planner
  (the recovery loop, the executor and the :class:`~planning.recovery.Robot` protocol).

The CLI is ``python -m planning plan DOMAIN PROBLEM``; see ``docs/planning.md``.
"""

from planning.chance import chance_constrained_plan
from planning.domain import ActionSchema, ControlRule, Domain
from planning.errors import (
    BudgetExceeded,
    InvalidConfigError,
    InvalidDomainError,
    InvalidProblemError,
    NoPlanError,
    PlanningError,
    PlanningParseError,
    UndefinedNameError,
)
from planning.grounding import CompiledProblem
from planning.parser import load_domain, load_problem, parse_domain, parse_formula, parse_problem
from planning.plan import Branch, ConditionalPlan, InvalidPlanError, PlanEvaluation, evaluate
from planning.plan_text import format_plan, parse_plan
from planning.problem import Fact, Hypothesis, Problem, format_problem, problem_from_worlds
from planning.reference import reference_plan
from planning.search import Planner, PlanResult, SearchStats, plan, solve

__all__ = [
    "ActionSchema",
    "Branch",
    "BudgetExceeded",
    "CompiledProblem",
    "ConditionalPlan",
    "ControlRule",
    "Domain",
    "Fact",
    "Hypothesis",
    "InvalidConfigError",
    "InvalidDomainError",
    "InvalidPlanError",
    "InvalidProblemError",
    "NoPlanError",
    "PlanEvaluation",
    "PlanResult",
    "Planner",
    "PlanningError",
    "PlanningParseError",
    "Problem",
    "SearchStats",
    "UndefinedNameError",
    "chance_constrained_plan",
    "evaluate",
    "format_plan",
    "format_problem",
    "load_domain",
    "load_problem",
    "parse_domain",
    "parse_formula",
    "parse_plan",
    "parse_problem",
    "plan",
    "problem_from_worlds",
    "reference_plan",
    "solve",
]
