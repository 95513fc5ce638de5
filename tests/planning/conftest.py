from __future__ import annotations

from pathlib import Path

import pytest

from planning.domain import Domain
from planning.parser import load_domain, load_problem
from planning.problem import Problem

ROOT = Path(__file__).resolve().parents[2]
DOMAIN = ROOT / "planning" / "domains" / "anchoring.ptl"
MARK = ROOT / "planning" / "problems" / "mark_example.ptl"

PAPER_PLAN = """((move r1_2) (look-at pi2)
 (cond
  ((mark! pi2 = f) (move r1_3) (look-at pi2)
   (cond
    ((mark! pi2 = f) (move r1_4) (look-at pi2)
     (cond
      ((mark! pi2 = t) (anchor g1 pi1) :success)
      ((mark! pi2 = f) (anchor g1 f) :fail)))
    ((mark! pi2 = t) (anchor g1 pi1) :success)))
  ((mark! pi2 = t) (anchor g1 pi1) :success)))"""


@pytest.fixture(scope="session")
def domain() -> Domain:
    return load_domain(DOMAIN)


@pytest.fixture(scope="session")
def mark_problem(domain: Domain) -> Problem:
    return load_problem(MARK, domain)
