"""The planner's compiled belief state: a fixed table of worlds and weight vectors.

Paper §4 ("Recovery Planning for Anchoring"): a belief state is a set of
hypotheses about the actual state of the world, each with a degree
(a probability, or a possibility in the possibilistic semantics); an
observation splits it into new, more informative belief states.

Representation
--------------
The planner's inner loop must not copy gtsam graphs (DESIGN.md, "Engines"),
so a planning problem is compiled once into numpy data:

* a :class:`WorldTable`: every hypothesis is one *world*, an assignment of the
  *hidden* fluents (those whose value some hypothesis gives, e.g.
  ``(mark pi2)``, ``(mark-visible-from pi2)``, ``(anchor g1)``), interned as an
  ``int32`` matrix of shape ``(n_worlds, n_fluents)``;
* a belief is that fixed table plus a weight vector of shape ``(n_worlds,)``
  (zero where a world has been ruled out) plus the *known* part of the state,
  the dynamic fluents such as ``robot-at`` that effects change
  deterministically (an interned integer kept by the planner);
* an :class:`OutcomeTable` per ground action and known state, of shape
  ``(n_outcomes, n_worlds)``: the probability (or possibility) of each
  observation outcome in each world; an update is an elementwise product (or
  minimum) and a normalization, a few microseconds.

* a :class:`Transition` per outcome of an action with causal effects on
  hidden fluents (``(rotate pi2)`` turning the mark towards the robot): the
  joint weight ``P(o, j | i)`` of the outcome and the destination world ``j``
  for each world ``i``, as sparse entries; progressing a belief through it is
  a ``bincount`` (or a ``maximum.at`` of minima) over the entries.

Limits
------
Effects on known fluents may not depend on hidden fluents, except through an
observation that tells the outcomes apart, so the known part stays known in
every branch. Effects on hidden fluents move weight between worlds of the
table: the planner adds every world such effects can reach to the table, with
weight 0, when it compiles a problem (:mod:`planning.grounding`), so the table
never grows during a search. Worlds are enumerated explicitly: the table is
the hypothesis list (and its closure under the effects), which is what the
paper's recovery module produces (tens of hypotheses, not millions).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum
from types import MappingProxyType

import numpy as np
import numpy.typing as npt

__all__ = [
    "FluentKey",
    "OutcomeTable",
    "Semantics",
    "Transition",
    "WorldTable",
    "belief_key",
    "condition",
    "measure",
    "necessity",
    "normalize",
    "probability_of",
]

FluentKey = tuple[str, tuple[str, ...]]
"""A fluent instance: ``("mark-visible-from", ("pi2",))``."""

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int32]
BoolArray = npt.NDArray[np.bool_]

_EPS = 1e-12
_FLOAT_MAX = float(np.finfo(np.float64).max)


class Semantics(Enum):
    """How belief weights combine (paper §4: PTLplan is possibilistic/probabilistic)."""

    PROBABILISTIC = "probabilistic"
    """Weights are probabilities: sum 1, Bayes' rule, ``nec F`` when ``P(F) >= c``."""
    POSSIBILISTIC = "possibilistic"
    """Weights are possibility degrees: maximum 1, min-combination, ``nec F`` when ``N(F) >= c``."""


