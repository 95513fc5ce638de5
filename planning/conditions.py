"""Belief-level tests: compiled formulas evaluated on a weight vector.

Paper §4: preconditions such as ``(nec (anchor ?s = ?x))`` and goals such as
``(exists (?x) (nec (anchor g1 = ?x)))`` are conditions on the belief state.
:mod:`planning.grounding` compiles them, for one known state and binding,
into a small tree of these tests over boolean world masks; evaluating one is a
dot product (or a masked maximum) per modality.

* ``nec F``: ``P(F) >= c`` (probabilistic) or ``N(F) = 1 - Pi(not F) >= c``
  (possibilistic), with ``c`` the confidence threshold (default 1: ``F``
  holds in every situation with non-zero weight).
* ``poss F``: ``P(F) > 0`` or ``Pi(F) > 0``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from belief.worlds import BoolArray, FloatArray, Semantics

__all__ = [
    "AndTest",
    "AnyNecTest",
    "BeliefTest",
    "ConstTest",
    "NecTest",
    "NotTest",
    "OrTest",
    "PossTest",
]

_TOL = 1e-9


@dataclass(frozen=True, slots=True, eq=False)
class ConstTest:
    """A test whose value does not depend on the belief."""

    value: bool

    def holds(self, w: FloatArray) -> bool:
        """The test's value."""
        return self.value

    def content(self, w: FloatArray) -> BoolArray | None:
        """No constraint on the worlds (``None`` means every world)."""
        return None


@dataclass(frozen=True, slots=True, eq=False)
class NecTest:
    """``nec F`` for the world mask of ``F``."""

    mask: BoolArray
    semantics: Semantics
    confidence: float

    def holds(self, w: FloatArray) -> bool:
        """Whether ``F`` is necessary (at the confidence threshold) under ``w``."""
        if self.semantics is Semantics.PROBABILISTIC:
            return float(w[self.mask].sum()) >= self.confidence - _TOL
        rest = w[~self.mask]
        pi_not = float(rest.max()) if rest.size else 0.0
        return 1.0 - pi_not >= self.confidence - _TOL

    def content(self, w: FloatArray) -> BoolArray | None:
        """The worlds where ``F`` holds."""
        return self.mask


@dataclass(frozen=True, slots=True, eq=False)
class PossTest:
    """``poss F`` for the world mask of ``F``."""

    mask: BoolArray
    semantics: Semantics

    def holds(self, w: FloatArray) -> bool:
        """Whether some world with non-zero weight satisfies ``F``."""
        return bool(np.any(w[self.mask] > 1e-12))

    def content(self, w: FloatArray) -> BoolArray | None:
        """The worlds where ``F`` holds."""
        return self.mask


@dataclass(frozen=True, slots=True, eq=False)
class AndTest:
    """Conjunction of tests."""

    items: tuple[BeliefTest, ...]

    def holds(self, w: FloatArray) -> bool:
        """All items hold."""
        return all(t.holds(w) for t in self.items)

    def content(self, w: FloatArray) -> BoolArray | None:
        """The intersection of the items' contents."""
        out: BoolArray | None = None
        for t in self.items:
            m = t.content(w)
            if m is not None:
                out = m if out is None else out & m
        return out


@dataclass(frozen=True, slots=True, eq=False)
class OrTest:
    """Disjunction of tests (an expanded ``exists``: the first true item is the witness)."""

    items: tuple[BeliefTest, ...]

    def holds(self, w: FloatArray) -> bool:
        """Some item holds."""
        return any(t.holds(w) for t in self.items)

    def content(self, w: FloatArray) -> BoolArray | None:
        """The content of the witness: the first item that holds (else of none)."""
        for t in self.items:
            if t.holds(w):
                return t.content(w)
        return np.zeros(w.shape[0], dtype=bool)


@dataclass(frozen=True, slots=True, eq=False)
class AnyNecTest:
    """A disjunction of ``nec`` tests (an expanded ``(exists (?x) (nec F))``), vectorized.

    ``matrix[i]`` is the float mask of the ``i``-th item: one matrix-vector
    product tests every witness at once.
    """

    matrix: FloatArray
    masks: tuple[BoolArray, ...]
    semantics: Semantics
    confidence: float

    def _values(self, w: FloatArray) -> FloatArray:
        if self.semantics is Semantics.PROBABILISTIC:
            out: FloatArray = self.matrix @ w
            return out
        pi_not = ((1.0 - self.matrix) * w).max(axis=1)
        res: FloatArray = 1.0 - pi_not
        return res

    def holds(self, w: FloatArray) -> bool:
        """Some item is necessary under ``w``."""
        return bool((self._values(w) >= self.confidence - _TOL).any())

    def content(self, w: FloatArray) -> BoolArray | None:
        """The content of the first item that holds (the witness)."""
        ok = np.flatnonzero(self._values(w) >= self.confidence - _TOL)
        if ok.size == 0:
            return np.zeros(w.shape[0], dtype=bool)
        return self.masks[int(ok[0])]


def any_nec(items: tuple[NecTest, ...]) -> AnyNecTest:
    """Stack ``nec`` tests of one semantics and confidence into an :class:`AnyNecTest`."""
    m = np.array([t.mask for t in items], dtype=np.float64)
    return AnyNecTest(m, tuple(t.mask for t in items), items[0].semantics, items[0].confidence)


@dataclass(frozen=True, slots=True, eq=False)
class NotTest:
    """Negation of a test."""

    item: BeliefTest

    def holds(self, w: FloatArray) -> bool:
        """The item does not hold."""
        return not self.item.holds(w)

    def content(self, w: FloatArray) -> BoolArray | None:
        """No objective content (every world)."""
        return None


BeliefTest = ConstTest | NecTest | PossTest | AndTest | OrTest | AnyNecTest | NotTest

TRUE = ConstTest(True)
FALSE = ConstTest(False)


def monotone(t: BeliefTest) -> bool:
    """True when a test that holds on a support also holds on every sub-support.

    ``nec`` tests in the strict semantics (confidence 1) and their
    conjunctions and disjunctions are monotone; ``poss`` and negation are not.
    """
    if isinstance(t, ConstTest):
        return True
    if isinstance(t, NecTest | AnyNecTest):
        return t.confidence >= 1.0 - _TOL
    if isinstance(t, AndTest | OrTest):
        return all(monotone(x) for x in t.items)
    return False
