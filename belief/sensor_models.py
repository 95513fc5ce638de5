"""Sensor models: ``P(observation | hidden fluents)`` as tables and gtsam conditionals.

Paper §4-§5: the recovery plan's observation actions are ``look-at`` (is a
mark visible from here?), looking around for a missing object, and the
electronic nose (which odor?). Each is an :class:`ObservationModel`: a table
of shape ``(*parent cardinalities, outcomes)`` whose rows sum to 1, over
fluents of the belief. The same table serves the gtsam record (as a
``DiscreteConditional`` whose ``likelihood(z)`` is the factor of a real
observation) and the dense and planner forms (as a plain array).

Default parameters come from physical reasoning, not from tuning:

* mark detection from a viewpoint that sees the mark's side ``p_det = 0.9``
  (a small patch can be missed: motion blur, lighting, a few pixels), and a
  false alarm rate ``p_fa = 0.02`` elsewhere (a reflection seen as a mark,
  which the paper names as a failure cause);
* object detection when looking around from the right place ``p_det = 0.9``,
  ``p_fa = 0.01`` (a similar object elsewhere);
* the e-nose's odor classification accuracy 0.9, with the errors spread
  evenly over the other classes (Cyranose-class devices separate a handful
  of substances well but not perfectly; the paper's failures in experiment a
  were partly odor misclassification);
* color confusion accuracy 0.85 and shape confusion accuracy 0.9.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from belief.errors import BeliefError
from belief.hypothesis_set import NOWHERE, Viewpoints
from belief.keys import Atom, KeyRegistry

__all__ = [
    "ConfusionModel",
    "ObservationModel",
    "color_confusion",
    "enose",
    "mark_detector",
    "object_detector",
    "shape_confusion",
]


def _spec(rows: np.ndarray) -> str:
    """Return the gtsam signature string: one ``a/b/c`` block per parent assignment."""
    return " ".join("/".join(f"{v:.17g}" for v in r) for r in rows)


@dataclass(frozen=True)
class ObservationModel:
    """``P(z | parents)`` for one observation action.

    Attributes
    ----------
    name : str
        What the observation is, e.g. ``"look-at pi2 from r1_2"``.
    parents : tuple of atom
        The hidden fluents the outcome depends on.
    parent_values : tuple of tuple of str
        Their domains (checked against the belief's registry).
    outcomes : tuple of str
        The possible observations, e.g. ``("t", "f")`` for ``(mark! pi2 = t)``.
    table : ndarray, shape (*parent cardinalities, len(outcomes))
        Rows sum to 1.
    """

    name: str
    parents: tuple[Atom, ...]
    parent_values: tuple[tuple[str, ...], ...]
    outcomes: tuple[str, ...]
    table: np.ndarray

    def __post_init__(self) -> None:
        t = np.asarray(self.table, dtype=np.float64)
        want = (*(len(v) for v in self.parent_values), len(self.outcomes))
        if t.shape != want:
            raise BeliefError(f"{self.name}: table shape {t.shape}, expected {want}")
        if not np.all(np.isfinite(t)) or np.any(t < 0):
            raise BeliefError(f"{self.name}: table entries must be finite and >= 0")
        if not np.allclose(t.sum(axis=-1), 1.0, atol=1e-9):
            raise BeliefError(f"{self.name}: rows must sum to 1")
        t = t.copy()
        t.flags.writeable = False
        object.__setattr__(self, "table", t)

    def outcome_index(self, z: str | int) -> int:
        """Index of an outcome given by name or index."""
        if isinstance(z, int | np.integer):
            if not 0 <= int(z) < len(self.outcomes):
                raise BeliefError(f"{self.name}: outcome index {z} out of range")
            return int(z)
        try:
            return self.outcomes.index(z)
        except ValueError:
            raise BeliefError(
                f"{self.name}: outcome {z!r} is not one of {' '.join(self.outcomes)}"
            ) from None

    def likelihood(self, z: str | int) -> np.ndarray:
        """``P(z | parents)`` as an array over the parents."""
        return np.array(self.table[..., self.outcome_index(z)])

    def conditional(self, registry: KeyRegistry, z_key: int) -> Any:
        """The gtsam ``DiscreteConditional`` ``P(Z | parents)`` (``Z`` gets ``z_key``).

        The first parent is the most significant in gtsam's row order, as in
        numpy's C order, so the rows are the table reshaped.
        """
        import gtsam

        keys = [registry[a].dkey for a in self.parents]
        rows = self.table.reshape(-1, len(self.outcomes))
        return gtsam.DiscreteConditional((z_key, len(self.outcomes)), keys, _spec(rows))

    def gtsam_likelihood(self, registry: KeyRegistry, z: str | int) -> np.ndarray:
        """``DiscreteConditional.likelihood(z)`` evaluated back into an array over the parents.

        This is the factor a real observation adds to the gtsam record; it
        equals :meth:`likelihood` (a test checks it), and computing it through
        gtsam keeps the record's factors exactly gtsam's.
        """
        import gtsam

        zi = self.outcome_index(z)
        z_key = max((v.key for v in registry), default=-1) + 1  # outside the belief's keys
        factor = self.conditional(registry, z_key).likelihood(zi)
        variables = [registry[a] for a in self.parents]
        out = np.empty(tuple(v.cardinality for v in variables))
        for idx in np.ndindex(out.shape):
            dv = gtsam.DiscreteValues()
            for v, i in zip(variables, idx, strict=True):
                dv[v.key] = int(i)
            out[idx] = factor(dv)
        return out

    def check(self, registry: KeyRegistry) -> None:
        """Raise :class:`BeliefError` when the parents' domains disagree with ``registry``."""
        for a, vals in zip(self.parents, self.parent_values, strict=True):
            if registry[a].values != vals:
                raise BeliefError(
                    f"{self.name}: ({' '.join(a)}) has domain {registry[a].values} in the "
                    f"belief, the model assumes {vals}"
                )


def mark_detector(
    percept: str,
    place: str,
    viewpoints: Viewpoints,
    *,
    p_det: float = 0.9,
    p_fa: float = 0.02,
    prop: str = "mark",
) -> ObservationModel:
    """Look at ``percept`` from ``place``: is its mark seen.

    The outcome is ``(mark! pi = t)`` with probability ``p_det`` when the
    mark faces a side visible from ``place``, and ``p_fa`` otherwise (no mark,
    or a mark facing away): the paper's look-at action with its perfect
    sensing relaxed.
    """
    _rate(p_det, "p_det")
    _rate(p_fa, "p_fa")
    atom = (f"{prop}-{viewpoints.fluent_name}", percept)
    vals = viewpoints.hidden_values
    if place not in viewpoints.places:
        raise BeliefError(f"place {place!r} is not one of {viewpoints.places}")
    seen = np.array([p_det if viewpoints.sees(place, v) else p_fa for v in vals])
    return ObservationModel(
        f"look-at {percept} from {place}",
        (atom,),
        (vals,),
        ("t", "f"),
        np.stack([seen, 1 - seen], axis=-1),
    )


def object_detector(
    symbol: str,
    place: str,
    places: Sequence[str],
    *,
    p_det: float = 0.9,
    p_fa: float = 0.01,
) -> ObservationModel:
    """Looking around from ``place`` for an object not seen yet (case 1, missing secondary).

    The parent is ``(visible-from s)`` over ``places`` and ``f``; the outcome
    ``t`` (an object matching the description is seen) has probability
    ``p_det`` when it is visible from ``place`` and ``p_fa`` otherwise.
    """
    _rate(p_det, "p_det")
    _rate(p_fa, "p_fa")
    vals = (*places, NOWHERE)
    if place not in places:
        raise BeliefError(f"place {place!r} is not one of {tuple(places)}")
    seen = np.array([p_det if v == place else p_fa for v in vals])
    return ObservationModel(
        f"look for {symbol} from {place}",
        (("visible-from", symbol),),
        (vals,),
        ("t", "f"),
        np.stack([seen, 1 - seen], axis=-1),
    )


@dataclass(frozen=True)
class ConfusionModel:
    """A classifier's confusion matrix ``P(reported class | true class)``.

    Parameters
    ----------
    sense : str
        ``"odor"``, ``"color"``, ``"shape"``: the property it observes.
    classes : tuple of str
        The classes it reports (and knows as true classes).
    matrix : ndarray, shape (K, K)
        Row = true class, column = reported class; rows sum to 1.
    """

    sense: str
    classes: tuple[str, ...]
    matrix: np.ndarray

    def __post_init__(self) -> None:
        m = np.asarray(self.matrix, dtype=np.float64)
        k = len(self.classes)
        if m.shape != (k, k) or not np.allclose(m.sum(axis=1), 1.0) or np.any(m < 0):
            raise BeliefError(f"{self.sense}: confusion matrix must be {k}x{k} stochastic")
        object.__setattr__(self, "matrix", m)

    @classmethod
    def uniform(cls, sense: str, classes: Sequence[str], accuracy: float) -> ConfusionModel:
        """Correct with probability ``accuracy``, errors spread evenly."""
        _rate(accuracy, "accuracy")
        k = len(classes)
        if k < 2:
            raise BeliefError(f"{sense}: a confusion model needs at least 2 classes")
        m = np.full((k, k), (1 - accuracy) / (k - 1))
        np.fill_diagonal(m, accuracy)
        return cls(sense, tuple(classes), m)

    def model_for(self, percept: str, domain: Sequence[str]) -> ObservationModel:
        """The observation of ``(sense percept)`` whose belief domain is ``domain``.

        A domain value that is one of the classes uses that row; the value
        ``other`` stands for every class not in the domain and uses their
        average row.
        """
        dom = tuple(domain)
        rows = []
        for v in dom:
            if v in self.classes:
                rows.append(self.matrix[self.classes.index(v)])
            elif v == "other":
                rest = [i for i, c in enumerate(self.classes) if c not in dom]
                if not rest:
                    raise BeliefError(f"{self.sense}: 'other' covers no class of {self.classes}")
                rows.append(self.matrix[rest].mean(axis=0))
            else:
                raise BeliefError(f"{self.sense}: value {v!r} is not a class of {self.classes}")
        return ObservationModel(
            f"{self.sense} of {percept}",
            ((self.sense, percept),),
            (dom,),
            self.classes,
            np.array(rows),
        )


def enose(classes: Sequence[str], accuracy: float = 0.9) -> ConfusionModel:
    """The electronic nose: odor classes, correct with probability ``accuracy``."""
    return ConfusionModel.uniform("odor", classes, accuracy)


def color_confusion(colors: Sequence[str], accuracy: float = 0.85) -> ConfusionModel:
    """The camera's color classifier."""
    return ConfusionModel.uniform("color", colors, accuracy)


def shape_confusion(shapes: Sequence[str], accuracy: float = 0.9) -> ConfusionModel:
    """The camera's shape classifier."""
    return ConfusionModel.uniform("shape", shapes, accuracy)


def _rate(p: float, what: str) -> None:
    if not 0.0 <= p <= 1.0 or not np.isfinite(p):
        raise BeliefError(f"{what} must be a probability in [0, 1], got {p}")