@dataclass(frozen=True, slots=True, eq=False)
class WorldTable:
    """The hypotheses of a belief state as an interned matrix of hidden-fluent values.

    Attributes
    ----------
    fluents : tuple of FluentKey
        The hidden fluent instances (the matrix's columns), in first-seen order.
    values : tuple of str
        Interned values; ``matrix`` holds indices into it. ``values[0]`` is
        the default value ``"f"`` (closed world).
    matrix : ndarray of int32, shape (n_worlds, n_fluents)
        ``values[matrix[w, j]]`` is the value of ``fluents[j]`` in world ``w``.
    prior : ndarray of float64, shape (n_worlds,)
        The hypotheses' weights as given (positive; normalize with :func:`normalize`).
    names : tuple of str
        The hypotheses' names.
    columns : mapping FluentKey -> int
        The column of each hidden fluent (derived from ``fluents``).
    """

    fluents: tuple[FluentKey, ...]
    values: tuple[str, ...]
    matrix: IntArray
    prior: FloatArray
    names: tuple[str, ...]
    columns: Mapping[FluentKey, int] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        if not self.columns:
            object.__setattr__(
                self, "columns", MappingProxyType({k: i for i, k in enumerate(self.fluents)})
            )

    @classmethod
    def from_situations(
        cls,
        situations: Sequence[Mapping[FluentKey, str]],
        weights: Sequence[float] | FloatArray,
        names: Sequence[str] | None = None,
        default: str = "f",
        *,
        allow_zero: bool = False,
        check: Callable[[], object] | None = None,
    ) -> WorldTable:
        """Build the table from weighted situations (hidden-fluent assignments).

        Parameters
        ----------
        situations : sequence of mapping FluentKey -> str
            One mapping per hypothesis; a fluent missing from a mapping has
            the value ``default``.
        weights : sequence of float
            Positive weights, one per situation.
        names : sequence of str, optional
            Hypothesis names (default ``h1, h2, ...``).
        allow_zero : bool
            Accept weights of 0 (worlds that no hypothesis asserts but that
            actions can lead to); at least one weight must still be positive.
        check : callable, optional
            Called once per situation and pass (the planner's deadline check: it
            may raise to stop a long build).

        Raises
        ------
        ValueError
            On a count mismatch, or a weight that is not finite and positive
            (``>= 0``, and not all 0, with ``allow_zero``).
        """
        w = np.asarray(weights, dtype=np.float64).reshape(-1)
        if w.shape[0] != len(situations) or not situations:
            raise ValueError(
                f"expected one weight per situation (and at least one), got {w.shape[0]} "
                f"weights for {len(situations)} situations"
            )
        if allow_zero:
            if not np.all(np.isfinite(w)) or np.any(w < 0) or not np.any(w > 0):
                raise ValueError(
                    f"situation weights must be finite and >= 0, some > 0, got {w.tolist()}"
                )
        elif not np.all(np.isfinite(w)) or np.any(w <= 0):
            raise ValueError(f"situation weights must be finite and > 0, got {w.tolist()}")
        fl: dict[FluentKey, int] = {}
        vals: dict[str, int] = {default: 0}
        for s in situations:
            if check is not None:
                check()
            for k, v in s.items():
                fl.setdefault(k, len(fl))
                vals.setdefault(v, len(vals))
        m = np.zeros((len(situations), len(fl)), dtype=np.int32)
        for i, s in enumerate(situations):
            if check is not None:
                check()
            for k, v in s.items():
                m[i, fl[k]] = vals[v]
        m.setflags(write=False)
        w.setflags(write=False)
        nm = tuple(names) if names is not None else tuple(f"h{i + 1}" for i in range(len(w)))
        if len(nm) != len(w):
            raise ValueError(f"expected {len(w)} names, got {len(nm)}")
        return cls(tuple(fl), tuple(vals), m, w, nm)

    @property
    def n_worlds(self) -> int:
        """Number of worlds (hypotheses)."""
        return int(self.matrix.shape[0])

    def is_hidden(self, key: FluentKey) -> bool:
        """True when some hypothesis gives ``key`` a value."""
        return key in self.columns

    def mask(self, key: FluentKey, value: str) -> BoolArray:
        """Boolean vector over worlds: where the hidden fluent ``key`` has ``value``."""
        j = self.columns[key]
        try:
            v = self.values.index(value)
        except ValueError:
            return np.zeros(self.n_worlds, dtype=bool)
        out: BoolArray = self.matrix[:, j] == v
        return out

    def value(self, world: int, key: FluentKey) -> str:
        """The value of ``key`` in ``world`` (the default for a fluent no hypothesis gives)."""
        j = self.columns.get(key)
        if j is None:
            return self.values[0]
        return self.values[int(self.matrix[world, j])]

    def situation(self, world: int) -> dict[FluentKey, str]:
        """World ``world`` as a mapping (default values left out)."""
        out = {}
        for j, k in enumerate(self.fluents):
            v = int(self.matrix[world, j])
            if v != 0:
                out[k] = self.values[v]
        return out


