"""The paper's worked example (§4): g1 near a ball with a mark, two cans with a ball each."""

from __future__ import annotations

from typing import Any

from anchoring import Percept, find_situation, parse_description
from belief import HypothesisSet, Viewpoints, formulate

PLACES = ("r1_2", "r1_3", "r1_4")
VIEW = Viewpoints(PLACES)


def paper_hset(viewpoints: Any = VIEW, **kw: Any) -> HypothesisSet:
    """The hypotheses h1-h3 of the paper's example, subdivided by where the mark is visible from."""
    d = parse_description(
        "(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball) (mark b1 = t))"
    )
    ps = [
        Percept("pi1", properties={"shape": "garbage-can"}, position=[0.0, 0.0]),
        Percept("pi2", properties={"shape": "ball"}, position=[0.4, 0.0]),
        Percept("pi3", properties={"shape": "garbage-can"}, position=[4.0, 0.0]),
        Percept("pi4", properties={"shape": "ball"}, position=[4.4, 0.0]),
    ]
    return formulate(find_situation(d, ps), viewpoints=viewpoints, **kw)
