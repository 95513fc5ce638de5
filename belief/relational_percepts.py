"""The percepts a hypothesis set talks about, read from its relational candidates."""

from __future__ import annotations

from collections.abc import Iterator
from typing import TYPE_CHECKING

from anchoring.percept import Percept
from anchoring.relational import RelationalCandidate

if TYPE_CHECKING:
    from belief.hypothesis_set import HypothesisSet

__all__ = ["percepts_of"]


def _walk(c: RelationalCandidate) -> Iterator[Percept]:
    yield c.percept
    for s in c.secondaries:
        for sub in s.candidates:
            yield from _walk(sub)


def percepts_of(hset: HypothesisSet) -> list[Percept]:
    """Every percept of every candidate (primary and secondaries), first-seen order."""
    seen: dict[str, Percept] = {}
    for ext in hset.candidates:
        for p in _walk(ext.candidate):
            seen.setdefault(p.id, p)
    return list(seen.values())