def normalize(weights: FloatArray, semantics: Semantics) -> FloatArray:
    """Scale weights to sum 1 (probabilities) or to maximum 1 (possibilities)."""
    top = float(weights.max()) if weights.size else 0.0
    if not top > 0:
        raise ValueError("cannot normalize a belief with no weight")
    if top > _FLOAT_MAX / weights.size:
        # Valid weights near the largest float (two of 1e308) would sum to inf, and every
        # probability would become 0: scale by the largest first (only then, so that other
        # inputs normalize exactly as before).
        weights = weights / top
    total = float(weights.sum() if semantics is Semantics.PROBABILISTIC else weights.max())
    out: FloatArray = weights / total
    return out


def measure(weights: FloatArray, mask: BoolArray, semantics: Semantics) -> float:
    """``P(F)`` or ``Pi(F)`` of the worlds in ``mask``."""
    if semantics is Semantics.PROBABILISTIC:
        return float(weights[mask].sum())
    sel = weights[mask]
    return float(sel.max()) if sel.size else 0.0


def necessity(weights: FloatArray, mask: BoolArray, semantics: Semantics) -> float:
    """``P(F)`` (probabilistic) or ``N(F) = 1 - Pi(not F)`` (possibilistic)."""
    if semantics is Semantics.PROBABILISTIC:
        return float(weights[mask].sum())
    sel = weights[~mask]
    return 1.0 - (float(sel.max()) if sel.size else 0.0)


def probability_of(weights: FloatArray, mask: BoolArray) -> float:
    """The probability of ``mask`` when ``weights`` are read as (unnormalized) probabilities."""
    total = float(weights.sum())
    return float(weights[mask].sum()) / total if total > 0 else 0.0


def condition(
    weights: FloatArray, likelihood: FloatArray, semantics: Semantics
) -> tuple[float, FloatArray]:
    """Condition a belief on one observation outcome.

    Parameters
    ----------
    weights : ndarray, shape (n_worlds,)
        The normalized belief.
    likelihood : ndarray, shape (n_worlds,)
        The outcome's probability (or possibility) in each world.

    Returns
    -------
    weight : float
        The outcome's probability ``sum_w b(w) l(w)`` (or possibility ``max_w min(b, l)``).
    posterior : ndarray
        The normalized posterior (zeros when ``weight`` is 0).
    """
    if semantics is Semantics.PROBABILISTIC:
        joint = weights * likelihood
        p = float(joint.sum())
    else:
        joint = np.minimum(weights, likelihood)
        p = float(joint.max()) if joint.size else 0.0
    if p <= _EPS:
        return 0.0, np.zeros_like(weights)
    return p, joint / p


def belief_key(known: int, weights: FloatArray) -> tuple[int, bytes]:
    """A hashable key of a belief: the known state and the rounded weights.

    The world table is fixed for a compiled problem (effects on hidden
    fluents only move weight between its worlds), so the known state and the
    weight vector are the whole belief. Noise-free observations only zero out
    worlds, so two beliefs with the same support get the same key; rounding
    to 12 decimals merges beliefs that differ by floating-point noise only.
    """
    return known, np.round(weights, 12).tobytes()


