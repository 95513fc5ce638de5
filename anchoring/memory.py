"""What the robot has seen of each perceived object, across looks (paper §2, Track / Reacquire).

A recovery looks at the same objects several times (from several places,
with several sensors). :class:`PerceptMemory` keeps one percept per perceived
object, fused with :meth:`Percept.merged`, the library's one merge rule: each
property's distribution is the average over the looks that observed it, a
viewpoint-dependent property (the mark) keeps its newest report, and the
newest position wins.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from dataclasses import replace

from anchoring._typing import FloatArray
from anchoring.percept import Percept
from anchoring.relational import merge_percepts
from anchoring.vocabulary import DEFAULT_VOCABULARY, Vocabulary

__all__ = ["PerceptMemory"]


class PerceptMemory(Mapping[str, Percept]):
    """Percepts by id, each the fusion of every report of that perceived object.

    Parameters
    ----------
    vocabulary : Vocabulary
        Says which properties are viewpoint-dependent (their newest report wins).

    Examples
    --------
    >>> from anchoring import Percept
    >>> mem = PerceptMemory()
    >>> _ = mem.see([Percept("pi1", properties={"color": "green"}, time=1.0)])
    >>> _ = mem.see([Percept("pi1", properties={"color": "olive"}, time=2.0)])
    >>> dict(mem["pi1"].properties["color"])
    {'green': 0.5, 'olive': 0.5}
    """

    def __init__(self, vocabulary: Vocabulary = DEFAULT_VOCABULARY) -> None:
        self.vocabulary = vocabulary
        self._percepts: dict[str, Percept] = {}
        self._counts: dict[tuple[str, str], int] = {}
        self._newest = frozenset(
            name for name, spec in vocabulary.properties.items() if spec.viewpoint_dependent
        )

    def see(self, percepts: Iterable[Percept]) -> set[str]:
        """Fuse one look's percepts (several sensors' reports of one id are merged first).

        Returns the ids seen for the first time.
        """
        fresh = set()
        for p in merge_percepts(percepts):
            old = self._percepts.get(p.id)
            if old is None:
                fresh.add(p.id)
                self._percepts[p.id] = p
            else:
                weights = {n: float(self._counts.get((p.id, n), 1)) for n in old.properties}
                self._percepts[p.id] = old.merged(p, weights=weights, newest=self._newest)
            for name in p.properties:
                key = (p.id, name)
                self._counts[key] = self._counts.get(key, 0) + 1
        return fresh

    def place(self, pid: str, position: FloatArray, covariance: FloatArray) -> None:
        """Set the fused position of ``pid`` (a tracker's estimate replaces the newest report)."""
        self._percepts[pid] = replace(self._percepts[pid], position=position, covariance=covariance)

    def observations(self, pid: str, name: str) -> int:
        """How many reports of property ``name`` of ``pid`` are fused so far."""
        return self._counts.get((pid, name), 0)

    def drop(self, pid: str) -> None:
        """Forget one perceived object (it was a false detection, or it is gone)."""
        self._percepts.pop(pid, None)
        for key in [k for k in self._counts if k[0] == pid]:
            del self._counts[key]

    def clear(self) -> None:
        """Forget everything (what was seen before an object went out of view may not hold)."""
        self._percepts.clear()
        self._counts.clear()

    def __getitem__(self, pid: str) -> Percept:
        return self._percepts[pid]

    def __iter__(self) -> Iterator[str]:
        return iter(self._percepts)

    def __len__(self) -> int:
        return len(self._percepts)

    def __repr__(self) -> str:
        return f"PerceptMemory({', '.join(self._percepts)})"