@dataclass(frozen=True, slots=True, eq=False)
class OutcomeTable:
    """The observation model of one ground action in one known state.

    Attributes
    ----------
    table : ndarray of float64, shape (n_outcomes, n_worlds)
        Probability (or possibility) of each outcome in each world.
    labels : tuple
        One label per outcome (the planner uses the observed literals).
    """

    table: FloatArray
    labels: tuple[object, ...]
    outcome_of: IntArray | None = field(default=None, repr=False)
    """For deterministic tables, each world's outcome (derived; a fast path for :meth:`split`)."""

    def __post_init__(self) -> None:
        if (
            self.outcome_of is None
            and self.table.size
            and self.deterministic()
            # np.isclose(max, 1.0) with its default tolerances, without its overhead
            and bool((np.abs(self.table.max(axis=0) - 1.0) <= 1.001e-5).all())
        ):
            idx = np.asarray(self.table.argmax(axis=0), dtype=np.int32)
            object.__setattr__(self, "outcome_of", idx)

    @property
    def n_outcomes(self) -> int:
        """Number of outcomes."""
        return int(self.table.shape[0])

    def split(
        self, weights: FloatArray, semantics: Semantics
    ) -> list[tuple[int, float, FloatArray]]:
        """The outcomes possible under ``weights``: ``(index, weight, posterior)`` in order.

        One vectorized product (or minimum) and a normalization per outcome.
        """
        oo = self.outcome_of
        if oo is not None:
            n = self.table.shape[0]
            ps: FloatArray
            if semantics is Semantics.PROBABILISTIC:
                ps = np.bincount(oo, weights=weights, minlength=n).astype(np.float64)
            else:
                ps = np.zeros(n)
                np.maximum.at(ps, oo, weights)
            hit = np.flatnonzero(ps > _EPS)
            if hit.size == 1:
                o = int(hit[0])
                p1 = float(ps[o])
                return [(o, p1, weights / p1 if abs(p1 - 1.0) > 1e-15 else weights)]
            res = []
            for i in hit:
                p = float(ps[i])
                res.append((int(i), p, np.where(oo == i, weights, 0.0) / p))
            return res
        if semantics is Semantics.PROBABILISTIC:
            joint = self.table * weights
            ps = joint.sum(axis=1)
        else:
            joint = np.minimum(self.table, weights)
            ps = joint.max(axis=1)
        out = []
        for i in np.flatnonzero(ps > _EPS):
            p = float(ps[i])
            out.append((int(i), p, joint[i] / p))
        return out

    def deterministic(self) -> bool:
        """True when every world has exactly one outcome (noise-free sensing)."""
        return bool(np.all((self.table > _EPS).sum(axis=0) <= 1))


@dataclass(frozen=True, slots=True, eq=False)
class Transition:
    """How one outcome of an action moves weight between worlds (causal effects on hidden fluents).

    The entries are the non-zero joint weights ``M[i, j]`` of "this outcome,
    and the world becomes ``j``" in world ``i``: ``P(o, j | i)`` in the
    probabilistic reading, ``Pi(o, j | i)`` in the possibilistic one. Summed
    (or maximized) over ``j`` they give the outcome's likelihood in ``i``.
    Several entries with the same ``(src, dst)`` add up (take the maximum).

    Attributes
    ----------
    src, dst : ndarray of int64, shape (n_entries,)
        Source and destination worlds.
    prob : ndarray of float64, shape (n_entries,)
        Probabilities ``P(o, dst | src)``.
    poss : ndarray of float64, shape (n_entries,)
        Possibility degrees ``Pi(o, dst | src)``.
    n_worlds : int
        Number of worlds of the table.
    """

    src: npt.NDArray[np.int64]
    dst: npt.NDArray[np.int64]
    prob: FloatArray
    poss: FloatArray
    n_worlds: int

    def __post_init__(self) -> None:
        n = self.src.shape[0]
        if not (self.dst.shape[0] == self.prob.shape[0] == self.poss.shape[0] == n):
            raise ValueError("a transition needs as many destinations and weights as sources")
        for a in (self.src, self.dst):
            if n and (int(a.min()) < 0 or int(a.max()) >= self.n_worlds):
                raise ValueError(f"transition worlds must be in [0, {self.n_worlds})")

    def apply(self, weights: FloatArray, semantics: Semantics) -> FloatArray:
        """The unnormalized weights after the outcome: ``sum_i w_i M[i, j]`` (or ``max_i min``).

        Parameters
        ----------
        weights : ndarray, shape (n_worlds,)
            The belief before the action.
        semantics : Semantics
            Sum of products (probabilities) or maximum of minima (possibilities).

        Returns
        -------
        ndarray, shape (n_worlds,)
            Its total (maximum) is the outcome's probability (possibility).
        """
        if semantics is Semantics.PROBABILISTIC:
            out: FloatArray = np.bincount(
                self.dst, weights=weights[self.src] * self.prob, minlength=self.n_worlds
            ).astype(np.float64)
            return out
        res = np.zeros(self.n_worlds)
        np.maximum.at(res, self.dst, np.minimum(weights[self.src], self.poss))
        return res

    def successors(self, world: int) -> tuple[npt.NDArray[np.int64], FloatArray]:
        """The destinations of ``world`` and their probabilities ``P(o, j | world)``."""
        sel = self.src == world
        return self.dst[sel], self.prob[sel]
